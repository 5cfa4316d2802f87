#include "run_meter.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "lwr/model/robot_params.hpp"

namespace lwr::campaign {

namespace {

constexpr double kWaypointTolerance_m = 0.03;
constexpr int kPreContactTicks = 100;  // window before the first contact (human cases)

bool isBraking(control::Mode m) { return isBrakingResponse(m); }

std::size_t slot(long k) { return static_cast<std::size_t>(k % kPreContactTicks); }

// The command is on the boundary of what the controller may apply: a torque bound, a
// joint-limit row or a link's energy row (the retreat keeps those, docs/controller.md
// "Whole-arm rows").
bool onFeasibleBoundary(const control::StepReport& rep) {
  return rep.limits_active > 0 || rep.arm_rows_binding > 0;
}

}  // namespace

bool isBrakingResponse(control::Mode m) {
  return m == control::Mode::kDampedBraking || m == control::Mode::kHoldLastValid ||
         m == control::Mode::kNotConfigured || m == control::Mode::kRetreat;
}

bool brakedAndFlagged(const control::StepReport& rep) {
  return (rep.faults & ~static_cast<std::uint32_t>(control::kCommandClamped)) != 0u &&
         isBrakingResponse(rep.mode);
}

RunMeter::RunMeter(const RunMeterContext& ctx, PlantMeter& meter, RunRow& row)
    : ctx_(ctx), meter_(meter), row_(row), hist_(kPreContactTicks) {
  if (const char* tr = std::getenv("LWR_CAMPAIGN_TRACE")) {
    trace_ = stderr;
    trace_every_ = std::max(1L, std::atol(tr));
  }
}

void RunMeter::beforeAdvance(const sim::TickView& tick) {
  measurePlant();
  if (!tick.stepped) return;  // the drive keeps the last command
  const double ratio = checkCommand(tick.command);
  recordStep(tick.k, tick.report, ratio);
}

void RunMeter::afterAdvance(const sim::TickView& tick) {
  if (trace_ != nullptr && tick.k % trace_every_ == 0) printTrace(tick);
  if (pe_.ok) recordPlantEnergy(tick.k);
  recordContact(tick.k);
}

// Truth at the start of the tick.
void RunMeter::measurePlant() {
  const sim::OdeWorld& world = ctx_.world;
  const sim::Vec7d q_true = world.q(), qd_true = world.qd();
  recordJointSpeed(qd_true);
  pe_ = PlantMeter::Out{};
  pb_ = PlantMeter::Body{};
  const int sensed = ctx_.sensed_obstacle;
  if (sensed >= 0) {
    const control::ObstacleGeom og = trueObstacle(world, sensed);
    pe_ = meter_.eval(q_true, qd_true, og, world.obstacleVelocity(sensed));
    if (pe_.ok && ctx_.has_human) {
      pb_ = meter_.closestBody(ctx_.geometry, qd_true, og, world.obstacleVelocity(sensed));
    }
  } else {
    control::ObstacleGeom far;
    far.p0 = far.p1 = Vec3<double>(100, 100, 100);
    pe_ = meter_.eval(q_true, qd_true, far, Vec3<double>::Zero());
  }
}

// The plant's fastest joint against its limit (robot_params.hpp), over the run and after the
// first contact.
void RunMeter::recordJointSpeed(const sim::Vec7d& qd_true) {
  double ratio = 0.0;
  for (int i = 0; i < 7; ++i) {
    ratio = std::max(ratio, std::fabs(qd_true[i]) / robot_params::joints[i].velocity_max_rad_s);
  }
  row_.max_joint_speed_ratio = std::max(row_.max_joint_speed_ratio, ratio);
  if (row_.contact)
    row_.post_contact_max_joint_speed_ratio =
        std::max(row_.post_contact_max_joint_speed_ratio, ratio);
}

// Command checks: finite, within tau_max (+1e-9 relative). Returns max_i |tau_i| / tau_max_i.
double RunMeter::checkCommand(const hal::TorqueCommandMsg& cmd) {
  double ratio = 0.0;
  bool finite = true, within = true;
  for (int i = 0; i < 7; ++i) {
    if (!std::isfinite(cmd.tau_Nm[i])) finite = false;
    if (std::fabs(cmd.tau_Nm[i]) > ctx_.tau_max_Nm[i] * (1.0 + 1e-9)) within = false;
    ratio = std::max(ratio, std::fabs(cmd.tau_Nm[i]) / ctx_.tau_max_Nm[i]);
  }
  if (!finite) ++row_.non_finite_command_ticks;
  if (!within) ++row_.out_of_limit_command_ticks;
  row_.max_command_torque_ratio = std::max(row_.max_command_torque_ratio, ratio);
  return ratio;
}

void RunMeter::recordStep(long k, const control::StepReport& rep, double torque_ratio) {
  row_.fault_flags |= rep.faults;
  if (rep.faults != 0) ++row_.fault_ticks;
  row_.payload_estimate_end_kg = rep.payload_estimate_kg;
  if (isBraking(rep.mode)) ++row_.braking_ticks;
  if (brakedAndFlagged(rep)) last_braked_flagged_ = k;
  row_.max_solver_iterations = std::max(row_.max_solver_iterations, rep.iterations);
  Hist& h = hist_[slot(k)];
  h.braking_or_binding = isBraking(rep.mode) || rep.constraint_binding;
  h.torque_ratio = torque_ratio;
  h.v_arm = pe_.v_arm;
  h.retreat = rep.mode == control::Mode::kRetreat;
  h.full_torque = isBraking(rep.mode) && onFeasibleBoundary(rep);
  h.infeasible = rep.retreat_solved;
  h.retreat_accel = rep.retreat_accel_m_s2;
  h.retreat_accel_max = rep.retreat_accel_max_m_s2;
  if (rep.retreat_solved) recordRetreat(rep, h);
}

void RunMeter::recordRetreat(const control::StepReport& rep, const Hist& h) {
  ++row_.infeasible_ticks;
  if (h.retreat && onFeasibleBoundary(rep)) ++row_.retreat_full_torque_ticks;
  // achieved / available; a non-positive maximum (no retreat possible at all) counts
  // as full when the achieved value is at least that maximum.
  const double mx = rep.retreat_accel_max_m_s2;
  const double ratio_acc =
      mx > 0.0 ? rep.retreat_accel_m_s2 / mx : (rep.retreat_accel_m_s2 >= mx ? 1.0 : 0.0);
  row_.retreat_accel_min_ratio = std::isfinite(row_.retreat_accel_min_ratio)
                                     ? std::min(row_.retreat_accel_min_ratio, ratio_acc)
                                     : ratio_acc;
}

void RunMeter::printTrace(const sim::TickView& tick) const {
  const control::StepReport& rep = tick.report;
  std::fprintf(trace_,
               "%.3f d %.4f S %.5f Elim %.5f v %.4f m_eq %.3f | ctrl d %.4f S %.5f Elim %.5f "
               "v %.4f m_eq %.3f mode %d faults %x bind %d m_hat %.3f%s filter_margin %.4f\n",
               tick.t_s, pe_.d, pe_.S, pe_.E_lim, pe_.v, pe_.m_eq, rep.d_m, rep.S_J, rep.E_lim_J,
               rep.v_m_s, rep.m_eq_kg, static_cast<int>(rep.mode), rep.faults,
               rep.constraint_binding ? 1 : 0, rep.payload_estimate_kg,
               rep.payload_estimate_frozen ? " frozen" : "", rep.obstacle_filter_margin_m);
}

// Figures on the plant (after a successful meter evaluation).
void RunMeter::recordPlantEnergy(long k) {
  row_.min_distance_m = std::min(row_.min_distance_m, pe_.d);
  if (pe_.applies && prev_applies_) {
    const double viol = pe_.S - pe_.E_lim;
    if (viol > row_.max_energy_violation_J) {
      row_.max_energy_violation_J = viol;
      row_.E_lim_ref_J = pe_.E_lim;
    }
    const double tol = energyTolerance_J(pe_.E_lim);
    if (viol > tol) ++row_.violation_ticks;
    // Once a person has touched the arm they move it: from then on the energy is theirs,
    // not the controller's, and only criterion 3 speaks about the run (docs/reliability.md).
    const bool pushed_by_person = ctx_.has_human && row_.contact;
    if (k - last_braked_flagged_ > kExcuseWindowTicks && !pushed_by_person) {
      row_.unexcused_excess_J = std::max(row_.unexcused_excess_J, viol - tol);
    }
  }
  prev_applies_ = pe_.applies;
  const int nwp = ctx_.trajectory.num_waypoints;
  if ((pe_.ee - ctx_.trajectory.position_m[next_wp_]).norm() < kWaypointTolerance_m &&
      row_.waypoints_reached < 4 * nwp) {
    ++row_.waypoints_reached;
    next_wp_ = (next_wp_ + 1) % nwp;
  }
}

void RunMeter::recordContact(long k) {
  const double force = ctx_.world.contactForceN();
  row_.peak_contact_force_N = std::max(row_.peak_contact_force_N, force);
  if (!(force > 0.0) || row_.contact) return;
  row_.contact = true;
  row_.contact_energy_J = pe_.S;  // true S of the state just before the contact step
  row_.contact_rel_speed_m_s = pe_.v;
  row_.contact_arm_speed_m_s = pe_.v_arm;
  row_.contact_link = pb_.link;
  row_.contact_body_energy_J = pb_.S;
  row_.contact_body_rel_speed_m_s = pb_.v;
  row_.contact_body_m_eq_kg = pb_.m_eq;
  const long n = std::min<long>(k + 1, kPreContactTicks);
  int brk = 0, full = 0, retreat = 0, infeasible = 0;
  double maxr = 0.0, acc = 0.0, acc_max = 0.0;
  for (long j = 0; j < n; ++j) {
    const Hist& h = hist_[slot(k - j)];
    brk += h.braking_or_binding ? 1 : 0;
    maxr = std::max(maxr, h.torque_ratio);
    full += h.full_torque ? 1 : 0;
    retreat += h.retreat ? 1 : 0;
    if (h.infeasible) {
      ++infeasible;
      acc += h.retreat_accel;
      acc_max += h.retreat_accel_max;
    }
  }
  const double n_ticks = static_cast<double>(n);
  row_.pre_contact_braking_fraction = static_cast<double>(brk) / n_ticks;
  row_.pre_contact_max_torque_ratio = maxr;
  row_.pre_contact_full_torque_fraction = static_cast<double>(full) / n_ticks;
  row_.pre_contact_retreat_fraction = static_cast<double>(retreat) / n_ticks;
  row_.pre_contact_infeasible_ticks = infeasible;
  if (infeasible > 0) {
    row_.pre_contact_retreat_accel_m_s2 = acc / infeasible;
    row_.pre_contact_retreat_accel_max_m_s2 = acc_max / infeasible;
  }
  const Hist& oldest = hist_[slot(k - n + 1)];
  row_.pre_contact_arm_decel_m_s2 = (oldest.v_arm - pe_.v_arm) / (n_ticks * ctx_.dt_s);
}

}  // namespace lwr::campaign
