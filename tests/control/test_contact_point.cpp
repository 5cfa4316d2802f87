// contactPointTerms / bodyContactTerms (contact_point.hpp) against independent oracles:
// J_v by central finite differences of the point's position, Jdot_v qd by central finite
// differences of J_v along qd, m_eq by an explicit inverse of M (eq. 2), and C by a brute
// force search along the capsule's segment.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "body_point_fd.hpp"
#include "lwr/control/contact_point.hpp"
#include "lwr/model/algorithms.hpp"
#include "lwr/model/model.hpp"

namespace lwr::control {
namespace {

using test::bodyPointAt;
using test::linearJacobianFd;

Vec7<double> comfortablePosture() {
  Vec7<double> q;
  q << 0.3, 0.6, -0.2, -1.1, 0.4, 0.7, -0.3;
  return q;
}

struct Case {
  Vec7<double> q, qd;
  int body;
  Vec3<double> c_body;
  Vec3<double> n;
};

Case randomCase(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Case c;
  c.q = comfortablePosture();
  for (int i = 0; i < kDof; ++i) {
    c.q(i) += 0.4 * u(rng);
    c.qd(i) = 1.5 * u(rng);
  }
  c.body = 1 + static_cast<int>(rng() % static_cast<unsigned>(kDof));
  c.c_body = Vec3<double>(0.1 * u(rng), 0.1 * u(rng), 0.1 * u(rng));
  c.n = Vec3<double>(u(rng), u(rng), u(rng)).normalized();
  return c;
}

TEST(ContactPoint, TermsMatchFiniteDifferencesAndExplicitInverse) {
  const Model<double> model = makeLwr4Model<double>();
  std::mt19937 rng(11);
  for (int trial = 0; trial < 40; ++trial) {
    const Case k = randomCase(rng);
    Data<double> data;
    ASSERT_TRUE(ok(updateModel(model, data, k.q, k.qd)));
    const Vec3<double> c_m = data.body_pose[k.body].p + data.body_pose[k.body].R * k.c_body;
    ContactPointTerms t;
    ASSERT_TRUE(ok(contactPointTerms(model, data, k.body, c_m, k.n, k.qd, t)));

    EXPECT_LT((t.c_body_m - k.c_body).norm(), 1e-12);
    const Mat3x7<double> J_fd = linearJacobianFd(model, k.q, k.body, k.c_body);
    EXPECT_LT((t.J_v - J_fd).cwiseAbs().maxCoeff(), 1e-7) << "trial " << trial;
    EXPECT_LT((t.J_C - k.n.transpose() * J_fd).cwiseAbs().maxCoeff(), 1e-7);

    // Jdot qd = d/dt (J(q(t)) qd) at fixed qd = (J(q + h qd) - J(q - h qd)) qd / (2 h).
    constexpr double h = 1e-5;
    const Mat3x7<double> Jp = linearJacobianFd(model, k.q + h * k.qd, k.body, k.c_body);
    const Mat3x7<double> Jm = linearJacobianFd(model, k.q - h * k.qd, k.body, k.c_body);
    const Vec3<double> jdqd_fd = (Jp - Jm) * k.qd / (2.0 * h);
    EXPECT_LT((t.jdot_qd_m_s2 - jdqd_fd).norm(), 1e-4 * (1.0 + jdqd_fd.norm())) << trial;
    EXPECT_NEAR(t.jdot_qd_n_m_s2, k.n.dot(jdqd_fd), 1e-4 * (1.0 + jdqd_fd.norm()));

    // eq. 2 with an explicit inverse of M.
    const Mat7<double> Minv = data.M.inverse();
    const double m_eq = 1.0 / (k.n.transpose() * J_fd * Minv * J_fd.transpose() * k.n).value();
    ASSERT_TRUE(t.m_eq_ok);
    EXPECT_NEAR(t.m_eq_kg, m_eq, 1e-6 * m_eq) << "trial " << trial;
  }
}

TEST(ContactPoint, FixedBaseHasNoEquivalentMass) {
  const Model<double> model = makeLwr4Model<double>();
  Data<double> data;
  const Vec7<double> q = comfortablePosture();
  const Vec7<double> qd = Vec7<double>::Constant(0.3);
  ASSERT_TRUE(ok(updateModel(model, data, q, qd)));
  ContactPointTerms t;
  ASSERT_TRUE(ok(contactPointTerms(model, data, 0, Vec3<double>(0.05, 0.0, 0.1),
                                   Vec3<double>::UnitX(), qd, t)));
  EXPECT_EQ(t.J_C.norm(), 0.0);  // link_0 cannot move
  EXPECT_EQ(t.jdot_qd_m_s2.norm(), 0.0);
  EXPECT_FALSE(t.m_eq_ok);
  EXPECT_EQ(t.m_eq_kg, 0.0);
}

TEST(ContactPoint, RejectsBadBodyAndNonFinitePoint) {
  const Model<double> model = makeLwr4Model<double>();
  Data<double> data;
  const Vec7<double> q = comfortablePosture();
  ASSERT_TRUE(ok(updateModel(model, data, q, Vec7<double>::Zero())));
  ContactPointTerms t;
  EXPECT_FALSE(ok(contactPointTerms(model, data, -1, Vec3<double>::Zero(), Vec3<double>::UnitX(),
                                    Vec7<double>::Zero(), t)));
  EXPECT_FALSE(ok(contactPointTerms(model, data, kDof + 1, Vec3<double>::Zero(),
                                    Vec3<double>::UnitX(), Vec7<double>::Zero(), t)));
  const Vec3<double> bad(std::nan(""), 0.0, 0.0);
  EXPECT_FALSE(ok(
      contactPointTerms(model, data, kDof, bad, Vec3<double>::UnitX(), Vec7<double>::Zero(), t)));
}

TEST(ContactPoint, BodyChainFindsTheClosestCapsulePointByBruteForce) {
  const Model<double> model = makeLwr4Model<double>();
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    const Case k = randomCase(rng);
    Data<double> data;
    ASSERT_TRUE(ok(updateModel(model, data, k.q, k.qd)));
    BodyCapsule cap;
    cap.a_m = Vec3<double>(0.0, 0.0, 0.02);
    cap.b_m = Vec3<double>(0.0, 0.0, 0.15);
    cap.radius_m = 0.05;
    const CapsuleGeom world = bodyCapsuleInBase(data, k.body, cap);
    ObstacleGeom obs;
    obs.shape = hal::ObstacleShape::kSphere;
    obs.p0 = obs.p1 = world.a + Vec3<double>(0.3 * u(rng), 0.3 * u(rng), 0.3 * u(rng)) +
                      Vec3<double>(0.4, 0.0, 0.0);
    obs.radius_m = 0.1;
    ClosestPoints cp;
    ContactPointTerms t;
    ASSERT_TRUE(
        ok(bodyContactTerms(model, data, k.body, cap, obs, Vec3<double>::UnitX(), k.qd, cp, t)));
    // Brute force: the segment point nearest to the sphere centre.
    double best = 1e9;
    for (int s = 0; s <= 20000; ++s) {
      const Vec3<double> x = world.a + (s / 20000.0) * (world.b - world.a);
      best = std::fmin(best, (x - obs.p0).norm());
    }
    EXPECT_NEAR(cp.d_m, best - cap.radius_m - obs.radius_m, 1e-5) << "trial " << trial;
    EXPECT_NEAR(cp.n.norm(), 1.0, 1e-12);
    // C is the capsule surface point along n; its terms are those of contactPointTerms.
    ContactPointTerms direct;
    ASSERT_TRUE(ok(contactPointTerms(model, data, k.body, cp.c, cp.n, k.qd, direct)));
    EXPECT_EQ((t.J_C - direct.J_C).norm(), 0.0);
    EXPECT_EQ(t.m_eq_kg, direct.m_eq_kg);
    const Mat3x7<double> J_fd = linearJacobianFd(model, k.q, k.body, t.c_body_m);
    EXPECT_LT((t.J_v - J_fd).cwiseAbs().maxCoeff(), 1e-7);
  }
}

}  // namespace
}  // namespace lwr::control
