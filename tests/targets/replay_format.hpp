// Binary replay pack (tests/targets): a simulator replay trace (docs/scenarios.md "Replay
// trace", 44 fields per tick) plus the controller configuration of its scenario, as
// little-endian IEEE-754 doubles, so that every target reads it exactly without a decimal
// parser (newlib's strtod needs a heap). Written on the host by replay_pack.cpp from the
// scenario file (lwr::sim::loadFullScenario) and the trace; read by replay_on_target.cpp.
//
//   u32 magic 'LWRP', u32 version, u32 config_doubles, u32 ticks,
//   f64 config[config_doubles]   (visitConfig order below),
//   f64 record[ticks][kReplayFields]
//
// A bundle holds many short packs, each with its own configuration (budget_search.cpp:
// the hunted worst sequences and the random equivalence sequences):
//
//   u32 magic 'LWRB', u32 bundle version, u32 packs, then `packs` packs as above.
//
// visitConfig lists EVERY field of ControllerConfig and TrajectoryParams. A field added to
// the controller and missing here keeps its default on the replaying side: the host replay
// test (bitwise identical torques required) then fails, so the list cannot silently rot.
#pragma once

#include <cstdint>
#include <type_traits>
#include <utility>

#include "lwr/control/controller.hpp"

namespace lwr::targets {

inline constexpr std::uint32_t kReplayMagic = 0x5052574CU;  // "LWRP"
inline constexpr std::uint32_t kReplayVersion = 1;
inline constexpr int kReplayFields = 44;
inline constexpr int kMaxConfigDoubles = 512;
inline constexpr std::uint32_t kBundleMagic = 0x4252574CU;  // "LWRB"
inline constexpr std::uint32_t kBundleVersion = 1;

// Fields added to ControllerConfig while the control area works on it (time scaling, limit
// margin): visited when the header has them, so this file builds against both the
// committed and the in-progress controller. Detection idiom (C++17 void_t).
template <class C, class = void>
struct HasTimeScaling : std::false_type {};
template <class C>
struct HasTimeScaling<C, std::void_t<decltype(std::declval<C&>().time_scaling.enabled),
                                     decltype(std::declval<C&>().time_scaling.rate_min),
                                     decltype(std::declval<C&>().time_scaling.omega_1_s)>>
    : std::true_type {};
template <class C, class = void>
struct HasLimitMargin : std::false_type {};
template <class C>
struct HasLimitMargin<C, std::void_t<decltype(std::declval<C&>().limit_margin)>> : std::true_type {
};

// Fields after the trajectory's are an optional tail: a pack recorded before they existed
// (the committed golden packs) ends before them, and the reader keeps their defaults.
template <class V, class = void>
struct HasOptionalTail : std::false_type {};
template <class V>
struct HasOptionalTail<V, std::void_t<decltype(std::declval<V&>().beginOptionalTail())>>
    : std::true_type {};
template <class V>
void beginOptionalTail(V& v) {
  if constexpr (HasOptionalTail<V>::value) v.beginOptionalTail();
}

template <class V, class Cfg, class Traj>
void visitConfig(V& v, Cfg& c, Traj& t) {
  v(c.dt_s);
  v(c.gains.kp);
  v(c.gains.kd);
  v(c.Qt);
  v(c.epsilon);
  v(c.Qr);
  v(c.regularize_to_damped_gravity);
  v(c.null_damping_1_s);
  v(c.limits.q_min_rad);
  v(c.limits.q_max_rad);
  v(c.limits.qd_max_rad_s);
  v(c.limits.tau_max_Nm);
  v(c.limits.brake_decel_rad_s2);
  v(c.limits.return_gain_1_s);
  v(c.limits.mode);
  v(c.energy.variant);
  v(c.energy.E_safe_J);
  v(c.energy.k_N);
  v(c.energy.d_safe_m);
  v(c.energy.d_max_m);
  v(c.ee_capsule_a_m);
  v(c.ee_capsule_b_m);
  v(c.ee_radius_m);
  v(c.brake_damping_1_s);
  v(c.q_tolerance_rad);
  v(c.qd_plausible_factor);
  v(c.joint_state_timeout_s);
  v(c.max_obstacle_speed_m_s);
  v(c.obstacle_timeout_s);
  v(c.use_measurement_age);
  v(c.obstacle_distance_margin_m);
  v(c.max_plausible_obstacle_speed_m_s);
  v(c.credit_receding_obstacle);
  v(c.payload_max_kg);
  v(c.payload_estimator.enabled);
  v(c.payload_estimator.com_m);
  v(c.payload_estimator.time_constant_s);
  v(c.payload_estimator.max_rate_kg_s);
  v(c.payload_estimator.freeze_distance_m);
  v(c.payload_estimator.min_excitation_Nm_kg);
  v(c.payload_estimator.add_inertia);
  v(c.obstacle_position_sigma_m);
  v(c.obstacle_velocity_sigma_m_s);
  v(c.obstacle_filter_time_constant_s);
  v(c.max_torque_rate_Nm_s);
  v(c.accept_tolerance);
  v(c.retreat_when_infeasible);
  if constexpr (HasTimeScaling<std::remove_const_t<Cfg>>::value) {
    v(c.time_scaling.enabled);
    v(c.time_scaling.error_start_m);
    v(c.time_scaling.error_stop_m);
    v(c.time_scaling.rate_min);
    v(c.time_scaling.omega_1_s);
    v(c.time_scaling.max_rate_decrease_1_s);
    v(c.time_scaling.max_rate_increase_1_s);
  }
  if constexpr (HasLimitMargin<std::remove_const_t<Cfg>>::value) v(c.limit_margin);
  v(t.num_waypoints);
  for (int i = 0; i < control::kMaxWaypoints; ++i) {
    v(t.position_m[i]);
    v(t.rotation[i]);
    v(t.segment_duration_s[i]);
  }
  v(t.dwell_s);
  v(t.approach_duration_s);
  beginOptionalTail(v);
  v(c.whole_arm.enabled);
  v(c.whole_arm.link_radius_m);
  v(c.whole_arm.max_equivalent_mass_kg);
  v(c.whole_arm.lead_decel_m_s2);
  v(c.whole_arm.lead_speed_m_s);
}

// Flattens every scalar to a double (bool/int/enum converted exactly).
struct ConfigWriter {
  double* out;
  int n = 0;
  void put(double x) {
    if (n < kMaxConfigDoubles) out[n] = x;
    ++n;
  }
  template <class T>
  void operator()(const T& x) {
    if constexpr (std::is_arithmetic_v<T>) {
      put(static_cast<double>(x));
    } else if constexpr (std::is_enum_v<T>) {
      put(static_cast<double>(static_cast<std::underlying_type_t<T>>(x)));
    } else {  // fixed-size Eigen matrix
      for (int i = 0; i < x.size(); ++i) put(x.data()[i]);
    }
  }
};

struct ConfigReader {
  const double* in;
  int count;
  int n = 0;
  bool overrun = false;
  bool tail_missing = false;  // the pack ended at the optional tail: its fields keep defaults
  void beginOptionalTail() { tail_missing = n == count; }
  double get() {
    if (n >= count) {
      overrun = true;
      return 0.0;
    }
    return in[n++];
  }
  template <class T>
  void operator()(T& x) {
    if (tail_missing) return;
    if constexpr (std::is_same_v<T, bool>) {
      x = get() != 0.0;
    } else if constexpr (std::is_arithmetic_v<T>) {
      x = static_cast<T>(get());
    } else if constexpr (std::is_enum_v<T>) {
      x = static_cast<T>(static_cast<std::underlying_type_t<T>>(get()));
    } else {
      for (int i = 0; i < x.size(); ++i) x.data()[i] = get();
    }
  }
};

// One tick of the trace, decoded from its 44 doubles.
struct ReplayTick {
  double now_s = 0.0;
  hal::JointStateMsg js;
  hal::ObstacleMsg ob;
  Vec7<double> tau_Nm = Vec7<double>::Zero();
  std::uint32_t status_word = 0;
  std::uint32_t fault_flags = 0;
};

inline void decodeTick(const double* f, ReplayTick& t) {
  int i = 1;  // f[0] = k
  t.now_s = f[i++];
  t.js.stamp_s = f[i++];
  t.js.valid = f[i++] != 0.0;
  for (int j = 0; j < kDof; ++j) t.js.q_rad(j) = f[i++];
  for (int j = 0; j < kDof; ++j) t.js.qd_rad_s(j) = f[i++];
  t.ob.stamp_s = f[i++];
  t.ob.valid = f[i++] != 0.0;
  t.ob.has_velocity = f[i++] != 0.0;
  t.ob.shape = static_cast<hal::ObstacleShape>(static_cast<int>(f[i++]));
  for (int j = 0; j < 3; ++j) t.ob.position_m(j) = f[i++];
  for (int j = 0; j < 3; ++j) t.ob.velocity_m_s(j) = f[i++];
  t.ob.radius_m = f[i++];
  for (int j = 0; j < 3; ++j) t.ob.half_extents_m(j) = f[i++];
  for (int j = 0; j < 3; ++j) t.ob.segment_end_m(j) = f[i++];
  for (int j = 0; j < kDof; ++j) t.tau_Nm(j) = f[i++];
  t.status_word = static_cast<std::uint32_t>(f[i++]);
  t.fault_flags = static_cast<std::uint32_t>(f[i++]);
}

// The inverse of decodeTick (tick index k in f[0]); the outputs are the command's.
inline void encodeTick(int k, const ReplayTick& t, double* f) {
  int i = 0;
  f[i++] = static_cast<double>(k);
  f[i++] = t.now_s;
  f[i++] = t.js.stamp_s;
  f[i++] = t.js.valid ? 1.0 : 0.0;
  for (int j = 0; j < kDof; ++j) f[i++] = t.js.q_rad(j);
  for (int j = 0; j < kDof; ++j) f[i++] = t.js.qd_rad_s(j);
  f[i++] = t.ob.stamp_s;
  f[i++] = t.ob.valid ? 1.0 : 0.0;
  f[i++] = t.ob.has_velocity ? 1.0 : 0.0;
  f[i++] = static_cast<double>(static_cast<int>(t.ob.shape));
  for (int j = 0; j < 3; ++j) f[i++] = t.ob.position_m(j);
  for (int j = 0; j < 3; ++j) f[i++] = t.ob.velocity_m_s(j);
  f[i++] = t.ob.radius_m;
  for (int j = 0; j < 3; ++j) f[i++] = t.ob.half_extents_m(j);
  for (int j = 0; j < 3; ++j) f[i++] = t.ob.segment_end_m(j);
  for (int j = 0; j < kDof; ++j) f[i++] = t.tau_Nm(j);
  f[i++] = static_cast<double>(t.status_word);
  f[i++] = static_cast<double>(t.fault_flags);
}

}  // namespace lwr::targets
