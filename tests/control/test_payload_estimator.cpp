// Online payload estimation (payload_estimator.hpp, docs/controller.md "Payload
// estimation"). The oracle for "a payload on the plant" is the project's own dynamics with
// the point mass merged into link_7 (combined mass, COM and inertia by the parallel-axis
// theorem, as host_sim/faults/plant_faults.hpp does for the ODE chain): M, b, g of that
// model come from the CRBA/RNEA, independently of the estimator's J_p^T J_p formulation.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <random>

#include "controller_fixture.hpp"
#include "lwr/control/payload_estimator.hpp"

using namespace lwr;
using namespace lwr::control;
using namespace lwr::control::test;

namespace {

constexpr double kDt = 1e-3;
const Vec3<double> kCom(0.0, 0.0, 0.05);  // 5 cm from the flange (campaign payload point)

// The LWR4 model with a point mass m at com (link_7 frame) merged into link_7.
Model<double> withPayload(double m, const Vec3<double>& com) {
  Model<double> model = makeLwr4Model<double>();
  if (m <= 0.0) return model;
  const int j = kDof - 1;
  const double m1 = model.mass_kg[j], mt = m1 + m;
  const Vec3<double> c1 = model.com_m[j];
  const Vec3<double> c = (m1 * c1 + m * com) / mt;
  auto shift = [](double mass, const Vec3<double>& r) {
    return Mat3<double>(mass * (r.squaredNorm() * Mat3<double>::Identity() - r * r.transpose()));
  };
  model.inertia_com_kgm2[j] = model.inertia_com_kgm2[j] + shift(m1, c1 - c) + shift(m, com - c);
  model.mass_kg[j] = mt;
  model.com_m[j] = c;
  return model;
}

double relErr(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return (a - b).cwiseAbs().maxCoeff() / (1.0 + b.cwiseAbs().maxCoeff());
}

// Open-loop-ish excitation on a plant carrying m_true: joint PD around a sinusoidal
// reference plus NOMINAL gravity compensation (the payload is unknown), the estimator fed
// exactly as the controller feeds it. Optional external tool force F_ext (N, base frame) at
// the payload point applied on the plant during [t_force, t_end) (a "contact").
struct OpenLoopRun {
  double m_hat_end = 0.0;
  double t_within_5pct = -1.0;  // first time |m_hat - m_true| <= 5 % m_true, staying there
  double max_step = 0.0;        // max |m_hat_k - m_hat_{k-1}|
  double max_m_hat = -1.0, min_m_hat = 1e9;
  PayloadEstimatorState state{};
};

OpenLoopRun runOpenLoop(double m_true, double m_max, double t_end, const PayloadEstimatorParams& p,
                        double t_force = 1e9, const Vec3<double>& F_ext = Vec3<double>::Zero(),
                        bool freeze_during_force = false, PayloadEstimatorState init = {}) {
  Plant plant;
  plant.model = withPayload(m_true, kCom);
  const Model<double> nominal = makeLwr4Model<double>();
  Data<double> nd;
  OpenLoopRun run;
  run.state = init;
  const Vec7<double> q0 = plant.q;
  Vec7<double> qd_prev = plant.qd, tau_prev = Vec7<double>::Zero();
  bool have_prev = false;
  double settled_since = -1.0;
  while (plant.t_s < t_end - 0.5 * kDt) {  // tick count, not float luck
    const double t = plant.t_s;
    const Vec7<double> q = plant.q, qd = plant.qd;
    EXPECT_EQ(updateModel(nominal, nd, q, qd), Status::kOk);
    PayloadPoint point;
    EXPECT_EQ(payloadPointTerms(nominal, nd, kCom, qd, point), Status::kOk);
    const bool forced = t >= t_force - 0.5 * kDt;
    if (have_prev) {
      Vec7<double> r, y;
      const PayloadSample sample{nd.M, nd.b, qd, qd_prev, tau_prev, kDt};
      EXPECT_EQ(payloadResidual(sample, point, nominal.gravity_m_s2, r, y), Status::kOk);
      const double before = run.state.m_hat_kg;
      EXPECT_EQ(
          updatePayloadEstimate(p, m_max, kDt, r, y, forced && freeze_during_force, run.state),
          Status::kOk);
      run.max_step = std::fmax(run.max_step, std::fabs(run.state.m_hat_kg - before));
    }
    run.max_m_hat = std::fmax(run.max_m_hat, run.state.m_hat_kg);
    run.min_m_hat = std::fmin(run.min_m_hat, run.state.m_hat_kg);
    if (m_true > 0.0 && std::fabs(run.state.m_hat_kg - m_true) <= 0.05 * m_true) {
      if (settled_since < 0.0) settled_since = t;
    } else {
      settled_since = -1.0;
    }
    // Excitation: 0.3 rad, 0.4-0.9 Hz per joint (stays well inside the limits from home).
    Vec7<double> q_ref;
    for (int i = 0; i < kDof; ++i)
      q_ref(i) = q0(i) + 0.3 * std::sin(2.0 * M_PI * (0.4 + 0.07 * i) * t + 0.5 * i);
    const Vec7<double> tau = nd.g + 200.0 * (nd.M * (q_ref - q)) - 25.0 * (nd.M * qd);
    // The plant sees tau (+ J_p^T F_ext during the "contact").
    Vec7<double> tau_plant = tau;
    if (forced) tau_plant += point.J_p.transpose() * F_ext;
    qd_prev = qd;
    tau_prev = tau;
    have_prev = true;
    plant.step(tau_plant, kDt);
  }
  run.m_hat_end = run.state.m_hat_kg;
  run.t_within_5pct = settled_since;
  return run;
}

}  // namespace

// The payload terms added to the nominal model equal the merged-link model's M, g, b.
TEST(PayloadEstimator, AddedPayloadTermsEqualTheMergedLinkModel) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Model<double> nominal = makeLwr4Model<double>();
  for (double m : {0.5, 3.0}) {
    const Model<double> merged = withPayload(m, kCom);
    for (int trial = 0; trial < 20; ++trial) {
      Vec7<double> q, qd;
      for (int i = 0; i < kDof; ++i) {
        q(i) = 0.8 * u(rng) * nominal.q_max_rad[i];
        qd(i) = 1.5 * u(rng);
      }
      Data<double> dn, dm;
      ASSERT_EQ(updateModel(nominal, dn, q, qd), Status::kOk);
      ASSERT_EQ(updateModel(merged, dm, q, qd), Status::kOk);
      PayloadPoint point;
      ASSERT_EQ(payloadPointTerms(nominal, dn, kCom, qd, point), Status::kOk);
      addPayloadToModel(m, point, nominal.gravity_m_s2, true, dn);
      EXPECT_LT(relErr(dn.M, dm.M), 1e-12) << "m " << m << " trial " << trial;
      EXPECT_LT(relErr(dn.g, dm.g), 1e-12) << "m " << m << " trial " << trial;
      EXPECT_LT(relErr(dn.b, dm.b), 1e-12) << "m " << m << " trial " << trial;
    }
  }
}

TEST(PayloadEstimator, ConvergesToTheTruePayloadOnTheModelPlant) {
  PayloadEstimatorParams p;
  p.enabled = true;
  p.com_m = kCom;
  for (double m_true : {0.5, 1.0, 2.0, 3.0}) {
    const OpenLoopRun r = runOpenLoop(m_true, 3.0, 3.0, p);
    std::printf("payload %.1f kg: m_hat(3 s) = %.5f kg, within 5%% from t = %.3f s\n", m_true,
                r.m_hat_end, r.t_within_5pct);
    // Stated: within 1 % (+ 5 g) after 3 s, within 5 % from 1.0 s on (T = 0.2 s low pass,
    // 10 kg/s rate limit).
    EXPECT_NEAR(r.m_hat_end, m_true, 0.01 * m_true + 0.005);
    EXPECT_GE(r.t_within_5pct, 0.0);
    EXPECT_LE(r.t_within_5pct, 1.0);
    EXPECT_LE(r.max_step, p.max_rate_kg_s * kDt * (1.0 + 1e-12));  // rate limit
    EXPECT_GE(r.min_m_hat, 0.0);
    EXPECT_LE(r.max_m_hat, 3.0);
  }
  // No payload: stays near zero (never negative).
  const OpenLoopRun r0 = runOpenLoop(0.0, 3.0, 3.0, p);
  EXPECT_GE(r0.min_m_hat, 0.0);
  EXPECT_LT(r0.m_hat_end, 0.01);
}

TEST(PayloadEstimator, EstimateIsClampedToTheRatedRange) {
  PayloadEstimatorParams p;
  p.enabled = true;
  p.com_m = kCom;
  // 5 kg on the plant, rated 3 kg: saturates at exactly 3 kg, never above.
  const OpenLoopRun r = runOpenLoop(5.0, 3.0, 2.0, p);
  EXPECT_EQ(r.m_hat_end, 3.0);
  EXPECT_LE(r.max_m_hat, 3.0);
  // A residual that reads as negative mass (the plant lighter than the model): held at 0.
  PayloadEstimatorState s;
  Vec7<double> y;
  y << 1.0, -2.0, 0.5, 3.0, 0.0, 1.0, 0.2;
  for (int k = 0; k < 2000; ++k) {
    ASSERT_EQ(updatePayloadEstimate(p, 3.0, kDt, Vec7<double>(-1.5 * y), y, false, s), Status::kOk);
    ASSERT_EQ(s.m_hat_kg, 0.0);
  }
  // Rated 0 kg: always 0.
  PayloadEstimatorState s0;
  for (int k = 0; k < 100; ++k)
    ASSERT_EQ(updatePayloadEstimate(p, 0.0, kDt, Vec7<double>(2.0 * y), y, false, s0), Status::kOk);
  EXPECT_EQ(s0.m_hat_kg, 0.0);
}

TEST(PayloadEstimator, FreezeHoldsTheEstimateUnderAContactForce) {
  PayloadEstimatorParams p;
  p.enabled = true;
  p.com_m = kCom;
  // A 30 N downward push at the tool from t = 2 s: indistinguishable from +3 kg of payload
  // by the residual. Without the freeze the estimate is dragged up; with it, held exactly.
  const Vec3<double> F(0.0, 0.0, -30.0);
  const OpenLoopRun learn = runOpenLoop(1.0, 3.0, 3.5, p, 2.0, F, false);
  const OpenLoopRun frozen = runOpenLoop(1.0, 3.0, 3.5, p, 2.0, F, true);
  const OpenLoopRun ref = runOpenLoop(1.0, 3.0, 2.0, p);  // the same run up to the contact
  std::printf("contact 30 N: learning %.4f kg, frozen %.4f kg (before contact %.4f kg)\n",
              learn.m_hat_end, frozen.m_hat_end, ref.m_hat_end);
  EXPECT_GT(learn.m_hat_end, 2.5);             // the force is read as payload ...
  EXPECT_EQ(frozen.m_hat_end, ref.m_hat_end);  // ... unless frozen: bit-identical hold
  EXPECT_TRUE(frozen.state.frozen);
  EXPECT_NEAR(frozen.m_hat_end, 1.0, 0.02);
}

TEST(PayloadEstimator, RejectsNonFiniteInputAndInvalidParameters) {
  PayloadEstimatorParams p;
  p.enabled = true;
  PayloadEstimatorState s;
  Vec7<double> y = Vec7<double>::Constant(2.0), r = Vec7<double>::Constant(3.0);
  for (int k = 0; k < 500; ++k)
    ASSERT_EQ(updatePayloadEstimate(p, 3.0, kDt, r, y, false, s), Status::kOk);
  const PayloadEstimatorState before = s;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  Vec7<double> bad = r;
  bad(3) = nan;
  EXPECT_EQ(updatePayloadEstimate(p, 3.0, kDt, bad, y, false, s), Status::kNonFiniteInput);
  bad = y;
  bad(0) = inf;
  EXPECT_EQ(updatePayloadEstimate(p, 3.0, kDt, r, bad, false, s), Status::kNonFiniteInput);
  bad = y;
  bad(6) = 1e300;  // finite, but y^T y overflows
  EXPECT_EQ(updatePayloadEstimate(p, 3.0, kDt, r, bad, false, s), Status::kNonFiniteInput);
  EXPECT_EQ(updatePayloadEstimate(p, nan, kDt, r, y, false, s), Status::kInvalidArgument);
  EXPECT_EQ(updatePayloadEstimate(p, -1.0, kDt, r, y, false, s), Status::kInvalidArgument);
  EXPECT_EQ(updatePayloadEstimate(p, 3.0, 0.0, r, y, false, s), Status::kInvalidArgument);
  EXPECT_EQ(updatePayloadEstimate(p, 3.0, nan, r, y, false, s), Status::kInvalidArgument);
  // The state is untouched by every rejected call.
  EXPECT_EQ(s.m_hat_kg, before.m_hat_kg);
  EXPECT_EQ(s.num, before.num);
  EXPECT_EQ(s.den, before.den);
  EXPECT_EQ(s.frozen, before.frozen);

  // payloadResidual: non-finite state or torque.
  const Mat7<double> M = Mat7<double>::Identity();
  const Vec7<double> b = Vec7<double>::Zero(), z = Vec7<double>::Zero();
  PayloadPoint pt;
  pt.J_p = Mat3x7<double>::Ones();
  const Vec3<double> g(0, 0, -9.81);
  Vec7<double> ro, yo;
  Vec7<double> qn = z;
  qn(2) = nan;
  EXPECT_EQ(payloadResidual(PayloadSample{M, b, qn, z, z, kDt}, pt, g, ro, yo),
            Status::kNonFiniteInput);
  EXPECT_EQ(payloadResidual(PayloadSample{M, b, z, qn, z, kDt}, pt, g, ro, yo),
            Status::kNonFiniteInput);
  EXPECT_EQ(payloadResidual(PayloadSample{M, b, z, z, qn, kDt}, pt, g, ro, yo),
            Status::kNonFiniteInput);
  EXPECT_EQ(payloadResidual(PayloadSample{M, b, z, z, z, -kDt}, pt, g, ro, yo),
            Status::kInvalidArgument);
  // payloadPointTerms: non-finite COM.
  const Model<double> model = makeLwr4Model<double>();
  Data<double> d;
  ASSERT_EQ(updateModel(model, d, homePosture(), z), Status::kOk);
  PayloadPoint po;
  EXPECT_EQ(payloadPointTerms(model, d, Vec3<double>(nan, 0, 0), z, po), Status::kNonFiniteInput);

  // Parameters.
  PayloadEstimatorParams q = p;
  EXPECT_TRUE(valid(q));
  q.time_constant_s = 0.0;
  EXPECT_FALSE(valid(q));
  q = p;
  q.max_rate_kg_s = -1.0;
  EXPECT_FALSE(valid(q));
  q = p;
  q.freeze_distance_m = nan;
  EXPECT_FALSE(valid(q));
  q = p;
  q.com_m(1) = inf;
  EXPECT_FALSE(valid(q));
  q = p;
  q.min_excitation_Nm_kg = 0.0;
  EXPECT_FALSE(valid(q));
  EXPECT_EQ(updatePayloadEstimate(q, 3.0, kDt, r, y, false, s), Status::kInvalidArgument);
  // ... and configure() rejects them when the estimator is on (not when it is off).
  Controller ctrl;
  ControllerConfig cfg;
  cfg.energy.variant = EnergyVariant::kNone;
  cfg.payload_estimator = q;
  Plant plant;
  const TrajectoryParams traj = squareCycle(plant.eePose());
  EXPECT_NE(ctrl.configure(cfg, traj), Status::kOk);
  cfg.payload_estimator.enabled = false;
  EXPECT_EQ(ctrl.configure(cfg, traj), Status::kOk);
}

TEST(PayloadEstimator, NotExcitedHoldsTheEstimate) {
  PayloadEstimatorParams p;
  p.enabled = true;
  PayloadEstimatorState s;
  const Vec7<double> y = Vec7<double>::Constant(1.0), r = 2.0 * y;
  for (int k = 0; k < 3000; ++k)
    ASSERT_EQ(updatePayloadEstimate(p, 3.0, kDt, r, y, false, s), Status::kOk);
  EXPECT_NEAR(s.m_hat_kg, 2.0, 1e-9);
  // The regressor vanishes (tool point above the base axis): D decays below the
  // excitation threshold and the estimate is held, whatever the residual says.
  const Vec7<double> tiny = Vec7<double>::Constant(1e-4);
  double last = s.m_hat_kg;
  for (int k = 0; k < 5000; ++k) {
    ASSERT_EQ(updatePayloadEstimate(p, 3.0, kDt, Vec7<double>(-50.0 * tiny), tiny, false, s),
              Status::kOk);
    if (s.den < p.min_excitation_Nm_kg * p.min_excitation_Nm_kg) {
      EXPECT_EQ(s.m_hat_kg, last);
    }
    last = s.m_hat_kg;
  }
  EXPECT_LT(s.den, p.min_excitation_Nm_kg * p.min_excitation_Nm_kg);
}

// ---- In the controller.

namespace {
struct ClosedLoop {
  double m_hat_end = 0.0, max_ep_late = 0.0;
  int frozen_ticks = 0, ticks = 0;
};

// The controller tracking the square cycle (energy off) on a plant carrying m_true.
ClosedLoop runController(double m_true, bool estimate, double t_end, double late_from_s) {
  Plant plant;
  plant.model = withPayload(m_true, kCom);
  Controller ctrl;
  ControllerConfig cfg;
  cfg.energy.variant = EnergyVariant::kNone;
  cfg.payload_max_kg = 3.0;
  cfg.payload_estimator.enabled = estimate;
  cfg.payload_estimator.com_m = kCom;
  const TrajectoryParams traj = squareCycle(plant.eePose());
  EXPECT_EQ(ctrl.configure(cfg, traj), Status::kOk);
  hal::TorqueCommandMsg cmd;
  StepReport rep;
  ClosedLoop r;
  while (plant.t_s < t_end) {
    ctrl.step(plant.measure(), noObstacle(plant.t_s), plant.t_s, cmd, rep);
    EXPECT_TRUE(withinLimits(cmd.tau_Nm, cfg));
    EXPECT_EQ(rep.mode, Mode::kTracking);
    if (rep.payload_estimate_frozen) ++r.frozen_ticks;
    if (plant.t_s >= late_from_s)
      r.max_ep_late = std::fmax(r.max_ep_late, rep.tracking_error.head<3>().norm());
    r.m_hat_end = rep.payload_estimate_kg;
    ++r.ticks;
    plant.step(cmd.tau_Nm, kDt);
  }
  return r;
}
}  // namespace

TEST(PayloadEstimatorController, LearnsThePayloadAndTracksBetter) {
  for (double m_true : {1.0, 3.0}) {
    const ClosedLoop on = runController(m_true, true, 6.0, 3.0);
    const ClosedLoop off = runController(m_true, false, 6.0, 3.0);
    std::printf(
        "controller, payload %.0f kg: m_hat %.4f kg; max |e_p| (3-6 s) %.3e m with, %.3e m "
        "without estimation\n",
        m_true, on.m_hat_end, on.max_ep_late, off.max_ep_late);
    EXPECT_NEAR(on.m_hat_end, m_true, 0.02 * m_true);
    EXPECT_EQ(off.m_hat_end, 0.0);
    EXPECT_EQ(on.frozen_ticks, 1);  // only the first tick (no previous sample)
    EXPECT_LT(on.max_ep_late, 0.5 * off.max_ep_late);
  }
}

TEST(PayloadEstimatorController, FreezesWhileTheObstacleIsNear) {
  Plant plant;
  plant.model = withPayload(2.0, kCom);
  Controller ctrl;
  ControllerConfig cfg;  // signed energy row on (defaults: d_safe 0.8, d_max 1.5)
  cfg.payload_max_kg = 3.0;
  cfg.payload_estimator.enabled = true;
  cfg.payload_estimator.com_m = kCom;
  cfg.payload_estimator.freeze_distance_m = 0.1;
  const Pose<double> p0 = plant.eePose();
  TrajectoryParams traj = squareCycle(p0);
  ASSERT_EQ(ctrl.configure(cfg, traj), Status::kOk);
  // A sphere 5 cm from the tool capsule for 1 s, then far away.
  const Vec3<double> near_c = p0.p + Vec3<double>(0.0, 0.0, -(cfg.ee_radius_m + 0.05 + 0.05));
  const Vec3<double> far_c = p0.p + Vec3<double>(0.0, 1.2, 0.0);
  hal::TorqueCommandMsg cmd;
  StepReport rep;
  int near_ticks = 0, near_frozen = 0;
  double m_hat_near_max = 0.0;
  while (plant.t_s < 2.0) {
    const bool near = plant.t_s < 1.0;
    ctrl.step(plant.measure(), sphereObstacle(near ? near_c : far_c, 0.05, plant.t_s), plant.t_s,
              cmd, rep);
    ASSERT_TRUE(withinLimits(cmd.tau_Nm, cfg));
    if (near) {
      ++near_ticks;
      if (rep.payload_estimate_frozen) ++near_frozen;
      m_hat_near_max = std::fmax(m_hat_near_max, rep.payload_estimate_kg);
      EXPECT_LT(rep.d_m, 0.1);
    }
    plant.step(cmd.tau_Nm, kDt);
  }
  std::printf("near obstacle: %d of %d ticks frozen, m_hat <= %.3g; 1 s after: m_hat %.4f kg\n",
              near_frozen, near_ticks, m_hat_near_max, rep.payload_estimate_kg);
  EXPECT_EQ(near_frozen, near_ticks);
  EXPECT_EQ(m_hat_near_max, 0.0);
  EXPECT_FALSE(rep.payload_estimate_frozen);
  EXPECT_NEAR(rep.payload_estimate_kg, 2.0, 0.1);  // learns once the obstacle has left

  // An invalid joint sample: hold-last-valid braking with the held estimate, reported frozen.
  const double held = rep.payload_estimate_kg;
  hal::JointStateMsg bad = plant.measure();
  bad.valid = false;
  ctrl.step(bad, sphereObstacle(far_c, 0.05, plant.t_s), plant.t_s, cmd, rep);
  EXPECT_EQ(rep.mode, Mode::kHoldLastValid);
  EXPECT_TRUE(rep.payload_estimate_frozen);
  EXPECT_EQ(rep.payload_estimate_kg, held);
}
