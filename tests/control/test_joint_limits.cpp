// Joint-limit rows (eq. 12, 13) vs brute-force evaluation of the prediction, and the
// braking formulation's recursive feasibility.
#include <gtest/gtest.h>

#include <Eigen/LU>
#include <random>

#include "control_test_helpers.hpp"
#include "lwr/control/joint_limits.hpp"

using namespace lwr;
using namespace lwr::control;

namespace {

struct Case {
  Vec7<double> q, qd, b;
  Mat7<double> M, Minv;
};

Case randomCase(std::mt19937& rng, const JointLimitParams& p, double near_limit_fraction) {
  std::uniform_real_distribution<double> u(0.0, 1.0), s(-1.0, 1.0);
  Case c;
  c.M = test::randomSpd(rng, 0.02, 2.0);
  c.Minv = c.M.inverse();
  for (int i = 0; i < 7; ++i) {
    const double span = p.q_max_rad(i) - p.q_min_rad(i);
    // Many states close to a limit, where the rows matter.
    if (u(rng) < near_limit_fraction)
      c.q(i) = s(rng) > 0 ? p.q_max_rad(i) - 0.02 * u(rng) : p.q_min_rad(i) + 0.02 * u(rng);
    else
      c.q(i) = p.q_min_rad(i) + span * u(rng);
    c.qd(i) = 0.9 * p.qd_max_rad_s(i) * s(rng);
    c.b(i) = 30.0 * s(rng);
  }
  return c;
}

}  // namespace

TEST(JointLimits, OneStepRowsEqualTheBruteForcePrediction) {
  std::mt19937 rng(3);
  JointLimitParams p = defaultJointLimits();
  p.mode = LimitMode::kOneStep;
  const double dt = 1e-3;
  int inside = 0, outside = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const Case c = randomCase(rng, p, 0.5);
    test::DynamicsStorage dyn;
    dyn.q = c.q;
    dyn.qd = c.qd;
    dyn.Minv = c.Minv;
    dyn.b = c.b;
    dyn.dt_s = dt;
    JointLimitRows rows;
    ASSERT_EQ(jointLimitRows(p, dyn.view(), rows), Status::kOk);
    const Mat7<double>& A = rows.A;
    const Vec7<double>&lbA = rows.lbA, &ubA = rows.ubA, &lb = rows.tau_lb, &ub = rows.tau_ub;
    EXPECT_EQ(lb, -p.tau_max_Nm);
    EXPECT_EQ(ub, p.tau_max_Nm);
    for (int k = 0; k < 20; ++k) {
      const Vec7<double> tau = test::randomMatrix<7, 1>(rng, 20.0);
      const Prediction pr = predict(c.q, c.qd, c.Minv, c.b, tau, dt);
      const Vec7<double> r = A * tau;
      for (int i = 0; i < 7; ++i) {
        const bool rows_ok = r(i) >= lbA(i) && r(i) <= ubA(i);
        const bool brute_ok = pr.q_next(i) >= p.q_min_rad(i) && pr.q_next(i) <= p.q_max_rad(i) &&
                              std::fabs(pr.qd_next(i)) <= p.qd_max_rad_s(i);
        // Exact equivalence except within rounding of a boundary.
        const double margin = std::fmin(std::fabs(r(i) - lbA(i)), std::fabs(r(i) - ubA(i)));
        if (margin > 1e-6 * (1 + std::fabs(ubA(i)))) {
          EXPECT_EQ(rows_ok, brute_ok);
        }
        (brute_ok ? inside : outside)++;
      }
    }
  }
  EXPECT_GT(inside, 1000);  // both sides exercised
  EXPECT_GT(outside, 300);
}

TEST(JointLimits, BrakingRowsEqualTheBrakingConditionOnThePrediction) {
  std::mt19937 rng(5);
  const JointLimitParams p = defaultJointLimits();  // kBraking
  const double dt = 1e-3;
  int inside = 0, outside = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const Case c = randomCase(rng, p, 0.5);
    test::DynamicsStorage dyn;
    dyn.q = c.q;
    dyn.qd = c.qd;
    dyn.Minv = c.Minv;
    dyn.b = c.b;
    dyn.dt_s = dt;
    JointLimitRows rows;
    ASSERT_EQ(jointLimitRows(p, dyn.view(), rows), Status::kOk);
    const Mat7<double>& A = rows.A;
    const Vec7<double>&lbA = rows.lbA, &ubA = rows.ubA;
    for (int k = 0; k < 20; ++k) {
      const Vec7<double> tau = test::randomMatrix<7, 1>(rng, 20.0);
      const Prediction pr = predict(c.q, c.qd, c.Minv, c.b, tau, dt);
      const Vec7<double> r = A * tau;
      for (int i = 0; i < 7; ++i) {
        // Skip states where the braking curve does not apply (D' <= 0 on a side).
        if (p.q_max_rad(i) - c.q(i) - 0.5 * dt * c.qd(i) <= 0.0) continue;
        if (c.q(i) - p.q_min_rad(i) + 0.5 * dt * c.qd(i) <= 0.0) continue;
        const double u = pr.qd_next(i), a = p.brake_decel_rad_s2(i);
        const double dmax = p.q_max_rad(i) - pr.q_next(i), dmin = pr.q_next(i) - p.q_min_rad(i);
        // Brute force: within the velocity limit, within the position limits, and able to
        // stop before the limit with deceleration a from the predicted state.
        const bool brute_ok = std::fabs(u) <= p.qd_max_rad_s(i) && dmax >= 0.0 && dmin >= 0.0 &&
                              (u <= 0.0 || u * u <= 2.0 * a * dmax) &&
                              (u >= 0.0 || u * u <= 2.0 * a * dmin);
        const bool rows_ok = r(i) >= lbA(i) && r(i) <= ubA(i);
        const double margin = std::fmin(std::fabs(r(i) - lbA(i)), std::fabs(r(i) - ubA(i)));
        if (margin > 1e-6 * (1 + std::fabs(ubA(i)))) {
          EXPECT_EQ(rows_ok, brute_ok);
        }
        (brute_ok ? inside : outside)++;
      }
    }
  }
  EXPECT_GT(inside, 1000);
  EXPECT_GT(outside, 1000);
}

// A joint moving at full speed towards its limit, driven by the most aggressive
// acceleration the row allows (clipped to the braking capability a): the row stays
// feasible with |qdd| <= a at every tick and the limit is never crossed.
TEST(JointLimits, BrakingRowIsRecursivelyFeasibleAndStopsBeforeTheLimit) {
  JointLimitParams p = defaultJointLimits();
  const double dt = 1e-3;
  for (int i = 0; i < 7; ++i) {
    const double a = p.brake_decel_rad_s2(i);
    double q = p.q_max_rad(i) - 1.0, qd = p.qd_max_rad_s(i);
    double max_q = q;
    for (int k = 0; k < 5000; ++k) {
      Vec7<double> qv = Vec7<double>::Zero(), qdv = Vec7<double>::Zero(), lo, hi;
      qv(i) = q;
      qdv(i) = qd;
      jointAccelerationBounds(p, qv, qdv, dt, lo, hi);
      // Feasible with |qdd| <= a, except the last tick of the stop (<= 2 a, see header).
      const double cap = qd > a * dt ? a : 2.0 * a;
      ASSERT_GE(hi(i), -cap * (1 + 1e-9)) << "joint " << i << " tick " << k;
      const double qdd = std::fmin(std::fmax(hi(i), -cap), a);  // push to the bound
      q += dt * qd + 0.5 * dt * dt * qdd;
      qd += dt * qdd;
      max_q = std::fmax(max_q, q);
    }
    // Pushed onto the bound every tick, the joint ends exactly at the limit: allow only
    // floating-point rounding (1e-12 rad), not a crossing.
    EXPECT_LE(max_q, p.q_max_rad(i) + 1e-12)
        << "joint " << i << " over by " << max_q - p.q_max_rad(i);
    EXPECT_GT(max_q, p.q_max_rad(i) - 1e-3) << "joint " << i;  // ... and it gets close
    EXPECT_NEAR(qd, 0.0, 0.05) << "joint " << i;
  }
}

TEST(JointLimits, BeyondTheLimitTheRowAsksToMoveBack) {
  JointLimitParams p = defaultJointLimits();
  Vec7<double> q = Vec7<double>::Zero(), qd = Vec7<double>::Zero(), lo, hi;
  q(2) = p.q_max_rad(2) + 0.03;
  jointAccelerationBounds(p, q, qd, 1e-3, lo, hi);
  EXPECT_LT(hi(2), 0.0);  // must accelerate back
  // u_max = max(2 D'/dt, -a dt + gain D') with D' = -0.03 rad.
  EXPECT_NEAR(hi(2) * 1e-3, -p.brake_decel_rad_s2(2) * 1e-3 - p.return_gain_1_s * 0.03, 1e-12);
  EXPECT_LE(lo(2), hi(2));
}

// A held command (the drive repeats it for up to H more ticks, command_timing.hpp): where
// the row differs from the one-tick row, every qdd it allows keeps qd + j dt qdd within
// +-qd_max for j = 1..H+1, checked by stepping the held acceleration, and it is not tighter
// than that (its changed bound reaches qd_max after some j). It is never looser than the
// one-tick row; where it equals it, no qdd within the one-tick row holds every held
// velocity or none of the held ticks binds. H = 0 is the one-tick row, bit for bit.
TEST(JointLimits, HeldCommandKeepsTheVelocityWithinItsLimitAfterEveryHeldTick) {
  std::mt19937 rng(17);
  const double dt = 1e-3;
  int checked = 0;
  for (int hold = 0; hold <= 3; ++hold) {
    JointLimitParams p = defaultJointLimits();
    p.velocity_hold_ticks = hold;
    JointLimitParams one_tick = defaultJointLimits();
    for (int trial = 0; trial < 300; ++trial) {
      const Case c = randomCase(rng, p, 0.2);
      Vec7<double> lo, hi, lo1, hi1;
      jointAccelerationBounds(p, c.q, c.qd, dt, lo, hi);
      jointAccelerationBounds(one_tick, c.q, c.qd, dt, lo1, hi1);
      for (int i = 0; i < 7; ++i) {
        if (hold == 0) {
          ASSERT_EQ(lo(i), lo1(i));
          ASSERT_EQ(hi(i), hi1(i));
          continue;
        }
        EXPECT_LE(hi(i), hi1(i));  // never looser than the one-tick row
        EXPECT_GE(lo(i), lo1(i));
        if (hi(i) == hi1(i) && lo(i) == lo1(i)) {
          // unchanged: either no held tick binds within the one-tick row, or none can be held
          const double vmax = p.qd_max_rad_s(i);
          bool all_held_ok = true;
          for (int j = 2; j <= hold + 1; ++j)
            all_held_ok = all_held_ok && c.qd(i) + j * dt * hi(i) <= vmax * (1 + 1e-12) &&
                          c.qd(i) + j * dt * lo(i) >= -vmax * (1 + 1e-12);
          bool holdable = false;  // some qdd in [lo1, hi1] keeps every held tick in range
          for (int s = 0; s <= 1000 && !holdable; ++s) {
            const double qdd = lo1(i) + (hi1(i) - lo1(i)) * s / 1000.0;
            bool ok_all = true;
            for (int j = 1; j <= hold + 1; ++j)
              ok_all = ok_all && std::fabs(c.qd(i) + j * dt * qdd) <= vmax;
            holdable = ok_all;
          }
          EXPECT_TRUE(all_held_ok || !holdable) << "joint " << i << " hold " << hold;
          continue;
        }
        const double vmax = p.qd_max_rad_s(i);
        double worst_hi = -1e300, worst_lo = -1e300;
        for (int j = 1; j <= hold + 1; ++j) {
          const double v_hi = c.qd(i) + j * dt * hi(i), v_lo = c.qd(i) + j * dt * lo(i);
          EXPECT_LE(v_hi, vmax * (1 + 1e-12)) << "joint " << i << " j " << j;
          EXPECT_GE(v_lo, -vmax * (1 + 1e-12)) << "joint " << i << " j " << j;
          worst_hi = std::fmax(worst_hi, v_hi - vmax);
          worst_lo = std::fmax(worst_lo, -vmax - v_lo);
        }
        // tight: either the one-tick bound decides, or some held tick reaches qd_max
        if (hi(i) < hi1(i)) {
          EXPECT_NEAR(worst_hi, 0.0, 1e-9);
        }
        if (lo(i) > lo1(i)) {
          EXPECT_NEAR(worst_lo, 0.0, 1e-9);
        }
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 5000);
}
