// The whole step in closed loop on the model: tracking converges; with an obstacle in
// the path and E_safe = 0 the end effector stops at d_safe; S+ <= E_lim every tick.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstring>

#include "controller_fixture.hpp"

using namespace lwr;
using namespace lwr::control;
using namespace lwr::control::test;

namespace {
constexpr double kDt = 1e-3;
}

TEST(ControllerClosedLoop, TracksTheWayPointCycleWithinTheDesignTargets) {
  Plant plant;
  Controller ctrl;
  ControllerConfig cfg;
  cfg.energy.variant = EnergyVariant::kNone;  // scenario A: full dynamics
  const TrajectoryParams traj = squareCycle(plant.eePose());
  ASSERT_EQ(ctrl.configure(cfg, traj), Status::kOk);
  hal::TorqueCommandMsg cmd;
  StepReport rep;
  double max_ep = 0.0, max_eo = 0.0;
  const double t_end = traj.approach_duration_s + 4 * (traj.dwell_s + 1.5) + 0.2;
  int ticks = 0;
  while (plant.t_s < t_end) {
    ctrl.step(plant.measure(), noObstacle(plant.t_s), plant.t_s, cmd, rep);
    ASSERT_EQ(rep.mode, Mode::kTracking) << "t=" << plant.t_s << " faults=" << rep.faults;
    ASSERT_EQ(rep.faults & ~kObstacleStale, 0u);
    ASSERT_TRUE(withinLimits(cmd.tau_Nm, cfg));
    max_ep = std::fmax(max_ep, rep.tracking_error.head<3>().norm());
    max_eo = std::fmax(max_eo, rep.tracking_error.tail<3>().norm());
    for (int i = 0; i < kDof; ++i) {
      ASSERT_GE(plant.q(i), cfg.limits.q_min_rad(i));
      ASSERT_LE(plant.q(i), cfg.limits.q_max_rad(i));
    }
    plant.step(cmd.tau_Nm, kDt);
    ++ticks;
  }
  std::printf("tracking: %d ticks, max |e_p| = %.3e m, max |e_o| = %.3e rad\n", ticks, max_ep,
              max_eo);
  EXPECT_GT(ticks, 7000);
  EXPECT_LE(max_ep, 5e-3);  // scenario A targets (docs/scenarios.md §3)
  EXPECT_LE(max_eo, 2.3e-2);
  // Back at way-point 1 after a full cycle.
  EXPECT_LT((plant.eePose().p - traj.position_m[0]).norm(), 5e-3);
}

namespace {
struct StopRun {
  double min_d = 1e9, d_at_rest = 0.0, v_at_rest = 0.0, max_excess = -1e9;
  int applies = 0, binding = 0, not_tracking = 0;
};

// Way-point 1 -> 2 moves 0.3 m along +y; a sphere sits 0.45 m along +y from way-point 1.
StopRun runStop(EnergyVariant variant, double E_safe, double d_safe, double t_end) {
  Plant plant;
  Controller ctrl;
  ControllerConfig cfg;
  cfg.energy.variant = variant;
  cfg.energy.E_safe_J = E_safe;
  cfg.energy.k_N = 0.44;
  cfg.energy.d_safe_m = d_safe;
  cfg.energy.d_max_m = 1.5;
  const Pose<double> p0 = plant.eePose();
  TrajectoryParams traj = squareCycle(p0);
  traj.position_m[1] = p0.p + Vec3<double>(0.0, 0.30, 0.0);
  traj.rotation[1] = p0.R;
  EXPECT_EQ(ctrl.configure(cfg, traj), Status::kOk);
  const Vec3<double> centre = p0.p + Vec3<double>(0.0, 0.45, 0.0);
  hal::TorqueCommandMsg cmd;
  StepReport rep;
  StopRun r;
  const double t_rest = traj.approach_duration_s + traj.dwell_s + 1.5 + 0.25;
  while (plant.t_s < t_end) {
    ctrl.step(plant.measure(), sphereObstacle(centre, 0.05, plant.t_s), plant.t_s, cmd, rep);
    EXPECT_TRUE(withinLimits(cmd.tau_Nm, cfg));
    if (rep.mode != Mode::kTracking) ++r.not_tracking;
    if (rep.constraint_applies) {
      ++r.applies;
      if (rep.constraint_binding) ++r.binding;
      if (rep.mode == Mode::kTracking)
        r.max_excess = std::fmax(
            r.max_excess, (variant == EnergyVariant::kSignedDirectional ? rep.predicted_S_J
                                                                        : rep.predicted_energy_J) -
                              rep.E_lim_J);
    }
    r.min_d = std::fmin(r.min_d, rep.d_m);
    if (plant.t_s < t_rest) {
      r.d_at_rest = rep.d_m;
      r.v_at_rest = rep.v_m_s;
    }
    plant.step(cmd.tau_Nm, kDt);
  }
  std::printf(
      "stop run: applies %d binding %d not_tracking %d min_d %.6f d_at_rest %.6f v_at_rest %.2e "
      "max(S+ - E_lim) %.3e\n",
      r.applies, r.binding, r.not_tracking, r.min_d, r.d_at_rest, r.v_at_rest, r.max_excess);
  return r;
}
}  // namespace

TEST(ControllerClosedLoop, StopsAtDSafeWithZeroEnergy) {
  const double d_safe = 0.2;
  const StopRun r = runStop(EnergyVariant::kSignedDirectional, 0.0, d_safe, 2.6);
  EXPECT_EQ(r.not_tracking, 0);
  EXPECT_GT(r.binding, 100);               // the constraint did the stopping
  EXPECT_LE(r.max_excess, 1e-9);           // S+ <= E_lim at every tick (eq. 15)
  EXPECT_GE(r.min_d, d_safe - 1e-4);       // never inside d_safe (discretisation ~1e-7 m)
  EXPECT_NEAR(r.d_at_rest, d_safe, 2e-3);  // ... and it gets there: stops AT d_safe
  EXPECT_NEAR(r.v_at_rest, 0.0, 0.01);
}

TEST(ControllerClosedLoop, EnergyBelowLimitEveryTickWithNonZeroESafe) {
  const StopRun r = runStop(EnergyVariant::kSignedDirectional, 0.01, 0.2, 4.0);
  EXPECT_GT(r.applies, 3000);
  EXPECT_GT(r.binding, 10);
  EXPECT_LE(r.max_excess, 1e-9);
  EXPECT_EQ(r.not_tracking, 0);
}

// The cone variants: the point's (3-D cone) or the arm's (7-D cone) kinetic energy at
// the applied torque stays below E_lim every tick the QP point is used.
TEST(ControllerClosedLoop, ConeVariantsKeepTheirEnergyBelowTheLimit) {
  for (EnergyVariant v : {EnergyVariant::kPointKineticCone, EnergyVariant::kArmKineticCone}) {
    const StopRun r = runStop(v, 0.01, 0.2, 3.0);
    EXPECT_GT(r.applies, 2500) << toString(v);
    EXPECT_GT(r.binding, 10) << toString(v);
    EXPECT_LE(r.max_excess, 1e-6) << toString(v);  // solver cone tolerance, J
    EXPECT_LT(r.not_tracking, 30) << toString(v);  // fallbacks are reported, not hidden
  }
}

#if defined(LWR_CONTROL_HAS_QP_TEXT_FORMAT)
// Any tick's QP can be dumped (solver tool's replay format) and re-solved cold to the
// torque the controller applied.
TEST(ControllerClosedLoop, DumpsAndReplaysTheQpOfATick) {
  Plant plant;
  Controller ctrl;
  ControllerConfig cfg;
  const Pose<double> p0 = plant.eePose();
  ASSERT_EQ(ctrl.configure(cfg, squareCycle(p0)), Status::kOk);
  const Vec3<double> centre = p0.p + Vec3<double>(0.0, 0.45, 0.0);
  hal::TorqueCommandMsg cmd;
  StepReport rep;
  int checked = 0;
  static char buf[Controller::kQpDumpCapacity];
  for (int k = 0; k < 2000; ++k) {
    ctrl.step(plant.measure(), sphereObstacle(centre, 0.05, plant.t_s), plant.t_s, cmd, rep);
    if (k % 250 == 249 && rep.mode == Mode::kTracking) {
      const std::size_t n = ctrl.dumpLastQp(buf, sizeof buf, "control_tick");
      ASSERT_GT(n, 100u);
      EXPECT_EQ(std::strncmp(buf, "qp control_tick 7 8 1 7\n", 24), 0);
      EXPECT_EQ(ctrl.dumpLastQp(buf, 10, "x"), 0u);  // too small: refused, not truncated
      QpWorkspace ws{};
      QpSolution sol{};
      qp::Settings st;
      st.warm_start = false;
      ASSERT_EQ(qp::solve(ctrl.lastProblem(), ws, sol, st), qp::SolveStatus::kOptimal);
      EXPECT_LT((sol.x - rep.tau_Nm).norm(), 1e-6 * (1 + rep.tau_Nm.norm()));
      ++checked;
    }
    plant.step(cmd.tau_Nm, kDt);
  }
  EXPECT_GE(checked, 6);
}
#endif

// Limit margin (docs/controller.md): the QP rows enforce qd_max (1 - m) and the
// position range shrunk by m x half-range; the plant (integrated here at 0.1 ms
// substeps, not the controller's one-step Euler prediction) stays within the TRUE limits
// while the tightened velocity rows are active.
TEST(ControllerClosedLoop, LimitMarginKeepsThePlantInsideTheTrueLimits) {
  Plant plant;
  Controller ctrl;
  ControllerConfig cfg;
  cfg.energy.variant = EnergyVariant::kNone;
  cfg.limit_margin = 0.02;
  // Joint 0 (the base) nearly at its velocity limit: shrink its limit to make the rows bind.
  cfg.limits.qd_max_rad_s(0) = 0.25;
  const TrajectoryParams traj = squareCycle(plant.eePose(), 0.35, 0.1, 0.5);
  ASSERT_EQ(ctrl.configure(cfg, traj), Status::kOk);
  const JointLimitParams& ql = ctrl.qpLimits();
  for (int i = 0; i < kDof; ++i) {
    const double half = 0.5 * (cfg.limits.q_max_rad(i) - cfg.limits.q_min_rad(i));
    EXPECT_DOUBLE_EQ(ql.qd_max_rad_s(i), 0.98 * cfg.limits.qd_max_rad_s(i));
    EXPECT_DOUBLE_EQ(ql.q_max_rad(i), cfg.limits.q_max_rad(i) - 0.02 * half);
    EXPECT_DOUBLE_EQ(ql.q_min_rad(i), cfg.limits.q_min_rad(i) + 0.02 * half);
    EXPECT_EQ(ql.tau_max_Nm(i), cfg.limits.tau_max_Nm(i));
  }
  hal::TorqueCommandMsg cmd;
  StepReport rep;
  double max_ratio = 0.0;
  int rows_active = 0;
  while (plant.t_s < 4.0) {
    ctrl.step(plant.measure(), noObstacle(plant.t_s), plant.t_s, cmd, rep);
    ASSERT_TRUE(withinLimits(cmd.tau_Nm, cfg));
    if (rep.active_rows > 0) ++rows_active;
    for (int s = 0; s < 10; ++s) plant.step(cmd.tau_Nm, kDt / 10);
    for (int i = 0; i < kDof; ++i) {
      max_ratio = std::fmax(max_ratio, std::fabs(plant.qd(i)) / cfg.limits.qd_max_rad_s(i));
      ASSERT_GE(plant.q(i), cfg.limits.q_min_rad(i));
      ASSERT_LE(plant.q(i), cfg.limits.q_max_rad(i));
    }
  }
  std::printf("limit margin 2%%: %d ticks with a joint-limit row active, max |qd|/qd_max %.5f\n",
              rows_active, max_ratio);
  EXPECT_GT(rows_active, 10);
  EXPECT_GT(max_ratio, 0.95);  // the rows really bound the motion near the limit
  EXPECT_LE(max_ratio, 1.0);   // the TRUE limit, no tolerance
}

// Time scaling in closed loop: when the arm cannot follow (a joint-speed limit far below
// what the reference needs), the rate drops, the tracking error stays bounded and the
// cycle takes longer; with the scaling off the same run lags far behind the reference.
TEST(ControllerClosedLoop, TimeScalingSlowsTheReferenceInsteadOfLagging) {
  auto run = [](bool scaling, double& max_err, double& min_rate, double& phase_end) {
    Plant plant;
    Controller ctrl;
    ControllerConfig cfg;
    cfg.energy.variant = EnergyVariant::kNone;
    cfg.time_scaling.enabled = scaling;
    cfg.limits.qd_max_rad_s.setConstant(0.12);  // far too slow for 1 s moves
    const TrajectoryParams traj = squareCycle(plant.eePose(), 1.0, 0.1, 0.5);
    EXPECT_EQ(ctrl.configure(cfg, traj), Status::kOk);
    hal::TorqueCommandMsg cmd;
    StepReport rep;
    max_err = 0.0;
    min_rate = 1.0;
    while (plant.t_s < 6.0) {
      ctrl.step(plant.measure(), noObstacle(plant.t_s), plant.t_s, cmd, rep);
      EXPECT_EQ(rep.mode, Mode::kTracking);
      max_err = std::fmax(max_err, rep.tracking_error.head<3>().norm());
      min_rate = std::fmin(min_rate, rep.phase_rate);
      plant.step(cmd.tau_Nm, kDt);
    }
    phase_end = rep.phase_s;
  };
  double e_on, r_on, s_on, e_off, r_off, s_off;
  run(true, e_on, r_on, s_on);
  run(false, e_off, r_off, s_off);
  std::printf(
      "time scaling: max |e_p| %.4f m (off: %.4f m), min rate %.3f, phase %.3f s at "
      "t = 6 s\n",
      e_on, e_off, r_on, s_on);
  EXPECT_EQ(r_off, 1.0);
  EXPECT_NEAR(s_off, 6.0, 2e-3);
  EXPECT_LT(r_on, 0.9);
  EXPECT_LT(s_on, 5.5);  // the reference waited
  EXPECT_LT(e_on, 0.5 * e_off);
}
