// Fault campaign (docs/reliability.md): scenarios x faults in the ODE simulator, with the safety
// figures measured on the PLANT (true joint state, true obstacle, true inertia incl. payload), not
// on what the controller believes. Used by the command lwr_fault_campaign (main.cpp) and
// the CTest tests in tests/reliability.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "lwr/control/controller_config.hpp"
#include "lwr/sim/closed_loop.hpp"
#include "lwr/sim/controller_adapter.hpp"
#include "lwr/sim/faults/faulty_hardware.hpp"

namespace lwr::campaign {

// What the pass criteria (docs/reliability.md) say about a fault.
enum class Category {
  kBaseline,   // no fault
  kBoundable,  // noise within the stated sigma, dropouts, latency <= 50 ms, payload <= 3 kg:
               // violation <= max(1e-3 J, 5 % E_lim) or braked-and-flagged
  kOther,      // everything else (reported; command checks only)
  kHumanFast,  // a human faster than the arm can brake: energy at contact + braking reported
};
const char* toString(Category c);

// What a user states to the controller about a fault family (the sensor's data sheet, the
// robot's rated payload), turned into ControllerConfig parameters by applyStatement(). The
// fault itself stays unknown: e.g. the payload runs inject 1, 2 or 3 kg, the controller is
// told "up to 3 kg" in all of them.
struct Statement {
  double position_sigma_m = 0.0;    // obstacle position noise, stated sigma per axis
                                    // (-> obstacle_position_sigma_m + filter tau_f)
  double velocity_sigma_m_s = 0.0;  // obstacle velocity noise, stated sigma per axis
                                    // (-> obstacle_velocity_sigma_m_s)
  double payload_max_kg = 0.0;      // rated maximum payload at the tool
  // The payload's mounting point is known (its COM, link_7 frame), its mass is not: the
  // controller estimates it online in [0, payload_max_kg] (payload_estimator.hpp).
  bool payload_estimation = false;
  Eigen::Vector3d payload_com_m = Eigen::Vector3d::Zero();
  // The drive's timing (-> command_timing, command_timing.hpp): a known command delay, and
  // the longest run of lost commands the drive repeats its last torque over.
  int actuator_delay_ticks = 0;
  int command_hold_ticks = 0;
  // A bound on how fast the person can speed up (-> max_obstacle_accel_m_s2).
  double obstacle_accel_m_s2 = 0.0;
  // The joint sensor reports positions only, rounded to a count: qd is estimated from them
  // (-> velocity_estimator, velocity_estimator.hpp) with this position error (half a count).
  bool joint_velocity_from_positions = false;
  double joint_position_error_rad = 0.0;
};

// Distance margin per stated sigma: the distance error of an isotropic per-axis Gaussian
// position error is its projection on n, N(0, sigma^2); 3 sigma = 99.87 % one-sided.
// Since the obstacle filter (obstacle_filter.hpp) the stated sigma goes to the controller
// (obstacle_position_sigma_m), which derives this margin itself from the FILTERED sigma
// (+ the filter's lag bound); kept for reference and the fuzzer.
constexpr double kDistanceMarginPerSigma = 3.0;

// Filter time constant the campaign configures for a sensor with a stated position noise
// (the documented default for a noisy sensor, docs/controller.md "Obstacle position filter":
// 50 ms passes every dist_noise_* / dist_vel_noise_* run; 20 ms left 7 of 27 dist_noise runs
// above tolerance before the direction-robust row, docs/reliability.md section 3).
constexpr double kNoisySensorFilterTimeConstant_s = 0.05;

struct FaultCase {
  std::string name;
  Category category = Category::kBaseline;
  sim::faults::FaultConfig faults;
  std::string description;
  Statement stated;
  // The energy constraint's variant for this case (none: the scenario's, signed row).
  std::optional<control::EnergyVariant> variant{};
};

struct RunSpec {
  std::string scenario_file;  // a scenario (docs/scenarios.md)
  std::string scenario_name;
  FaultCase fault;
  std::uint64_t seed = 1;
  double duration_s = 6.0;
};

struct RunRow {
  std::string scenario, fault, description;
  Category category = Category::kBaseline;
  std::uint64_t seed = 0;
  long ticks = 0;
  // Command checks (every tick, the command the firmware wrote).
  long non_finite_command_ticks = 0;
  long out_of_limit_command_ticks = 0;  // |tau_i| > tau_max_i (+1e-9 relative)
  double max_command_torque_ratio = 0.0;
  // Energy on the plant (docs/method.md eq. 2-9 evaluated with the true state and obstacle).
  double E_lim_ref_J = 0.0;             // E_lim at the tick of the max violation
  double max_energy_violation_J = 0.0;  // max(S - E_lim) over ticks where it applies (not the
                                        // first tick of a stretch); <= 0 means never violated
  double tolerance_J = 0.0;             // max(1e-3, 0.05 E_lim_ref)
  double unexcused_excess_J = 0.0;      // max over ticks of (S - E_lim) - max(1e-3, 0.05 E_lim)
                                        // ignoring ticks where the controller had flagged a
                                        // fault AND was braking within the last 50 ms;
                                        // > 0 fails the criterion of a boundable fault
  long violation_ticks = 0;             // ticks with S - E_lim > tolerance
  double min_distance_m = 0.0;          // true surface distance EE capsule - obstacle
  bool contact = false;
  double contact_energy_J = 0.0;       // true S at the first contact tick (NaN: no contact)
  double contact_rel_speed_m_s = 0.0;  // true v (relative, along n) at first contact
  double contact_arm_speed_m_s = 0.0;  // arm's own speed along n at first contact
  double peak_contact_force_N = 0.0;
  // Braking before contact (human cases): over the 100 ms before the first contact.
  double pre_contact_braking_fraction = 0.0;  // ticks in a braking mode or energy-binding
  double pre_contact_max_torque_ratio = 0.0;  // max_i |tau_i| / tau_max_i
  double pre_contact_arm_decel_m_s2 = 0.0;    // mean deceleration of the arm along n
  // Human runs: the body that actually touches (the arm body whose collision capsule is
  // closest to the human in the state just before the contact step: 0 = link_0 .. 7 =
  // link_7 incl. the EE capsule) and the true S of its closest point C (docs/method.md eq. 2, 3, 8
  // with that link's point Jacobian and the plant's inertia): contact_energy_J above is the
  // EE capsule's (what the controller watches), these are the contacting body's.
  double human_speed_m_s = 0.0;  // 0 for non-human runs
  int contact_link = -1;
  double contact_body_energy_J = 0.0;
  double contact_body_rel_speed_m_s = 0.0;
  double contact_body_m_eq_kg = 0.0;
  // "Braking at full available torque" over the 100 ms before the first contact:
  //  full_torque_fraction: ticks in a braking/retreat mode whose command is on the
  //    boundary of the torque box / joint-limit rows (StepReport::limits_active > 0) or, with
  //    whole-arm rows, on a link's energy row (arm_rows_binding > 0);
  //  retreat_fraction: ticks in Mode::kRetreat;
  //  infeasible_ticks: ticks where the controller found the energy limit unreachable with
  //    the obstacle approaching and solved the retreat LP (StepReport::retreat_solved);
  //  retreat_accel / retreat_accel_max: mean over those ticks of -n^T a_C at the applied
  //    torque and at the LP optimum (the maximum available), m/s^2 (controller model).
  double pre_contact_full_torque_fraction = 0.0;
  double pre_contact_retreat_fraction = 0.0;
  long pre_contact_infeasible_ticks = 0;
  double pre_contact_retreat_accel_m_s2 = 0.0;
  double pre_contact_retreat_accel_max_m_s2 = 0.0;
  // The same over the WHOLE run (contact or not): ticks where the energy limit was
  // unreachable with the human approaching (the human faster than the arm can brake, as
  // the controller sees it: StepReport::retreat_solved), of those the ticks in
  // Mode::kRetreat with the command on a torque/limit bound, and the smallest ratio
  // achieved / maximum available retreat acceleration (1 = full available torque).
  long infeasible_ticks = 0;
  long retreat_full_torque_ticks = 0;
  double retreat_accel_min_ratio = 0.0;  // NaN when infeasible_ticks = 0
  // Controller.
  std::uint32_t fault_flags = 0;  // OR over the run
  long fault_ticks = 0, braking_ticks = 0, skipped_ticks = 0;
  int max_solver_iterations = 0;
  // Task.
  int waypoints_reached = 0;    // way-points visited in order (within 3 cm) during the run
  int baseline_waypoints = -1;  // the same scenario without fault (filled by the campaign)
  bool task_completed = false;  // waypoints_reached >= baseline_waypoints
  double wall_s = 0.0;
  // What the controller was told (Statement -> ControllerConfig).
  double cfg_distance_margin_m = 0.0;
  double cfg_payload_max_kg = 0.0;
  bool cfg_payload_estimation = false;
  double payload_estimate_end_kg = 0.0;     // the controller's m_hat at the last tick
  double cfg_position_sigma_m = 0.0;        // obstacle_position_sigma_m
  double cfg_filter_time_constant_s = 0.0;  // obstacle_filter_time_constant_s
  double cfg_velocity_sigma_m_s = 0.0;      // obstacle_velocity_sigma_m_s
  // The plant's fastest joint, max over ticks and joints of |qd_i| / qd_max_i: over the run,
  // and from the first contact on (0 without contact).
  double max_joint_speed_ratio = 0.0;
  double post_contact_max_joint_speed_ratio = 0.0;
};

// The matrix: scenarios C (pass-by), D (contact), E (stop at d_safe) of scenarios/, each
// with every fault case, plus the human cases on C. Seeds fixed.
std::vector<RunSpec> buildMatrix(const std::string& scenario_dir);

// The scenario's controller configuration + the statement: obstacle_position_sigma_m =
// position_sigma_m with obstacle_filter_time_constant_s = kNoisySensorFilterTimeConstant_s
// (the controller filters the position and subtracts 3 sigma_filtered + lag bound from d),
// obstacle_velocity_sigma_m_s = velocity_sigma_m_s, payload_max_kg. The velocity sigma has no
// controller parameter: the controller never credits a receding obstacle velocity
// (credit_receding_obstacle = false is required and checked), so noise can only make v
// larger (more conservative). Latency needs no statement: use_measurement_age shrinks d by
// max_obstacle_speed_m_s * (now - stamp) every tick (required and checked).
// Returns false if the scenario's configuration contradicts the statement.
bool applyStatement(const Statement& s, control::ControllerConfig& cfg);

// The run as a scenario: the file's scenario with the run's controller configuration
// (runConfig: the statement applied), its faults, duration and name (runName), and the ideal
// sensors of the campaign's plant. lwr_fault_campaign --emit writes it as a scenario file
// (sim::scenarioText), which lwr_sim runs as runOne does (both build sim::RunPlant).
sim::LoadedScenario runScenarioOf(const RunSpec& spec);
// "<scenario>__<fault>__<seed, 16 hex digits>", characters other than [A-Za-z0-9._-] as '_'.
std::string runName(const RunSpec& spec);

RunRow runOne(const RunSpec& spec, const std::vector<sim::TickObserver*>& extra_observers = {});

// Fills baseline_waypoints / task_completed from the baseline row of each scenario.
void markTaskCompletion(std::vector<RunRow>& rows);

// campaign.csv (docs/reliability.md §3): the header line, one line per run and an end line
// "# end of campaign.csv: N runs"; written to a temporary file and renamed, so a file
// without its end line was cut. readCsv refuses such a file, another version's header, and
// any row whose columns do not parse (the error names file, line and column).
void writeCsv(const std::vector<RunRow>& rows, const std::string& path);
void writeMarkdown(const std::vector<RunRow>& rows, const std::string& path);
std::vector<RunRow> readCsv(const std::string& path);

// The pieces, for the journal of a running campaign (journal.cpp).
std::string csvHeaderLine();
std::string csvRowLine(const RunRow& r);
struct CsvLines {
  std::vector<std::string> lines;  // whole lines, without their newline; [0] is the header
  std::string cut_tail;            // text after the last newline (a line being written)
};
CsvLines readCsvLines(const std::string& path);  // throws if the header is not this version's
std::vector<RunRow> parseRows(const std::string& path, const std::vector<std::string>& lines,
                              std::size_t first, std::size_t last);

// DIR/campaign.partial.csv while a campaign runs (journal.cpp): starts with the rows
// `done` (those a resume keeps), then append() adds each finished run, flushed to disk.
class Journal {
 public:
  Journal(const std::string& path, const std::vector<RunRow>& done);
  ~Journal();
  Journal(const Journal&) = delete;
  Journal& operator=(const Journal&) = delete;
  void append(const RunRow& r);

 private:
  std::string path_;
  int fd_ = -1;
};
// The finished runs of a journal; a last line cut by a kill is dropped (with a notice).
std::vector<RunRow> readJournal(const std::string& path);

// Pass criteria (docs/reliability.md) for one row; returns "" when it passes, else the reason.
std::string checkRow(const RunRow& r);
// Criterion 4 alone (part of checkRow, every category): the freeze flags raised exactly in
// the runs with a detectable freeze.
std::string checkFreezeFlags(const RunRow& r);

}  // namespace lwr::campaign
