// Retreat at full available torque (Mode::kRetreat, docs/controller.md "Retreat").
// Random states (fixed seed) with an obstacle approaching the end effector faster than the
// energy row can follow: the tracking QP is infeasible and the controller retreats. For
// every such state:
//  (a) the command is within the torque box and satisfies the joint-limit rows 0..6 of
//      the tracking QP (lastProblem(): the same rows the retreat LP uses);
//  (b) optimality: checked here against two feasible points the LP cannot beat it by (the
//      damped braking torque when it satisfies the rows, and 2000 random feasible
//      perturbations of the retreat point), and against an INDEPENDENT LP solver: with
//      LWR_RETREAT_DUMP=<file> the LP data and the controller's torque are written to
//      <file>, and tests/control/retreat_linprog_oracle.py (scipy.optimize.linprog, HiGHS)
//      solves  max -n^T a_C  over the same constraints and requires the controller's value
//      within 1 % (CTest control_retreat_linprog, host only);
//  (c) the torque is finite, and non-finite obstacle data never produces a non-finite one.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>

#include "controller_fixture.hpp"

using namespace lwr;
using namespace lwr::control;
using namespace lwr::control::test;

namespace {

constexpr double kDt = 1e-3;

// Feasibility of tau for the box and rows 0..6 of p (the retreat LP's constraint set),
// to a relative tolerance.
bool withinBoxAndLimitRows(const QpProblem& p, const Vec7<double>& tau, double rel) {
  for (int i = 0; i < kDof; ++i) {
    if (tau(i) < p.lb(i) - rel * (1.0 + std::fabs(p.lb(i)))) return false;
    if (tau(i) > p.ub(i) + rel * (1.0 + std::fabs(p.ub(i)))) return false;
  }
  const Vec7<double> Ax = p.A.topRows<kDof>() * tau;
  for (int r = 0; r < kDof; ++r) {
    if (Ax(r) < p.lbA(r) - rel * (1.0 + std::fabs(p.lbA(r)))) return false;
    if (Ax(r) > p.ubA(r) + rel * (1.0 + std::fabs(p.ubA(r)))) return false;
  }
  return true;
}

struct Case {
  Vec7<double> q, qd;
  Vec3<double> n;  // unit, from the EE towards the obstacle
  double d_m = 0.0, speed_m_s = 0.0;
};

Case randomCase(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const JointLimitParams lim = defaultJointLimits();
  Case c;
  for (int i = 0; i < kDof; ++i) {
    // Inside the limits (60 % of the range around the middle) and up to half the max speed.
    const double mid = 0.5 * (lim.q_min_rad(i) + lim.q_max_rad(i));
    const double half = 0.5 * (lim.q_max_rad(i) - lim.q_min_rad(i));
    c.q(i) = mid + 0.6 * half * u(rng);
    c.qd(i) = 0.5 * lim.qd_max_rad_s(i) * u(rng);
  }
  do {
    c.n = Vec3<double>(u(rng), u(rng), u(rng));
  } while (c.n.norm() < 0.2);
  c.n.normalize();
  c.d_m = 0.05 + 0.6 * (0.5 * (u(rng) + 1.0));                   // zone 2 (d < 0.8 m) mostly ...
  if (u(rng) > 0.5) c.d_m = 0.8 + 0.6 * (0.5 * (u(rng) + 1.0));  // ... and zone 1
  c.speed_m_s = 1.6 + 3.0 * (0.5 * (u(rng) + 1.0));              // 1.6 .. 4.6 m/s (bound 5 m/s)
  return c;
}

class Retreat : public ::testing::Test {
 protected:
  void SetUp() override {
    cfg.energy.variant = EnergyVariant::kSignedDirectional;
    ASSERT_TRUE(cfg.retreat_when_infeasible);  // the default (docs/controller.md)
  }

  // One controller tick from a fresh start at the case's state; max_work >= 0 replaces the
  // tick's work budget configure() set (-1: keep it).
  void stepCase(const Case& c, Controller& ctrl, StepReport& rep, hal::TorqueCommandMsg& cmd,
                int max_work = -1) {
    Plant plant;
    plant.q = c.q;
    plant.qd = c.qd;
    const Pose<double> p0 = plant.eePose();
    ASSERT_EQ(ctrl.configure(cfg, squareCycle(p0)), Status::kOk);
    if (max_work >= 0) ctrl.solverSettings().max_work = max_work;
    const double r = 0.1;
    // Sphere surface at distance d from the EE capsule's axis point (capsule radius 0.06).
    const Vec3<double> centre = p0.p + (c.d_m + r + cfg.ee_radius_m) * c.n;
    hal::ObstacleMsg ob = sphereObstacle(centre, r, 0.0);
    ob.has_velocity = true;
    ob.velocity_m_s = -c.speed_m_s * c.n;
    ctrl.step(plant.measure(), ob, 0.0, cmd, rep);
  }

  ControllerConfig cfg;
};

TEST_F(Retreat, RandomApproachingStatesRetreatWithinLimitsAndOptimal) {
  std::mt19937 rng(20261213);
  std::FILE* dump = nullptr;
  if (const char* path = std::getenv("LWR_RETREAT_DUMP")) {
    dump = std::fopen(path, "w");
    ASSERT_NE(dump, nullptr) << path;
  }
  int retreats = 0, tried = 0, braking_comparable = 0;
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (; tried < 3000 && retreats < 400; ++tried) {
    const Case c = randomCase(rng);
    Controller ctrl;
    StepReport rep;
    hal::TorqueCommandMsg cmd;
    stepCase(c, ctrl, rep, cmd);
    // (c) always finite and within the torque limits.
    ASSERT_TRUE(cmd.tau_Nm.allFinite());
    ASSERT_TRUE(withinLimits(cmd.tau_Nm, cfg));
    if (!rep.retreat_solved) continue;
    // The retreat is computed only when the tracking QP failed with the limit applying.
    ASSERT_TRUE(rep.constraint_applies);
    ASSERT_TRUE(rep.solver_status != qp::SolveStatus::kOptimal ||
                (rep.faults & kQpSolutionRejected) != 0u)
        << "tracking QP solved and accepted: no retreat";
    ASSERT_EQ(rep.mode, Mode::kRetreat);
    ++retreats;
    const QpProblem& p = ctrl.lastProblem();
    const Vec7<double> tau = cmd.tau_Nm;
    // (a) box and joint-limit rows (the command is the retreat point, unclamped).
    EXPECT_TRUE(withinBoxAndLimitRows(p, tau, 1e-6)) << "case " << tried;
    EXPECT_GT(rep.limits_active, 0) << "retreat point not on a torque/limit bound";
    // The LP objective: a = row 7 of the tracking QP (signed energy row, J_C M^-1); the
    // retreat acceleration is -(a tau) + const, so a smaller a tau is a larger retreat.
    const Row7<double> a = p.A.row(kQpEnergyRow);
    const double obj = a.dot(tau);
    // The reported retreat acceleration is the same quantity up to the constant.
    EXPECT_NEAR(rep.retreat_accel_m_s2, rep.retreat_accel_max_m_s2,
                1e-9 * (1.0 + std::fabs(rep.retreat_accel_max_m_s2)));
    // (b) no feasible point found by perturbation beats it by more than 1e-4 of the LP
    // range |a| |tau_max| (it is the LP optimum up to the QP regularisation, see
    // controller.cpp solveRetreat).
    const double scale = a.norm() * cfg.limits.tau_max_Nm.norm();
    for (int s = 0; s < 2000; ++s) {
      Vec7<double> delta;
      for (int i = 0; i < kDof; ++i) delta(i) = u(rng);
      const Vec7<double> t2 = tau + (s % 2 == 0 ? 1.0 : 0.01) * delta;
      if (!withinBoxAndLimitRows(p, t2, 0.0)) continue;
      EXPECT_GE(a.dot(t2), obj - 1e-4 * scale) << "case " << tried << " perturbation " << s;
    }
    // Damped braking (the fallback before kRetreat) is an LP-feasible point when it meets
    // the rows: the retreat must be at least as good.
    Data<double> data;
    ASSERT_EQ(updateModel(ctrl.model(), data, c.q, c.qd), Status::kOk);
    Vec7<double> brake = data.g - cfg.brake_damping_1_s * (data.M * c.qd);
    double sc = 1.0;
    for (int i = 0; i < kDof; ++i) {
      const double damp = brake(i) - data.g(i);
      const double room =
          damp > 0.0 ? cfg.limits.tau_max_Nm(i) - data.g(i) : cfg.limits.tau_max_Nm(i) + data.g(i);
      if (std::fabs(damp) > room) sc = std::fmin(sc, room / std::fabs(damp));
    }
    brake = data.g + sc * (brake - data.g);
    if (withinBoxAndLimitRows(p, brake, 0.0)) {
      ++braking_comparable;
      EXPECT_LE(obj, a.dot(brake) + 1e-4 * scale) << "case " << tried;
    }
    if (dump != nullptr) {
      std::fprintf(dump, "case %d\n", tried);
      auto put = [&](const char* tag, const double* v, int n) {
        std::fprintf(dump, "%s", tag);
        for (int i = 0; i < n; ++i) std::fprintf(dump, " %a", v[i]);
        std::fprintf(dump, "\n");
      };
      const Eigen::Matrix<double, kDof, kDof, Eigen::RowMajor> A7 = p.A.topRows<kDof>();
      const Vec7<double> lbA = p.lbA.head<kDof>(), ubA = p.ubA.head<kDof>();
      put("a", a.data(), kDof);
      put("lb", p.lb.data(), kDof);
      put("ub", p.ub.data(), kDof);
      put("A", A7.data(), kDof * kDof);
      put("lbA", lbA.data(), kDof);
      put("ubA", ubA.data(), kDof);
      put("tau", tau.data(), kDof);
      // retreat acceleration = c0 - a tau (c0 = a b - n^T Jdot_v qd, eq. 13, 14)
      const double c0 = rep.retreat_accel_m_s2 + obj;
      put("c0", &c0, 1);
    }
  }
  if (dump != nullptr) std::fclose(dump);
  std::printf("retreat cases: %d of %d random states (%d with damped braking LP-feasible)\n",
              retreats, tried, braking_comparable);
  EXPECT_GE(retreats, 100) << "too few infeasible approaching states generated";
}

TEST_F(Retreat, SwitchOffKeepsDampedBrakingAndReportsTheMaximum) {
  cfg.retreat_when_infeasible = false;
  std::mt19937 rng(7);
  int seen = 0;
  for (int k = 0; k < 2000 && seen < 50; ++k) {
    const Case c = randomCase(rng);
    Controller ctrl;
    StepReport rep;
    hal::TorqueCommandMsg cmd;
    stepCase(c, ctrl, rep, cmd);
    ASSERT_TRUE(cmd.tau_Nm.allFinite());
    if (!rep.retreat_solved) continue;
    ++seen;
    EXPECT_EQ(rep.mode, Mode::kDampedBraking);
    // Damped braking retreats no faster than the maximum available.
    EXPECT_LE(rep.retreat_accel_m_s2,
              rep.retreat_accel_max_m_s2 + 1e-4 * (1.0 + std::fabs(rep.retreat_accel_max_m_s2)));
  }
  EXPECT_GE(seen, 10);
}

TEST_F(Retreat, NonFiniteAndHugeObstacleDataNeverGiveANonFiniteTorque) {
  std::mt19937 rng(11);
  const double bad[] = {std::nan(""), INFINITY, -INFINITY, 1e300, -1e300, 4.99, 1e-300};
  for (int k = 0; k < 200; ++k) {
    const Case c = randomCase(rng);
    Plant plant;
    plant.q = c.q;
    plant.qd = c.qd;
    const Pose<double> p0 = plant.eePose();
    Controller ctrl;
    ASSERT_EQ(ctrl.configure(cfg, squareCycle(p0)), Status::kOk);
    hal::ObstacleMsg ob = sphereObstacle(p0.p + (c.d_m + 0.16) * c.n, 0.1, 0.0);
    ob.has_velocity = true;
    ob.velocity_m_s = -c.speed_m_s * c.n;
    ob.velocity_m_s(k % 3) = bad[k % 7];
    if (k % 5 == 0) ob.position_m(k % 3) = bad[(k / 5) % 7];
    StepReport rep;
    hal::TorqueCommandMsg cmd;
    ctrl.step(plant.measure(), ob, 0.0, cmd, rep);
    ASSERT_TRUE(cmd.tau_Nm.allFinite()) << k;
    ASSERT_TRUE(withinLimits(cmd.tau_Nm, cfg)) << k;
    EXPECT_TRUE(std::isfinite(rep.retreat_accel_m_s2)) << k;
    EXPECT_TRUE(std::isfinite(rep.retreat_accel_max_m_s2)) << k;
  }
}

// The most expensive unit the work meter charges (qp/work_meter.hpp).
int maxUnitPrice() {
  int m = 0;
  for (int u = 0; u < qp::kNumWorkUnits; ++u)
    for (int size = 0; size < qp::price::kSizes; ++size)
      m = std::max(m, qp::price::of(static_cast<qp::WorkUnit>(u), size));
  return m;
}

// The tracking solve stops at its cap, the tick's budget less the retreat's reserve
// (qp::controllerRetreatReserveWork, docs/targets.md §4 "Tick certificate"). With the tick's
// budget cut to the reserve alone the tracking solve can pay for nothing; the retreat still
// runs on the reserve, and where it does not finish (its point not accepted while the same
// tick may retreat with the full budget) it has spent all of the reserve but less than
// one unit: it stopped for want of budget, nothing else. The command is finite and within the
// limits in every case. How many retreats finish within the reserve is printed, not asserted: the
// reserve is a floor the tracking solve cannot take, chosen in the fault campaign (docs/targets.md
// §4), not the worst retreat. For both classes with a reserve: the cones, and the signed row with
// the whole-arm rows.
TEST_F(Retreat, TrackingSolveAtItsCapLeavesTheRetreatItsReserve) {
  struct Class {
    EnergyVariant variant;
    bool whole_arm;
  };
  const int max_unit = maxUnitPrice();
  for (const Class k : {Class{EnergyVariant::kPointKineticCone, false},
                        Class{EnergyVariant::kArmKineticCone, false},
                        Class{EnergyVariant::kSignedDirectional, true}}) {
    cfg.energy.variant = k.variant;
    cfg.whole_arm.enabled = k.whole_arm;
    const int reserve = qp::controllerRetreatReserveWork(
        k.variant != EnergyVariant::kSignedDirectional, k.whole_arm);
    ASSERT_GT(reserve, max_unit);
    std::mt19937 rng(20261225);
    int ran = 0, finished = 0, out_of_reserve = 0, full_budget_retreats = 0;
    for (int tried = 0; tried < 1500; ++tried) {
      const Case c = randomCase(rng);
      static Controller full, capped;  // static: a Controller is large
      StepReport rep_full, rep_capped;
      hal::TorqueCommandMsg cmd_full, cmd_capped;
      stepCase(c, full, rep_full, cmd_full);
      stepCase(c, capped, rep_capped, cmd_capped, reserve);
      ASSERT_EQ(capped.trackingSolveSettings().max_work, 0);
      ASSERT_TRUE(lwr::allFinite(cmd_capped.tau_Nm)) << tried;
      ASSERT_TRUE(withinLimits(cmd_capped.tau_Nm, cfg)) << tried;
      EXPECT_LE(rep_capped.solver_work, reserve) << tried;
      if (rep_capped.solver_work == 0) continue;  // no retreat ran (the tracking solve paid 0)
      ++ran;
      EXPECT_NE(rep_capped.faults & kTickBudgetExhausted, 0u) << tried;
      if (rep_capped.retreat_solved) {
        ++finished;
        EXPECT_EQ(rep_capped.mode, Mode::kRetreat) << tried;
      } else {
        ++out_of_reserve;
        EXPECT_GT(rep_capped.solver_work, reserve - max_unit) << "case " << tried;
        if (rep_full.retreat_solved) ++full_budget_retreats;
      }
    }
    std::printf(
        "%s%s: reserve %d, %d retreats ran on it, %d finished, %d ran out of it (in %d of these "
        "ticks the full budget retreats)\n",
        toString(k.variant), k.whole_arm ? " + whole-arm rows" : "", reserve, ran, finished,
        out_of_reserve, full_budget_retreats);
    EXPECT_GE(ran, 50) << toString(k.variant);
  }
}

}  // namespace

// configure() starts the controller afresh: a controller that has retreated before gives, bit
// for bit, the torque, status word and fault flags of a new one (the retreat QP's warm start
// included). Replay bundles rely on it: each pack is configured afresh and must replay the
// same alone as after the packs before it.
TEST_F(Retreat, ReconfiguredControllerRetreatsAsANewOne) {
  std::mt19937 rng(20261225);
  static Controller reused;  // static: a Controller is large
  int retreats = 0;
  for (int tried = 0; tried < 2000 && retreats < 100; ++tried) {
    const Case c = randomCase(rng);
    StepReport rep_reused, rep_new;
    hal::TorqueCommandMsg cmd_reused, cmd_new;
    stepCase(c, reused, rep_reused, cmd_reused);
    static Controller fresh;
    fresh = Controller{};
    stepCase(c, fresh, rep_new, cmd_new);
    ASSERT_EQ(std::memcmp(cmd_reused.tau_Nm.data(), cmd_new.tau_Nm.data(), sizeof(double) * 7), 0)
        << "case " << tried;
    ASSERT_EQ(cmd_reused.status_word, cmd_new.status_word) << "case " << tried;
    ASSERT_EQ(cmd_reused.fault_flags, cmd_new.fault_flags) << "case " << tried;
    retreats += rep_new.retreat_solved ? 1 : 0;
  }
  EXPECT_GE(retreats, 100);
}
