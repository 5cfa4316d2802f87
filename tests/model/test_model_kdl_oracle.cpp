// Oracle test: the firmware model against Orocos KDL on 10 000 random states within the
// joint limits. The KDL chain is built by parsing the URDF (LWR_URDF_PATH) with tinyxml2,
// independently of robot_params.hpp. Error metric: ||a - b||_inf / max(1, ||b||_inf).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <kdl/chaindynparam.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainidsolver_recursive_newton_euler.hpp>
#include <kdl/chainjnttojacdotsolver.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <string>

#include "kdl_from_urdf.hpp"
#include "model_test_utils.hpp"

namespace lwr {
namespace {

using test::relErr;
using V7 = Vec7<double>;
using V3 = Vec3<double>;

constexpr int kSamples = 10000;
constexpr double kTol = 1e-10;

V7 fromKdl(const KDL::JntArray& a) {
  V7 v;
  for (int j = 0; j < kDof; ++j) v(j) = a(static_cast<unsigned>(j));
  return v;
}
KDL::JntArray toKdl(const V7& v) {
  KDL::JntArray a(kDof);
  for (int j = 0; j < kDof; ++j) a(static_cast<unsigned>(j)) = v(j);
  return a;
}
Mat3<double> fromKdl(const KDL::Rotation& R) {
  Mat3<double> m;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) m(r, c) = R(r, c);
  return m;
}
V3 fromKdl(const KDL::Vector& v) { return V3(v.x(), v.y(), v.z()); }
Vec6<double> fromKdl(const KDL::Twist& t) {
  Vec6<double> v;
  v << t.vel.x(), t.vel.y(), t.vel.z(), t.rot.x(), t.rot.y(), t.rot.z();
  return v;
}

struct Worst {
  const char* name;
  double value = 0.0;
  void update(double e) { value = std::max(value, e); }
};

class KdlOracle : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string err;
    ASSERT_TRUE(test::kdlChainFromUrdf(LWR_URDF_PATH, "world", "link_7", chain, &err)) << err;
    ASSERT_EQ(chain.getNrOfJoints(), static_cast<unsigned>(kDof));
    ASSERT_EQ(chain.getNrOfSegments(), static_cast<unsigned>(kNumBodies));  // link_0..link_7
  }
  KDL::Chain chain;
  const Model<double> model = makeLwr4Model<double>();
};

TEST_F(KdlOracle, KinematicsAndDynamicsOn10000RandomStates) {
  const KDL::Vector gravity(model.gravity_m_s2.x(), model.gravity_m_s2.y(), model.gravity_m_s2.z());
  KDL::ChainFkSolverPos_recursive fk(chain);
  KDL::ChainJntToJacSolver jac_solver(chain);
  KDL::ChainJntToJacDotSolver jacdot_solver(chain);
  KDL::ChainDynParam dyn(chain, gravity);
  KDL::ChainIdSolver_RNE id(chain, gravity);
  KDL::Jacobian kJ(kDof);
  KDL::JntSpaceInertiaMatrix kM(kDof);
  KDL::JntArray kC(kDof), kG(kDof), kTau(kDof);
  KDL::Wrenches no_ext(chain.getNrOfSegments(), KDL::Wrench::Zero());
  KDL::Frame kF;
  KDL::Twist kJdqd;

  Worst w_pose{"body poses (R, p)"}, w_J{"J_ee"}, w_Jb{"pointJacobian (all bodies, tool pt)"},
      w_Jd{"Jdot_qd_ee (KDL JntToJacDot)"}, w_M{"M (JntToMass)"}, w_g{"g (JntToGravity)"},
      w_c{"b - g (JntToCoriolis)"}, w_tau{"rnea (ChainIdSolver_RNE)"},
      w_tau2{"M qdd + b (ChainIdSolver_RNE)"};

  test::StateSampler s(20261213);
  Data<double> d;
  for (int n = 0; n < kSamples; ++n) {
    const V7 q = s.q(model), qd = s.qd(model), qdd = s.qdd(20.0);
    ASSERT_EQ(updateModel(model, d, q, qd), Status::kOk);
    const KDL::JntArray kq = toKdl(q), kqd = toKdl(qd), kqdd = toKdl(qdd);

    for (int k = 0; k < kNumBodies; ++k) {  // segment k is link_k
      ASSERT_GE(fk.JntToCart(kq, kF, k + 1), 0);
      w_pose.update(relErr(d.body_pose[k].R, fromKdl(kF.M)));
      w_pose.update(relErr(d.body_pose[k].p, fromKdl(kF.p)));
    }
    ASSERT_GE(fk.JntToCart(kq, kF), 0);
    w_pose.update(relErr(d.ee_pose.R, fromKdl(kF.M)));
    w_pose.update(relErr(d.ee_pose.p, fromKdl(kF.p)));

    ASSERT_GE(jac_solver.JntToJac(kq, kJ), 0);
    w_J.update(relErr(d.J_ee, Mat6x7<double>(kJ.data)));

    // Point on an intermediate body: KDL's segment Jacobian with the reference point moved
    // from the segment origin to the point (base-frame offset R p_body).
    const int body = 1 + n % kDof;
    const V3 p_body(s.uniform(-0.1, 0.1), s.uniform(-0.1, 0.1), s.uniform(-0.1, 0.2));
    Mat6x7<double> Jb;
    ASSERT_EQ(pointJacobian(model, d, body, p_body, Jb), Status::kOk);
    ASSERT_GE(jac_solver.JntToJac(kq, kJ, body + 1), 0);
    const V3 off = d.body_pose[body].R * p_body;
    kJ.changeRefPoint(KDL::Vector(off.x(), off.y(), off.z()));
    w_Jb.update(relErr(Jb, Mat6x7<double>(kJ.data)));

    ASSERT_GE(jacdot_solver.JntToJacDot(KDL::JntArrayVel(kq, kqd), kJdqd), 0);
    w_Jd.update(relErr(d.Jdot_qd_ee, fromKdl(kJdqd)));

    ASSERT_GE(dyn.JntToMass(kq, kM), 0);
    w_M.update(relErr(d.M, Mat7<double>(kM.data)));
    ASSERT_GE(dyn.JntToGravity(kq, kG), 0);
    w_g.update(relErr(d.g, fromKdl(kG)));
    ASSERT_GE(dyn.JntToCoriolis(kq, kqd, kC), 0);
    w_c.update(relErr(V7(d.b - d.g), fromKdl(kC)));

    ASSERT_GE(id.CartToJnt(kq, kqd, kqdd, no_ext, kTau), 0);
    V7 tau;
    ASSERT_EQ(rnea(model, d, q, qd, qdd, tau), Status::kOk);
    w_tau.update(relErr(tau, fromKdl(kTau)));
    w_tau2.update(relErr(V7(d.M * qdd + d.b), fromKdl(kTau)));
  }
  for (const Worst* w : {&w_pose, &w_J, &w_Jb, &w_Jd, &w_M, &w_g, &w_c, &w_tau, &w_tau2}) {
    std::printf("max rel err vs KDL over %d states: %-40s %.3g\n", kSamples, w->name, w->value);
    EXPECT_LE(w->value, kTol) << w->name;
  }
}

}  // namespace
}  // namespace lwr

namespace lwr {
namespace {

// Tool point: KDL gets an extra fixed segment (link_7 -> tool, pure translation), so its
// FK, Jacobian and J̇q̇ are at the tool point; ours use Model::tool_offset_m.
TEST_F(KdlOracle, ToolOffsetPoseJacobianAndBiasOn2000States) {
  Model<double> mt = model;
  mt.tool_offset_m = V3(0.03, -0.02, 0.12);
  KDL::Chain tool_chain = chain;
  tool_chain.addSegment(KDL::Segment(
      "tool", KDL::Joint(KDL::Joint::Fixed),
      KDL::Frame(KDL::Vector(mt.tool_offset_m.x(), mt.tool_offset_m.y(), mt.tool_offset_m.z()))));
  KDL::ChainFkSolverPos_recursive fk(tool_chain);
  KDL::ChainJntToJacSolver jac_solver(tool_chain);
  KDL::ChainJntToJacDotSolver jacdot_solver(tool_chain);
  KDL::Jacobian kJ(kDof);
  KDL::Frame kF;
  KDL::Twist kJdqd;
  test::StateSampler s(7);
  Data<double> d;
  double w_pose = 0, w_J = 0, w_Jd = 0;
  for (int n = 0; n < 2000; ++n) {
    const V7 q = s.q(mt), qd = s.qd(mt);
    ASSERT_EQ(updateModel(mt, d, q, qd), Status::kOk);
    const KDL::JntArray kq = toKdl(q), kqd = toKdl(qd);
    ASSERT_GE(fk.JntToCart(kq, kF), 0);
    w_pose =
        std::max({w_pose, relErr(d.ee_pose.R, fromKdl(kF.M)), relErr(d.ee_pose.p, fromKdl(kF.p))});
    ASSERT_GE(jac_solver.JntToJac(kq, kJ), 0);
    w_J = std::max(w_J, relErr(d.J_ee, Mat6x7<double>(kJ.data)));
    ASSERT_GE(jacdot_solver.JntToJacDot(KDL::JntArrayVel(kq, kqd), kJdqd), 0);
    w_Jd = std::max(w_Jd, relErr(d.Jdot_qd_ee, fromKdl(kJdqd)));
  }
  std::printf("tool offset, max rel err vs KDL: pose %.3g, J_ee %.3g, Jdot_qd_ee %.3g\n", w_pose,
              w_J, w_Jd);
  EXPECT_LE(w_pose, kTol);
  EXPECT_LE(w_J, kTol);
  EXPECT_LE(w_Jd, kTol);
}

}  // namespace
}  // namespace lwr
