// The StepReport, written once at the end of the tick from the trace of its stages and the
// command written (controller.hpp). Nothing reads it back.
#include <limits>

#include "lwr/control/controller.hpp"

namespace lwr::control {

namespace {

// What a tick did not compute is reported as NaN, not as a placeholder 0: a maximum or a
// minimum over the logged values is then taken over computed ones only.
constexpr double kNotComputed = std::numeric_limits<double>::quiet_NaN();

void writeObstacle(const ObstacleTrace& o, StepReport& r) {
  r.obstacle_known = o.known;
  r.obstacle_fresh = o.fresh;
  r.obstacle_age_s = o.age_s;
  r.d_m = o.closest_ok ? o.d_used_m : kNotComputed;
  r.geometry_evaluated = o.closest_ok;
  r.d_measured_m = kNotComputed;
  if (o.closest_ok) {
    r.d_measured_m = o.closest.d_m;
    r.n = o.closest.n;
    r.c_m = o.closest.c;
    r.p_obstacle_m = o.closest.p;
  }
  r.obstacle_filter_margin_m = o.filter_margin_m;
  r.obstacle_filtered_sigma_m = o.filtered_sigma_m;
  r.obstacle_lag_bound_m = o.lag_bound_m;
  r.n_error_bound = o.n_error_bound;
  r.v_m_s = o.terms_ok ? o.v_m_s : kNotComputed;
  r.m_eq_kg = o.terms_ok ? o.contact.m_eq_kg : kNotComputed;
  r.S_J = o.terms_ok ? o.S_J : kNotComputed;
  r.E_lim_J = o.terms_ok ? o.limit.E_lim_J : kNotComputed;
  r.energy_zone = o.terms_ok ? o.limit.zone : -1;
  r.constraint_applies = o.limit.applies;
}

void writeApplied(const AppliedTrace& a, StepReport& r) {
  r.constraint_binding = a.constraint_binding;
  r.predicted_v_m_s = a.predicted_v_m_s;
  r.predicted_S_J = a.predicted_S_J;
  r.predicted_energy_J = a.predicted_energy_J;
  r.retreat_accel_m_s2 = a.retreat_accel_m_s2;
  r.limits_active = a.limits_active;
  r.active_bounds = a.active_bounds;
  r.active_rows = a.active_rows;
  r.active_cones = a.active_cones;
  r.arm_rows_binding = a.arm_rows_binding;
}

void writeArmRows(const ArmRowsTrace& a, StepReport& r) {
  r.arm_rows = a.rows;
  r.arm_min_d_m = a.evaluated ? a.min_d_m : kNotComputed;
  r.arm_max_excess_J = a.evaluated && a.any_in_zone ? a.max_excess_J : kNotComputed;
  r.arm_critical_body = a.evaluated && a.any_in_zone ? a.critical_body : -1;
}

void writeTask(const TaskTrace& t, StepReport& r) {
  r.trajectory_segment = t.segment;
  r.phase_s = t.phase_s;
  r.phase_rate = t.phase_rate;
  if (t.evaluated) {
    r.ee_desired = t.ee_desired;
    r.tracking_error = t.tracking_error;
    r.xdd_c = t.xdd_c;
  } else {
    r.ee_desired.p.setConstant(kNotComputed);
    r.ee_desired.R.setConstant(kNotComputed);
    r.tracking_error.setConstant(kNotComputed);
    r.xdd_c.setConstant(kNotComputed);
  }
}

}  // namespace

void Controller::writeReport(double now_s, const TickTrace& trace, const Command& out,
                             StepReport& report) const {
  report = StepReport{};
  report.t_s = now_s;
  report.mode = out.mode;
  report.faults = out.faults;
  writeObstacle(trace.obstacle, report);
  report.arm_kinetic_energy_J = trace.arm_kinetic_energy_J;
  report.retreat_solved = trace.retreat.solved;
  report.retreat_accel_max_m_s2 = trace.retreat.accel_max_m_s2;
  report.retreat_iterations = trace.retreat.iterations;
  report.solver_work = trace.solve.work + trace.retreat.work;
  writeApplied(trace.applied, report);
  writeArmRows(trace.arm, report);
  report.payload_estimate_kg = trace.payload.estimate_kg;
  report.payload_estimate_frozen = trace.payload.frozen;
  report.solver_status = trace.solve.status;
  report.qp_solved = trace.solve.solved;
  report.iterations = trace.solve.iterations;
  report.objective = trace.solve.objective;
  report.tau_qp_Nm = trace.solve.x;
  writeTask(trace.task, report);
  report.ee_pose = trace.ee_pose;
  report.tau_Nm = out.tau_Nm;
}

}  // namespace lwr::control
