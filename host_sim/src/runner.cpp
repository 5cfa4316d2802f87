#include "lwr/sim/runner.hpp"

#include <sys/stat.h>
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <stdexcept>

#include "lwr/sim/sim_hardware.hpp"

namespace lwr::sim {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kWaypointTolerance_m = 0.03;  // "arrived at a way-point" for cycle counting
constexpr double kContactTransientWindow_s = 0.020;

void makeDirs(const std::string& path) {
  std::string cur;
  for (std::size_t i = 0; i <= path.size(); ++i) {
    if (i == path.size() || path[i] == '/') {
      if (!cur.empty()) ::mkdir(cur.c_str(), 0755);
    }
    if (i < path.size()) cur.push_back(path[i]);
  }
}

struct File {
  std::FILE* f = nullptr;
  explicit File(const std::string& path) : f(std::fopen(path.c_str(), "w")) {
    if (f == nullptr) throw std::runtime_error("cannot write " + path);
  }
  ~File() {
    if (f != nullptr) std::fclose(f);
  }
};

double rotationAngle(const Eigen::Matrix3d& R) {
  const double c = std::clamp(0.5 * (R.trace() - 1.0), -1.0, 1.0);
  return std::acos(c);
}

}  // namespace

double RunResult::get(const std::string& key) const {
  for (const auto& [k, v] : figures)
    if (k == key) return v;
  return kNaN;
}

std::string RunResult::toJson() const {
  std::string s = "{\n  \"scenario\": \"" + name + "\",\n  \"file\": \"" + file + "\"";
  char buf[64];
  for (const auto& [k, v] : figures) {
    if (std::isfinite(v)) {
      std::snprintf(buf, sizeof buf, "%.10g", v);
    } else {
      std::snprintf(buf, sizeof buf, "null");
    }
    s += ",\n  \"" + k + "\": " + buf;
  }
  s += "\n}\n";
  return s;
}

RunResult runScenario(const LoadedScenario& ls, const UrdfChain& chain, const RunOptions& opt) {
  const Scenario& sc = ls.scenario;
  const ControllerSetup& setup = ls.setup;
  WorldConfig wc = sc.world;
  wc.geometry = armGeometryFor(setup.config, chain, ls.link_radius_m);
  OdeWorld world(chain, wc);
  world.setState(sc.q0, sc.qd0);

  Vec7d tau_max, qd_max, q_min, q_max;
  for (int i = 0; i < 7; ++i) {
    tau_max[i] = chain.joints[i].effort_Nm;
    qd_max[i] = chain.joints[i].velocity_rad_s;
    q_min[i] = chain.joints[i].lower_rad;
    q_max[i] = chain.joints[i].upper_rad;
  }
  SimRobotHardware hw(world, sc.sensed_obstacle, sc.sensor, tau_max);
  if (hw.configure() != hal::HalStatus::kOk || hw.activate() != hal::HalStatus::kOk) {
    throw std::runtime_error("sim backend failed to activate");
  }
  auto ctrl = std::make_unique<control::Controller>();
  if (!ok(ctrl->configure(setup.config, setup.trajectory))) {
    throw std::runtime_error(sc.file + ": the controller rejected the configuration");
  }
  const Model<double>& model = ctrl->model();
  const int ee_link = model.ee_body;
  const Eigen::Vector3d tool = model.tool_offset_m;

  std::unique_ptr<File> csv, replay;
  const std::string dir = opt.out_dir.empty() ? "" : opt.out_dir + "/" + sc.name;
  if (!dir.empty()) {
    makeDirs(dir);
    if (opt.write_csv) csv = std::make_unique<File>(dir + "/log.csv");
    if (opt.write_replay) replay = std::make_unique<File>(dir + "/replay.txt");
  }
  if (csv) {
    std::fprintf(csv->f, "t");
    for (const char* g : {"q", "qd", "tau"})
      for (int i = 0; i < 7; ++i) std::fprintf(csv->f, ",%s%d", g, i);
    std::fprintf(csv->f,
                 ",ee_x,ee_y,ee_z,ee_des_x,ee_des_y,ee_des_z,ee_vx,ee_vy,ee_vz,ee_des_vx,ee_des_vy,"
                 "ee_des_vz,pos_err,ori_err,d,d_measured,v,m_eq,S,E_lim,zone,constraint_applies,"
                 "constraint_binding,predicted_S,arm_kinetic_energy,active_bounds,active_rows,"
                 "active_cones,solver_status,iterations,mode,faults,contact_force,contact_points,"
                 "segment,obs_x,obs_y,obs_z\n");
  }
  if (replay) {
    std::fprintf(replay->f,
                 "# lwr_sim replay trace v1 (docs/scenarios.md \"Replay trace\")\n"
                 "# scenario %s file %s\n"
                 "# columns: k now_s | js_stamp js_valid q[7] qd[7] | ob_stamp ob_valid "
                 "ob_has_vel ob_shape ob_pos[3] ob_vel[3] ob_radius ob_half[3] ob_seg_end[3] | "
                 "tau[7] status_word fault_flags\n",
                 sc.name.c_str(), sc.file.c_str());
  }

  const double dt = wc.control_dt_s;
  const double duration = opt.duration_override_s > 0 ? opt.duration_override_s : sc.duration_s;
  const long n_ticks = std::lround(duration / dt);
  const int nwp = setup.trajectory.num_waypoints;

  // Figures.
  double max_violation = -std::numeric_limits<double>::infinity();
  double max_violation_incl_entry = -std::numeric_limits<double>::infinity();
  double elim_at_max_violation = kNaN, prev_E_lim = 0.0;
  double max_violation_same_tick = -std::numeric_limits<double>::infinity();
  long ticks_applies = 0, ticks_binding = 0, ticks_torque_bound = 0, ticks_limit_rows = 0;
  double min_d = std::numeric_limits<double>::infinity();
  double peak_force = 0.0, peak_force_transient = 0.0;
  double first_contact_t = kNaN, energy_first_contact = kNaN, speed_first_contact = kNaN;
  long contact_ticks = 0;
  double max_pos_err = 0.0, max_ori_err = 0.0;
  double max_qd_ratio = 0.0, max_tau_ratio = 0.0, max_q_ratio = 0.0;
  double max_S = -std::numeric_limits<double>::infinity();
  int max_iter = 0;
  long fault_ticks = 0, braking_ticks = 0, plant_saturated_ticks = 0;
  double peak_ee_speed = 0.0;
  int cycles = 0, next_wp = 0;
  double cycle_start = kNaN, cycle_sum = 0.0, cycle_max = 0.0;
  bool prev_applies = false;
  double final_d = kNaN, final_speed = kNaN, final_S = kNaN;
  double min_phase_rate = 1.0;  // time scaling: lowest ds/dt (1 = time-indexed reference)

  hal::JointStateMsg js;
  hal::ObstacleMsg ob;
  hal::TorqueCommandMsg cmd;
  control::StepReport rep;
  auto cpuNow = [] {
    timespec ts{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
  };
  const double cpu0 = cpuNow();
  const auto wall0 = std::chrono::steady_clock::now();
  for (long k = 0; k < n_ticks; ++k) {
    const double t = k * dt;
    (void)hw.readJointState(js);
    (void)hw.readObstacle(ob);
    ctrl->step(js, ob, t, cmd, rep);
    (void)hw.writeTorque(cmd);
    // Plant-side end-effector state at this tick (before the step), from ODE.
    const Pose3 flange = world.linkPose(ee_link);
    const Eigen::Vector3d ee_p = flange.p + flange.R * tool;
    const Eigen::Vector3d ee_v = world.pointVelocity(ee_link, tool);
    control::TrajectorySample ref;
    // Desired velocity at the phase the controller sampled (time scaling: x'(s) ds/dt).
    const bool have_ref = ok(ctrl->trajectory().sample(rep.phase_s, ref));
    const Eigen::Vector3d ee_des_v = have_ref
                                         ? Eigen::Vector3d(rep.phase_rate * ref.velocity.head<3>())
                                         : Eigen::Vector3d::Zero();
    if (rep.trajectory_segment >= 0) min_phase_rate = std::min(min_phase_rate, rep.phase_rate);
    const double pos_err = (rep.ee_desired.p - ee_p).norm();
    const double ori_err = rotationAngle(rep.ee_desired.R.transpose() * flange.R);
    const Eigen::Vector3d obs_p = sc.sensed_obstacle >= 0
                                      ? world.obstaclePosition(sc.sensed_obstacle)
                                      : Eigen::Vector3d::Zero();

    hw.advance();
    const double force = world.contactForceN();

    // ---- figures ----
    if (rep.trajectory_segment >= 0) {
      max_pos_err = std::max(max_pos_err, pos_err);
      max_ori_err = std::max(max_ori_err, ori_err);
    }
    for (int i = 0; i < 7; ++i) {
      max_qd_ratio = std::max(max_qd_ratio, std::fabs(js.qd_rad_s[i]) / qd_max[i]);
      max_tau_ratio = std::max(max_tau_ratio, std::fabs(cmd.tau_Nm[i]) / tau_max[i]);
      const double qr = js.q_rad[i] >= 0 ? js.q_rad[i] / q_max[i] : js.q_rad[i] / q_min[i];
      max_q_ratio = std::max(max_q_ratio, qr);
    }
    peak_ee_speed = std::max(peak_ee_speed, ee_v.norm());
    max_iter = std::max(max_iter, rep.iterations);
    if (rep.faults != 0) ++fault_ticks;
    if (rep.mode == control::Mode::kDampedBraking || rep.mode == control::Mode::kHoldLastValid ||
        rep.mode == control::Mode::kRetreat)
      ++braking_ticks;
    if (hw.lastCommandSaturated()) ++plant_saturated_ticks;
    if (rep.active_bounds > 0) ++ticks_torque_bound;
    if (rep.active_rows > (rep.constraint_binding ? 1 : 0)) ++ticks_limit_rows;
    if (sc.sensed_obstacle >= 0 && rep.obstacle_known) min_d = std::min(min_d, rep.d_measured_m);
    if (rep.constraint_applies) {
      ++ticks_applies;
      if (rep.constraint_binding) ++ticks_binding;
      max_S = std::max(max_S, rep.S_J);
    }
    // S of the measured (plant) state at tick k against the limit the controller enforced on
    // it: the energy row of tick k-1 bounds S(k) by E_lim(d(k-1)) (eq. 14, 15). Ticks where
    // the previous tick had no constraint (zone entry) are excluded from
    // max_energy_violation_J and kept in the _incl_entry figure. The stricter comparison with
    // the same tick's E_lim(d(k)) is reported too.
    if (rep.constraint_applies && prev_applies) {
      const double viol = rep.S_J - prev_E_lim;
      if (viol > max_violation) {
        max_violation = viol;
        elim_at_max_violation = prev_E_lim;
      }
      max_violation_same_tick = std::max(max_violation_same_tick, rep.S_J - rep.E_lim_J);
    }
    if (rep.constraint_applies) {
      max_violation_incl_entry =
          std::max(max_violation_incl_entry, rep.S_J - (prev_applies ? prev_E_lim : rep.E_lim_J));
    }
    prev_E_lim = rep.E_lim_J;
    prev_applies = rep.constraint_applies;
    if (force > 0.0) {
      ++contact_ticks;
      if (!std::isfinite(first_contact_t)) {
        first_contact_t = t;
        energy_first_contact = rep.S_J;  // S of the state just before the contact step
        speed_first_contact = rep.v_m_s;
      }
    }
    peak_force = std::max(peak_force, force);
    if (std::isfinite(first_contact_t) && t - first_contact_t < kContactTransientWindow_s) {
      peak_force_transient = std::max(peak_force_transient, force);
    }
    // Cycle counting on the plant: way-points visited in order 1 -> 2 -> ... -> n -> 1.
    if ((ee_p - setup.trajectory.position_m[next_wp]).norm() < kWaypointTolerance_m) {
      if (next_wp == 0) {
        if (std::isfinite(cycle_start)) {
          const double T = t - cycle_start;
          ++cycles;
          cycle_sum += T;
          cycle_max = std::max(cycle_max, T);
        }
        cycle_start = t;
      }
      next_wp = (next_wp + 1) % nwp;
    }
    final_d = rep.d_measured_m;
    final_speed = ee_v.norm();
    final_S = rep.S_J;

    if (csv) {
      std::FILE* f = csv->f;
      std::fprintf(f, "%.4f", t);
      for (int i = 0; i < 7; ++i) std::fprintf(f, ",%.9g", js.q_rad[i]);
      for (int i = 0; i < 7; ++i) std::fprintf(f, ",%.9g", js.qd_rad_s[i]);
      for (int i = 0; i < 7; ++i) std::fprintf(f, ",%.9g", cmd.tau_Nm[i]);
      std::fprintf(f, ",%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g", ee_p.x(),
                   ee_p.y(), ee_p.z(), rep.ee_desired.p.x(), rep.ee_desired.p.y(),
                   rep.ee_desired.p.z(), ee_v.x(), ee_v.y(), ee_v.z(), ee_des_v.x(), ee_des_v.y(),
                   ee_des_v.z());
      std::fprintf(
          f, ",%.6g,%.6g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%d,%d,%d,%.9g,%.9g,%d,%d,%d,%d,%d,%d,%u",
          pos_err, ori_err, rep.d_m, rep.d_measured_m, rep.v_m_s, rep.m_eq_kg, rep.S_J, rep.E_lim_J,
          rep.energy_zone, rep.constraint_applies ? 1 : 0, rep.constraint_binding ? 1 : 0,
          rep.predicted_S_J, rep.arm_kinetic_energy_J, rep.active_bounds, rep.active_rows,
          rep.active_cones, static_cast<int>(rep.solver_status), rep.iterations,
          static_cast<int>(rep.mode), rep.faults);
      std::fprintf(f, ",%.6g,%d,%d,%.6g,%.6g,%.6g\n", force, world.contactPoints(),
                   rep.trajectory_segment, obs_p.x(), obs_p.y(), obs_p.z());
    }
    if (replay) {
      std::FILE* f = replay->f;
      std::fprintf(f, "%ld %.17g %.17g %d", k, t, js.stamp_s, js.valid ? 1 : 0);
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
    }
  }
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  const double cpu = cpuNow() - cpu0;

  RunResult r;
  r.name = sc.name;
  r.file = sc.file;
  auto put = [&](const char* k, double v) { r.figures.emplace_back(k, v); };
  const bool had_constraint = ticks_applies > 0;
  put("duration_s", n_ticks * dt);
  put("ticks", static_cast<double>(n_ticks));
  put("energy_constraint", setup.energy_constraint ? 1 : 0);
  put("E_safe_J", setup.config.energy.E_safe_J);
  put("d_safe_m", setup.config.energy.d_safe_m);
  put("d_max_m", setup.config.energy.d_max_m);
  put("max_energy_violation_J",
      had_constraint && std::isfinite(max_violation) ? max_violation : kNaN);
  put("E_lim_at_max_violation_J", elim_at_max_violation);
  put("max_energy_violation_same_tick_J",
      had_constraint && std::isfinite(max_violation_same_tick) ? max_violation_same_tick : kNaN);
  put("max_energy_violation_incl_entry_J", had_constraint ? max_violation_incl_entry : kNaN);
  put("max_S_constrained_J", had_constraint ? max_S : kNaN);
  put("ticks_constraint_applies", static_cast<double>(ticks_applies));
  put("ticks_constraint_binding", static_cast<double>(ticks_binding));
  put("fraction_constraint_binding", static_cast<double>(ticks_binding) / n_ticks);
  put("min_distance_m", std::isfinite(min_d) ? min_d : kNaN);
  put("final_distance_m", final_d);
  put("final_ee_speed_m_s", final_speed);
  put("final_S_J", final_S);
  put("contact_ticks", static_cast<double>(contact_ticks));
  put("first_contact_time_s", first_contact_t);
  put("peak_contact_force_N", peak_force);
  put("peak_transient_contact_force_N", peak_force_transient);
  put("energy_at_first_contact_J", energy_first_contact);
  put("approach_speed_at_first_contact_m_s", speed_first_contact);
  put("max_position_error_m", max_pos_err);
  put("max_orientation_error_rad", max_ori_err);
  put("cycles_completed", cycles);
  put("mean_cycle_duration_s", cycles > 0 ? cycle_sum / cycles : kNaN);
  put("max_cycle_duration_s", cycles > 0 ? cycle_max : kNaN);
  put("trajectory_cycle_period_s", ctrl->trajectory().cyclePeriod());
  put("time_scaling", setup.config.time_scaling.enabled ? 1 : 0);
  put("min_phase_rate", min_phase_rate);
  put("peak_ee_speed_m_s", peak_ee_speed);
  put("max_joint_velocity_ratio", max_qd_ratio);
  put("max_joint_torque_ratio", max_tau_ratio);
  put("max_joint_position_ratio", max_q_ratio);
  put("ticks_torque_bound_active", static_cast<double>(ticks_torque_bound));
  put("ticks_joint_limit_row_active", static_cast<double>(ticks_limit_rows));
  put("plant_saturated_ticks", static_cast<double>(plant_saturated_ticks));
  put("max_solver_iterations", max_iter);
  put("fault_ticks", static_cast<double>(fault_ticks));
  put("braking_ticks", static_cast<double>(braking_ticks));
  put("wall_time_s", wall);
  // Whole loop (plant + controller + logging): simulated time / wall-clock time, and per
  // CPU time of this process (the machine may be shared).
  put("real_time_factor", wall > 0 ? n_ticks * dt / wall : kNaN);
  put("cpu_time_s", cpu);
  put("real_time_factor_cpu", cpu > 0 ? n_ticks * dt / cpu : kNaN);
  if (!dir.empty()) {
    File js_out(dir + "/summary.json");
    std::fputs(r.toJson().c_str(), js_out.f);
  }
  return r;
}

}  // namespace lwr::sim
