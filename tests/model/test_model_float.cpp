// Every model function instantiated with Scalar = float (the firmware may run the model in
// single precision on an FPU without double support); results roughly agree with double.
#include <gtest/gtest.h>

#include <cstdio>

#include "lwr/model/algorithms.hpp"
#include "lwr/model/model.hpp"
#include "model_test_utils.hpp"

namespace lwr {

// Explicit instantiations: every template in the public API compiles for float.
template struct Model<float>;
template struct Data<float>;
template Model<float> makeLwr4Model<float>();
template Status forwardKinematics<float>(const Model<float>&, Data<float>&, const Vec7<float>&);
template Status pointJacobian<float>(const Model<float>&, const Data<float>&, int,
                                     const Vec3<float>&, Mat6x7<float>&);
template Status pointJdotQdot<float>(const Model<float>&, const Data<float>&, int,
                                     const Vec3<float>&, const Vec7<float>&, Vec6<float>&);
template Status computeMassMatrix<float>(const Model<float>&, Data<float>&, const Vec7<float>&);
template Status computeGravity<float>(const Model<float>&, Data<float>&, const Vec7<float>&);
template Status nonLinearEffects<float>(const Model<float>&, Data<float>&, const Vec7<float>&,
                                        const Vec7<float>&);
template Status rnea<float>(const Model<float>&, Data<float>&, const Vec7<float>&,
                            const Vec7<float>&, const Vec7<float>&, Vec7<float>&);
template Status choleskyFactor<float>(Data<float>&);
template void solveMassMatrix<float>(const Data<float>&, const Vec7<float>&, Vec7<float>&);
template Status equivalentMass<float>(const Data<float>&, const Row7<float>&, float&);
template Status updateModel<float>(const Model<float>&, Data<float>&, const Vec7<float>&,
                                   const Vec7<float>&);

namespace {

using test::relErr;

TEST(ModelFloat, AgreesWithDoubleWithinSinglePrecision) {
  const Model<double> md = makeLwr4Model<double>();
  const Model<float> mf = makeLwr4Model<float>();
  test::StateSampler s(11);
  Data<double> dd;
  Data<float> df;
  double w_p = 0, w_J = 0, w_Jd = 0, w_M = 0, w_b = 0, w_g = 0, w_meq = 0, w_tau = 0;
  for (int n = 0; n < 1000; ++n) {
    const Vec7<double> q = s.q(md), qd = s.qd(md), qdd = s.qdd(10.0);
    const Vec7<float> qf = q.cast<float>(), qdf = qd.cast<float>();
    ASSERT_EQ(updateModel(md, dd, q, qd), Status::kOk);
    ASSERT_EQ(updateModel(mf, df, qf, qdf), Status::kOk);
    w_p = std::max(w_p, relErr(df.ee_pose.p.cast<double>(), dd.ee_pose.p));
    w_J = std::max(w_J, relErr(df.J_ee.cast<double>(), dd.J_ee));
    w_Jd = std::max(w_Jd, relErr(df.Jdot_qd_ee.cast<double>(), dd.Jdot_qd_ee));
    w_M = std::max(w_M, relErr(df.M.cast<double>(), dd.M));
    w_b = std::max(w_b, relErr(df.b.cast<double>(), dd.b));
    w_g = std::max(w_g, relErr(df.g.cast<double>(), dd.g));
    const Row7<double> Jc = dd.J_ee.row(0);
    double m_d = 0;
    float m_f = 0;
    ASSERT_EQ(equivalentMass(dd, Jc, m_d), Status::kOk);
    ASSERT_EQ(equivalentMass(df, Row7<float>(Jc.cast<float>()), m_f), Status::kOk);
    w_meq = std::max(w_meq, std::abs(static_cast<double>(m_f) - m_d) / m_d);
    Vec7<double> tau_d;
    Vec7<float> tau_f;
    ASSERT_EQ(rnea(md, dd, q, qd, qdd, tau_d), Status::kOk);
    ASSERT_EQ(rnea(mf, df, qf, qdf, Vec7<float>(qdd.cast<float>()), tau_f), Status::kOk);
    w_tau = std::max(w_tau, relErr(tau_f.cast<double>(), tau_d));
  }
  std::printf("float vs double: p %.2g J %.2g Jdqd %.2g M %.2g b %.2g g %.2g m_eq %.2g tau %.2g\n",
              w_p, w_J, w_Jd, w_M, w_b, w_g, w_meq, w_tau);
  EXPECT_LT(w_p, 1e-5);
  EXPECT_LT(w_J, 1e-5);
  EXPECT_LT(w_Jd, 1e-4);
  EXPECT_LT(w_M, 1e-5);
  EXPECT_LT(w_b, 1e-4);
  EXPECT_LT(w_g, 1e-4);
  // m_eq goes through M^{-1}; M's smallest eigenvalue is ~1e-4 kg m^2, so allow a looser bound.
  EXPECT_LT(w_meq, 1e-2);
  EXPECT_LT(w_tau, 1e-4);
}

TEST(ModelFloat, StatusesWorkInFloat) {
  const Model<float> mf = makeLwr4Model<float>();
  Data<float> df;
  Vec7<float> q = Vec7<float>::Zero();
  q(3) = std::numeric_limits<float>::quiet_NaN();
  EXPECT_EQ(updateModel(mf, df, q, Vec7<float>::Zero()), Status::kNonFiniteInput);
  EXPECT_TRUE(df.M.allFinite());
}

}  // namespace
}  // namespace lwr
