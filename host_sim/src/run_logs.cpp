#include <limits>
#include <stdexcept>

#include "run_observers.hpp"

namespace lwr::sim {

CsvLog::CsvLog(const std::string& path, const PlantProbe& probe) : file_(path), probe_(probe) {
  std::FILE* f = file_.stream();
  std::fprintf(f, "t");
  for (const char* g : {"q", "qd", "tau"})
    for (int i = 0; i < 7; ++i) std::fprintf(f, ",%s%d", g, i);
  std::fprintf(f,
               ",ee_x,ee_y,ee_z,ee_des_x,ee_des_y,ee_des_z,ee_vx,ee_vy,ee_vz,ee_des_vx,ee_des_vy,"
               "ee_des_vz,pos_err,ori_err,d,d_measured,v,m_eq,S,E_lim,zone,constraint_applies,"
               "constraint_binding,predicted_S,arm_kinetic_energy,active_bounds,active_rows,"
               "active_cones,solver_status,iterations,mode,faults,contact_force,contact_points,"
               "segment,obs_x,obs_y,obs_z,c_x,c_y,c_z,n_x,n_y,n_z,obs_radius,arm_rows,"
               "arm_rows_binding,arm_min_d,arm_max_excess,arm_critical_body,solver_work\n");
  file_.endLine();
}

void CsvLog::afterAdvance(const TickView& tick) {
  std::FILE* f = file_.stream();
  const hal::TorqueCommandMsg& cmd = tick.command;
  const control::StepReport& rep = tick.report;
  const PlantSample& s = probe_.sample();
  std::fprintf(f, "%.4f", tick.t_s);
  for (int i = 0; i < 7; ++i) std::fprintf(f, ",%.9g", s.q_rad[i]);
  for (int i = 0; i < 7; ++i) std::fprintf(f, ",%.9g", s.qd_rad_s[i]);
  for (int i = 0; i < 7; ++i) std::fprintf(f, ",%.9g", cmd.tau_Nm[i]);
  std::fprintf(f, ",%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g", s.ee_p_m.x(),
               s.ee_p_m.y(), s.ee_p_m.z(), rep.ee_desired.p.x(), rep.ee_desired.p.y(),
               rep.ee_desired.p.z(), s.ee_v_m_s.x(), s.ee_v_m_s.y(), s.ee_v_m_s.z(),
               s.ee_desired_v_m_s.x(), s.ee_desired_v_m_s.y(), s.ee_desired_v_m_s.z());
  std::fprintf(
      f, ",%.6g,%.6g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%d,%d,%d,%.9g,%.9g,%d,%d,%d,%d,%d,%d,%u",
      s.position_error_m, s.orientation_error_rad, rep.d_m, rep.d_measured_m, rep.v_m_s,
      rep.m_eq_kg, rep.S_J, rep.E_lim_J, rep.energy_zone, rep.constraint_applies ? 1 : 0,
      rep.constraint_binding ? 1 : 0, rep.predicted_S_J, rep.arm_kinetic_energy_J,
      rep.active_bounds, rep.active_rows, rep.active_cones, static_cast<int>(rep.solver_status),
      rep.iterations, static_cast<int>(rep.mode), rep.faults);
  std::fprintf(f, ",%.6g,%d,%d,%.6g,%.6g,%.6g", s.contact_force_N, s.contact_points,
               rep.trajectory_segment, s.obstacle_p_m.x(), s.obstacle_p_m.y(), s.obstacle_p_m.z());
  // Closest robot point C and the unit normal n (C -> obstacle) of the controller's
  // geometry; nan on ticks that did not evaluate it (no fresh geometry: braking, stale).
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const bool geo = rep.geometry_evaluated;
  for (int i = 0; i < 3; ++i) std::fprintf(f, ",%.6g", geo ? rep.c_m(i) : nan);
  for (int i = 0; i < 3; ++i) std::fprintf(f, ",%.6g", geo ? rep.n(i) : nan);
  std::fprintf(f, ",%.6g", tick.obstacle.radius_m);
  // The whole-arm rows (docs/controller.md "Whole-arm rows"); nan / -1 when not computed.
  std::fprintf(f, ",%d,%d,%.6g,%.9g,%d", rep.arm_rows, rep.arm_rows_binding, rep.arm_min_d_m,
               rep.arm_max_excess_J, rep.arm_critical_body);
  // The solves' priced work (qp/work_meter.hpp), against the tick's work budget.
  std::fprintf(f, ",%d\n", rep.solver_work);
  file_.endLine();
}

ReplayTrace::ReplayTrace(const std::string& path, const Scenario& scenario) : file_(path) {
  std::fprintf(file_.stream(),
               "# lwr_sim replay trace v1 (docs/scenarios.md \"Replay trace\")\n"
               "# scenario %s file %s\n"
               "# columns: k now_s | js_stamp js_valid q[7] qd[7] | ob_stamp ob_valid "
               "ob_has_vel ob_shape ob_pos[3] ob_vel[3] ob_radius ob_half[3] ob_seg_end[3] | "
               "tau[7] status_word fault_flags\n",
               scenario.name.c_str(), scenario.file.c_str());
  file_.endLine();
}

void ReplayTrace::afterAdvance(const TickView& tick) {
  std::FILE* f = file_.stream();
  const hal::JointStateMsg& js = tick.joint_state;
  const hal::ObstacleMsg& ob = tick.obstacle;
  const hal::TorqueCommandMsg& cmd = tick.command;
  std::fprintf(f, "%ld %.17g %.17g %d", tick.k, tick.t_s, js.stamp_s, js.valid ? 1 : 0);
  for (int i = 0; i < 7; ++i) std::fprintf(f, " %.17g", js.q_rad[i]);
  for (int i = 0; i < 7; ++i) std::fprintf(f, " %.17g", js.qd_rad_s[i]);
  std::fprintf(f, " %.17g %d %d %d", ob.stamp_s, ob.valid ? 1 : 0, ob.has_velocity ? 1 : 0,
               static_cast<int>(ob.shape));
  for (int i = 0; i < 3; ++i) std::fprintf(f, " %.17g", ob.position_m[i]);
  for (int i = 0; i < 3; ++i) std::fprintf(f, " %.17g", ob.velocity_m_s[i]);
  std::fprintf(f, " %.17g", ob.radius_m);
  for (int i = 0; i < 3; ++i) std::fprintf(f, " %.17g", ob.half_extents_m[i]);
  for (int i = 0; i < 3; ++i) std::fprintf(f, " %.17g", ob.segment_end_m[i]);
  for (int i = 0; i < 7; ++i) std::fprintf(f, " %.17g", cmd.tau_Nm[i]);
  std::fprintf(f, " %u %u\n", cmd.status_word, cmd.fault_flags);
  file_.endLine();
}

}  // namespace lwr::sim
