// Fuzzing the controller step: arbitrary bytes -> configuration, trajectory and a
// short sequence of ticks (JointStateMsg, ObstacleMsg, controller time), run through
// lwr::control::Controller, with the safety properties checked after EVERY step:
//
//   P1  the command is finite,
//   P2  |tau_i| <= tau_max_i (the model's torque limits, robot_params.hpp),
//   P3  solver iterations <= the compile-time bound (QpWorkspace::kMaxIterations),
//   P4  when configured, a non-finite joint state marked valid is flagged
//       (kJointStateNonFinite); a rejected configuration is flagged (kConfigInvalid),
//   P5  the report's tau and fault flags equal the command's (hard), and the report's
//       d, v, S, E_lim, m_eq are finite (SOFT: counted and printed, since the command is
//       what must be safe; a non-finite report field is a logging defect).
// Sanitizers (ASan, UBSan) are the remaining property: any report aborts the run.
//
// Portable (host, aarch64): no I/O here; used by the seeded CTest driver
// (test_fuzz_step.cpp) and by the libFuzzer target (libfuzzer_step.cpp).
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>

#include "lwr/control/controller.hpp"
#include "lwr/model/algorithms.hpp"
#include "lwr/model/model.hpp"

namespace lwr::fuzz {

// Reads the input bytes; once exhausted it returns zeros (so every input is decodable).
class ByteSource {
 public:
  ByteSource(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}
  std::uint8_t u8() { return pos_ < size_ ? data_[pos_++] : 0u; }
  std::uint16_t u16() { return static_cast<std::uint16_t>(u8() | (u8() << 8)); }
  std::uint64_t u64() {
    std::uint64_t v = 0;
    for (int i = 0; i < 8; ++i) v |= static_cast<std::uint64_t>(u8()) << (8 * i);
    return v;
  }
  double unit() { return u16() / 65535.0; }  // [0, 1]
  bool exhausted() const { return pos_ >= size_; }
  // How often real() returns a nasty value: the selector byte must be >= this (0..256).
  // The first byte of an input picks it, so a corpus mixes clean runs (which reach the QP
  // and the energy constraint) with hostile ones.
  void setPlausibleBelow(int v) { plausible_below_ = v; }

  // A double that is usually in [lo, hi] and sometimes one of the nasty values:
  // NaN, +-Inf, +-1e300, denormals, -0, an arbitrary bit pattern, or slightly outside.
  double real(double lo, double hi) {
    const std::uint8_t sel = u8();
    if (sel < plausible_below_) return lo + (hi - lo) * unit();
    switch (sel % 12) {
      case 0:
        return std::numeric_limits<double>::quiet_NaN();
      case 1:
        return std::numeric_limits<double>::infinity();
      case 2:
        return -std::numeric_limits<double>::infinity();
      case 3:
        return 1e300;
      case 4:
        return -1e300;
      case 5:
        return std::numeric_limits<double>::denorm_min();
      case 6:
        return -0.0;
      case 7: {
        const std::uint64_t bits = u64();
        double d;
        std::memcpy(&d, &bits, sizeof d);
        return d;
      }
      case 8:
        return hi + (hi - lo) * 10.0 * unit();  // far above the range
      case 9:
        return lo - (hi - lo) * 10.0 * unit();  // far below
      case 10:
        return std::numeric_limits<double>::max();
      default:
        return std::numeric_limits<double>::min() * unit();  // tiny normal/denormal
    }
  }

 private:
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t pos_ = 0;
  int plausible_below_ = 200;
};

struct PropertyFailure {
  int tick = -1;
  const char* what = nullptr;  // which property
  int joint = -1;
  double value = 0.0;
};

struct FuzzStats {
  std::uint64_t inputs = 0;
  std::uint64_t steps = 0;
  std::uint64_t configure_rejected = 0;
  int max_iterations = 0;
  std::uint32_t faults_seen = 0;  // OR of all fault flags
  // indexed by control::Mode (kRetreat = 5 is the last value)
  std::uint64_t mode_count[6] = {0, 0, 0, 0, 0, 0};
  std::uint64_t solver_status_count[4] = {0, 0, 0, 0};
  std::uint64_t energy_applies = 0;
  std::uint64_t arm_rows = 0;  // steps with a link's energy row in the QP (whole_arm)
  // Soft property P5 (report fields d, v, S, E_lim, m_eq finite): counted, not failed.
  std::uint64_t report_non_finite[5] = {0, 0, 0, 0, 0};
  const char* first_report_non_finite = nullptr;
  std::uint64_t first_report_non_finite_input = 0;
};

inline constexpr int kMaxTicksPerInput = 32;

// The nominal configuration: a reachable 4-way-point cycle (forward kinematics of four
// joint configurations) and the default controller parameters with case C's energy limit.
struct Nominal {
  control::ControllerConfig cfg{};
  control::TrajectoryParams traj{};
  Vec7<double> q_home = Vec7<double>::Zero();
};

inline Nominal makeNominal(const Model<double>& model) {
  Nominal n;
  const double qs[4][7] = {{0.0, 0.5, 0.0, -1.2, 0.0, 0.6, 0.0},
                           {0.5, 0.6, 0.1, -1.0, 0.1, 0.7, 0.2},
                           {0.5, 0.3, 0.1, -1.5, 0.0, 0.4, 0.0},
                           {-0.3, 0.4, -0.1, -1.3, 0.0, 0.5, -0.2}};
  Data<double> data;
  n.traj.num_waypoints = 4;
  for (int w = 0; w < 4; ++w) {
    Vec7<double> q;
    for (int i = 0; i < 7; ++i) q[i] = qs[w][i];
    (void)forwardKinematics(model, data, q);
    // Tool point = flange origin plus the model's tool offset.
    const Pose<double>& P = data.body_pose[model.ee_body];
    n.traj.position_m[w] = P.p + P.R * model.tool_offset_m;
    n.traj.rotation[w] = P.R;
    n.traj.segment_duration_s[w] = 1.0;
  }
  n.traj.dwell_s = 0.2;
  n.traj.approach_duration_s = 1.0;
  for (int i = 0; i < 7; ++i) n.q_home[i] = qs[0][i];
  return n;
}

// Runs one input. Returns false and fills `fail` at the first property violation.
class StepFuzzer {
 public:
  explicit StepFuzzer(const Model<double>& model)
      : model_(model), nominal_(makeNominal(model)), ctrl_(model) {}

  bool runOne(const std::uint8_t* data, std::size_t size, PropertyFailure& fail) {
    ByteSource in(data, size);
    ++stats_.inputs;
    // Hostility of this input: 0: never a nasty value, 1: 1/64, 2: 1/8, 3: 22 %.
    static constexpr int kPlausibleBelow[4] = {256, 252, 224, 200};
    in.setPlausibleBelow(kPlausibleBelow[in.u8() % 4u]);

    // --- configuration: nominal, with some fields replaced by fuzzed values.
    control::ControllerConfig cfg = nominal_.cfg;
    control::TrajectoryParams traj = nominal_.traj;
    // One input in four perturbs the configuration (most of those are rejected by
    // configure(): the rest of the input then exercises the unconfigured braking).
    const std::uint8_t cfg_sel = in.u8();
    const std::uint8_t cfg_mask = cfg_sel < 64 ? static_cast<std::uint8_t>(1u + cfg_sel % 15u) : 0u;
    if (cfg_mask & 0x01u) {
      cfg.energy.variant = static_cast<control::EnergyVariant>(in.u8() % 5u);  // 4: invalid
      cfg.energy.E_safe_J = in.real(0.0, 0.1);
      cfg.energy.k_N = in.real(0.0, 2.0);
      cfg.energy.d_safe_m = in.real(0.0, 1.0);
      cfg.energy.d_max_m = in.real(0.0, 2.0);
    }
    if (cfg_mask & 0x02u) {
      cfg.dt_s = in.real(1e-4, 5e-3);
      cfg.epsilon = in.real(0.0, 1e-2);
      cfg.ee_radius_m = in.real(-0.1, 0.2);
      cfg.brake_damping_1_s = in.real(0.0, 50.0);
    }
    if (cfg_mask & 0x04u) {
      cfg.joint_state_timeout_s = in.real(0.0, 0.1);
      cfg.obstacle_timeout_s = in.real(0.0, 1.0);
      cfg.max_obstacle_speed_m_s = in.real(0.0, 3.0);
      cfg.max_torque_rate_Nm_s = in.real(0.0, 1e5);
      cfg.q_tolerance_rad = in.real(0.0, 0.2);
      cfg.qd_plausible_factor = in.real(0.5, 3.0);
      // Fault-handling parameters (docs/controller.md, commit 9542fb1): noise margin,
      // payload bound, plausibility bound, receding credit, measurement age.
      cfg.obstacle_distance_margin_m = in.real(-0.05, 0.5);
      cfg.payload_max_kg = in.real(-1.0, 10.0);
      cfg.max_plausible_obstacle_speed_m_s = in.real(0.0, 10.0);
      const std::uint8_t b = in.u8();
      cfg.credit_receding_obstacle = (b & 1u) != 0u;
      cfg.use_measurement_age = (b & 2u) == 0u;
      if ((b & 4u) != 0u) {  // obstacle filter (obstacle_filter.hpp), incl. negative values
        cfg.obstacle_position_sigma_m = in.real(-0.01, 0.1);
        cfg.obstacle_velocity_sigma_m_s = in.real(-0.1, 1.0);
        cfg.obstacle_filter_time_constant_s = in.real(-0.01, 0.5);
      }
      if ((b & 8u) != 0u) {  // whole-arm rows (docs/controller.md "Whole-arm rows")
        cfg.whole_arm.enabled = true;
        cfg.whole_arm.link_radius_m = in.real(-0.05, 0.6);
        cfg.whole_arm.max_equivalent_mass_kg = in.real(-1.0, 1e5);
        cfg.whole_arm.lead_decel_m_s2 = in.real(-1.0, 20.0);
        cfg.whole_arm.lead_speed_m_s = in.real(-1.0, 5.0);
      }
    }
    if (cfg_mask & 0x08u) {
      const int w = in.u8() % 4;
      traj.position_m[w][in.u8() % 3] = in.real(-1.0, 1.0);
      traj.segment_duration_s[w] = in.real(0.0, 2.0);
      traj.dwell_s = in.real(0.0, 1.0);
      traj.approach_duration_s = in.real(0.0, 2.0);
      if (in.u8() & 1u) traj.num_waypoints = static_cast<int>(in.u8() % 12u) - 1;
    }
    const bool configured_ok = ok(ctrl_.configure(cfg, traj));
    if (!configured_ok) ++stats_.configure_rejected;

    // --- ticks
    const int ticks = 1 + in.u8() % kMaxTicksPerInput;
    double now = in.real(0.0, 10.0);
    double js_stamp = now;
    double obs_stamp = now;
    hal::JointStateMsg js;
    js.q_rad = nominal_.q_home;
    hal::ObstacleMsg ob;
    for (int k = 0; k < ticks; ++k) {
      // Which fields this tick changes: each event has probability 1/8 per tick (the
      // first tick always sets a joint state and an obstacle).
      const std::uint8_t what = in.u8();
      const bool new_joint = k == 0 || in.u8() < 32;
      const bool new_obstacle = k == 0 || in.u8() < 32;
      // time: usually +dt, sometimes repeated, backwards, a jump, or non-finite.
      const std::uint8_t tsel = in.u8();
      if (tsel < 224) {
        now += 1e-3;
      } else if (tsel < 232) {
        now -= 1e-3 * (tsel % 3);  // repeated or backwards
      } else if (tsel < 244) {
        now += 1e-3 * (tsel % 50);  // late tick
      } else {
        now = in.real(-1.0, 100.0);
      }
      js_stamp = (what & 0x07u) == 0u ? in.real(now - 0.01, now + 0.01) : now;
      js.stamp_s = js_stamp;
      js.valid = (what & 0x38u) != 0u;
      if (new_joint) {
        for (int i = 0; i < kDof; ++i) {
          js.q_rad[i] = in.real(model_.q_min_rad[i], model_.q_max_rad[i]);
          js.qd_rad_s[i] = in.real(-0.5 * model_.qd_max_rad_s[i], 0.5 * model_.qd_max_rad_s[i]);
        }
      } else {  // small continuous change
        for (int i = 0; i < kDof; ++i) {
          if (std::isfinite(js.q_rad[i]) && std::isfinite(js.qd_rad_s[i]))
            js.q_rad[i] += 1e-3 * js.qd_rad_s[i];
        }
      }
      if (new_obstacle) {
        ob.valid = (in.u8() & 7u) != 0u;
        ob.has_velocity = (in.u8() & 1u) != 0u;
        const std::uint8_t shape = in.u8();
        ob.shape = static_cast<hal::ObstacleShape>(shape < 250 ? shape % 3u : 3u + shape % 5u);
        obs_stamp = (in.u8() & 7u) == 0u ? in.real(now - 0.2, now + 0.01) : now;
        ob.stamp_s = obs_stamp;
        for (int a = 0; a < 3; ++a) {
          ob.position_m[a] = in.real(-1.5, 1.5);
          ob.velocity_m_s[a] = in.real(-2.0, 2.0);
          ob.half_extents_m[a] = in.real(0.0, 0.4);
          ob.segment_end_m[a] = in.real(-1.5, 1.5);
        }
        ob.radius_m = in.real(0.0, 0.4);
      } else if ((what & 0xC0u) != 0u) {  // same obstacle, fresh stamp (3 ticks in 4)
        ob.stamp_s = now;
      }

      hal::TorqueCommandMsg cmd;
      control::StepReport rep;
      ctrl_.step(js, ob, now, cmd, rep);
      ++stats_.steps;
      if (!check(js, cmd, rep, configured_ok, k, fail)) return false;
      if (in.exhausted() && k > 0) break;
    }
    return true;
  }

  const FuzzStats& stats() const { return stats_; }

 private:
  bool check(const hal::JointStateMsg& js, const hal::TorqueCommandMsg& cmd,
             const control::StepReport& rep, bool configured_ok, int tick, PropertyFailure& fail) {
    fail.tick = tick;
    for (int i = 0; i < kDof; ++i) {
      const double t = cmd.tau_Nm[i];
      if (!std::isfinite(t)) {
        fail = {tick, "P1 command not finite", i, t};
        return false;
      }
      if (std::abs(t) > model_.tau_max_Nm[i]) {
        fail = {tick, "P2 |tau| > tau_max", i, t};
        return false;
      }
      if (!(rep.tau_Nm[i] == t)) {
        fail = {tick, "P5 report tau differs from the command", i, rep.tau_Nm[i]};
        return false;
      }
    }
    if (rep.iterations < 0 || rep.iterations > control::QpWorkspace::kMaxIterations) {
      fail = {tick, "P3 solver iterations outside [0, bound]", -1,
              static_cast<double>(rep.iterations)};
      return false;
    }
    // (Unconfigured, the controller brakes without reading the state: only kConfigInvalid.)
    if (configured_ok && js.valid && (!js.q_rad.allFinite() || !js.qd_rad_s.allFinite()) &&
        (cmd.fault_flags & control::kJointStateNonFinite) == 0u) {
      fail = {tick, "P4 non-finite joint state not flagged", -1, 0.0};
      return false;
    }
    if (!configured_ok && (cmd.fault_flags & control::kConfigInvalid) == 0u) {
      fail = {tick, "P4 rejected configuration not flagged", -1, 0.0};
      return false;
    }
    const double fields[5] = {rep.d_m, rep.v_m_s, rep.S_J, rep.E_lim_J, rep.m_eq_kg};
    static const char* const kFieldNames[5] = {
        "P5 non-finite report.d_m", "P5 non-finite report.v_m_s", "P5 non-finite report.S_J",
        "P5 non-finite report.E_lim_J", "P5 non-finite report.m_eq_kg"};
    for (int f = 0; f < 5; ++f) {
      if (!std::isfinite(fields[f])) {  // soft: counted and reported, not a failure
        ++stats_.report_non_finite[f];
        if (stats_.first_report_non_finite == nullptr) {
          stats_.first_report_non_finite = kFieldNames[f];
          stats_.first_report_non_finite_input = stats_.inputs - 1;
        }
      }
    }
    if (cmd.fault_flags != rep.faults) {
      fail = {tick, "P5 command fault flags differ from the report", -1, 0.0};
      return false;
    }
    stats_.max_iterations =
        rep.iterations > stats_.max_iterations ? rep.iterations : stats_.max_iterations;
    stats_.faults_seen |= rep.faults;
    const int mode = static_cast<int>(rep.mode);
    static_assert(static_cast<int>(control::Mode::kRetreat) == 5, "mode_count covers every Mode");
    if (mode >= 0 && mode < 6) ++stats_.mode_count[mode];
    if (rep.qp_solved) {
      const int s = static_cast<int>(rep.solver_status);
      if (s >= 0 && s < 4) ++stats_.solver_status_count[s];
    }
    if (rep.constraint_applies) ++stats_.energy_applies;
    if (rep.arm_rows > 0) ++stats_.arm_rows;
    return true;
  }

  Model<double> model_;
  Nominal nominal_;
  control::Controller ctrl_;
  FuzzStats stats_{};
};

// Deterministic byte generator for the seeded driver (splitmix64).
class SeededBytes {
 public:
  explicit SeededBytes(std::uint64_t seed) : x_(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (x_ += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
  }
  // Fills buf with n random bytes.
  void fill(std::uint8_t* buf, std::size_t n) {
    for (std::size_t i = 0; i < n; i += 8) {
      const std::uint64_t v = next();
      for (std::size_t j = 0; j < 8 && i + j < n; ++j)
        buf[i + j] = static_cast<std::uint8_t>(v >> (8 * j));
    }
  }

 private:
  std::uint64_t x_;
};

}  // namespace lwr::fuzz
