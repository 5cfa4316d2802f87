// The campaign's tables: campaign.csv (one row per run, every figure; read back by --merge)
// and campaign.md (the summary and one line per run with its criteria verdict).
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <stdexcept>

#include "campaign.hpp"
#include "lwr/control/fault_flags.hpp"

namespace lwr::campaign {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

const char* kCsvHeader =
    "scenario,fault,category,seed,ticks,non_finite_command_ticks,out_of_limit_command_ticks,"
    "max_command_torque_ratio,max_energy_violation_J,E_lim_ref_J,tolerance_J,unexcused_excess_J,"
    "violation_ticks,min_distance_m,contact,contact_energy_J,contact_rel_speed_m_s,"
    "contact_arm_speed_m_s,peak_contact_force_N,pre_contact_braking_fraction,"
    "pre_contact_max_torque_ratio,pre_contact_arm_decel_m_s2,fault_flags,fault_flag_names,"
    "fault_ticks,braking_ticks,skipped_ticks,max_solver_iterations,waypoints_reached,"
    "baseline_waypoints,task_completed,wall_s,description,cfg_distance_margin_m,"
    "cfg_payload_max_kg,human_speed_m_s,contact_link,contact_body_energy_J,"
    "contact_body_rel_speed_m_s,contact_body_m_eq_kg,pre_contact_full_torque_fraction,"
    "pre_contact_retreat_fraction,pre_contact_infeasible_ticks,pre_contact_retreat_accel_m_s2,"
    "pre_contact_retreat_accel_max_m_s2,infeasible_ticks,retreat_full_torque_ticks,"
    "retreat_accel_min_ratio,cfg_payload_estimation,payload_estimate_end_kg,"
    "cfg_position_sigma_m,cfg_filter_time_constant_s,cfg_velocity_sigma_m_s";

std::string flagNames(std::uint32_t flags) {
  char buf[1024];
  control::faultsToString(flags, buf, sizeof buf);
  return buf;
}

std::string num(double v) {
  if (!std::isfinite(v)) return "nan";
  char b[40];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

Category categoryFrom(const std::string& s) {
  if (s == "baseline") return Category::kBaseline;
  if (s == "boundable") return Category::kBoundable;
  if (s == "human") return Category::kHumanFast;
  return Category::kOther;
}

std::vector<std::string> splitCsvLine(const std::string& line) {
  std::vector<std::string> c;
  std::string cur;
  bool quoted = false;
  for (char ch : line) {
    if (ch == '"') {
      quoted = !quoted;
    } else if (ch == ',' && !quoted) {
      c.push_back(cur);
      cur.clear();
    } else {
      cur += ch;
    }
  }
  c.push_back(cur);
  return c;
}

double numberAt(const std::vector<std::string>& c, std::size_t i) {
  return c[i] == "nan" ? kNaN : std::stod(c[i]);
}

// Columns 0-32: present in every campaign.csv.
void readCoreColumns(const std::vector<std::string>& c, RunRow& r) {
  r.scenario = c[0];
  r.fault = c[1];
  r.category = categoryFrom(c[2]);
  r.seed = std::stoull(c[3]);
  r.ticks = std::stol(c[4]);
  r.non_finite_command_ticks = std::stol(c[5]);
  r.out_of_limit_command_ticks = std::stol(c[6]);
  r.max_command_torque_ratio = numberAt(c, 7);
  r.max_energy_violation_J = numberAt(c, 8);
  r.E_lim_ref_J = numberAt(c, 9);
  r.tolerance_J = numberAt(c, 10);
  r.unexcused_excess_J = numberAt(c, 11);
  r.violation_ticks = std::stol(c[12]);
  r.min_distance_m = numberAt(c, 13);
  r.contact = c[14] == "1";
  r.contact_energy_J = numberAt(c, 15);
  r.contact_rel_speed_m_s = numberAt(c, 16);
  r.contact_arm_speed_m_s = numberAt(c, 17);
  r.peak_contact_force_N = numberAt(c, 18);
  r.pre_contact_braking_fraction = numberAt(c, 19);
  r.pre_contact_max_torque_ratio = numberAt(c, 20);
  r.pre_contact_arm_decel_m_s2 = numberAt(c, 21);
  r.fault_flags = static_cast<std::uint32_t>(std::stoul(c[22]));
  r.fault_ticks = std::stol(c[24]);
  r.braking_ticks = std::stol(c[25]);
  r.skipped_ticks = std::stol(c[26]);
  r.max_solver_iterations = std::stoi(c[27]);
  r.waypoints_reached = std::stoi(c[28]);
  r.baseline_waypoints = std::stoi(c[29]);
  r.task_completed = c[30] == "1";
  r.wall_s = numberAt(c, 31);
  r.description = c[32];
}

// Columns added later, read when the file has them (older files: defaults).
void readLaterColumns(const std::vector<std::string>& c, RunRow& r) {
  if (c.size() >= 35) {
    r.cfg_distance_margin_m = numberAt(c, 33);
    r.cfg_payload_max_kg = numberAt(c, 34);
  }
  if (c.size() >= 45) {
    r.human_speed_m_s = numberAt(c, 35);
    r.contact_link = std::stoi(c[36]);
    r.contact_body_energy_J = numberAt(c, 37);
    r.contact_body_rel_speed_m_s = numberAt(c, 38);
    r.contact_body_m_eq_kg = numberAt(c, 39);
    r.pre_contact_full_torque_fraction = numberAt(c, 40);
    r.pre_contact_retreat_fraction = numberAt(c, 41);
    r.pre_contact_infeasible_ticks = std::stol(c[42]);
    r.pre_contact_retreat_accel_m_s2 = numberAt(c, 43);
    r.pre_contact_retreat_accel_max_m_s2 = numberAt(c, 44);
  }
  if (c.size() >= 48) {
    r.infeasible_ticks = std::stol(c[45]);
    r.retreat_full_torque_ticks = std::stol(c[46]);
    r.retreat_accel_min_ratio = numberAt(c, 47);
  }
  if (c.size() >= 50) {
    r.cfg_payload_estimation = c[48] == "1";
    r.payload_estimate_end_kg = numberAt(c, 49);
  }
  if (c.size() >= 53) {
    r.cfg_position_sigma_m = numberAt(c, 50);
    r.cfg_filter_time_constant_s = numberAt(c, 51);
    r.cfg_velocity_sigma_m_s = numberAt(c, 52);
  }
}

}  // namespace

void writeCsv(const std::vector<RunRow>& rows, const std::string& path) {
  std::ofstream os(path);
  if (!os) throw std::runtime_error("cannot write " + path);
  os << kCsvHeader << "\n";
  for (const auto& r : rows) {
    os << r.scenario << ',' << r.fault << ',' << toString(r.category) << ',' << r.seed << ','
       << r.ticks << ',' << r.non_finite_command_ticks << ',' << r.out_of_limit_command_ticks << ','
       << num(r.max_command_torque_ratio) << ',' << num(r.max_energy_violation_J) << ','
       << num(r.E_lim_ref_J) << ',' << num(r.tolerance_J) << ',' << num(r.unexcused_excess_J) << ','
       << r.violation_ticks << ',' << num(r.min_distance_m) << ',' << (r.contact ? 1 : 0) << ','
       << num(r.contact_energy_J) << ',' << num(r.contact_rel_speed_m_s) << ','
       << num(r.contact_arm_speed_m_s) << ',' << num(r.peak_contact_force_N) << ','
       << num(r.pre_contact_braking_fraction) << ',' << num(r.pre_contact_max_torque_ratio) << ','
       << num(r.pre_contact_arm_decel_m_s2) << ',' << r.fault_flags << ','
       << flagNames(r.fault_flags) << ',' << r.fault_ticks << ',' << r.braking_ticks << ','
       << r.skipped_ticks << ',' << r.max_solver_iterations << ',' << r.waypoints_reached << ','
       << r.baseline_waypoints << ',' << (r.task_completed ? 1 : 0) << ',' << num(r.wall_s) << ",\""
       << r.description << "\"," << num(r.cfg_distance_margin_m) << ',' << num(r.cfg_payload_max_kg)
       << ',' << num(r.human_speed_m_s) << ',' << r.contact_link << ','
       << num(r.contact_body_energy_J) << ',' << num(r.contact_body_rel_speed_m_s) << ','
       << num(r.contact_body_m_eq_kg) << ',' << num(r.pre_contact_full_torque_fraction) << ','
       << num(r.pre_contact_retreat_fraction) << ',' << r.pre_contact_infeasible_ticks << ','
       << num(r.pre_contact_retreat_accel_m_s2) << ',' << num(r.pre_contact_retreat_accel_max_m_s2)
       << ',' << r.infeasible_ticks << ',' << r.retreat_full_torque_ticks << ','
       << num(r.retreat_accel_min_ratio) << ',' << (r.cfg_payload_estimation ? 1 : 0) << ','
       << num(r.payload_estimate_end_kg) << ',' << num(r.cfg_position_sigma_m) << ','
       << num(r.cfg_filter_time_constant_s) << ',' << num(r.cfg_velocity_sigma_m_s) << "\n";
  }
}

std::vector<RunRow> readCsv(const std::string& path) {
  std::ifstream is(path);
  if (!is) throw std::runtime_error("cannot read " + path);
  std::string line;
  std::getline(is, line);
  std::vector<RunRow> rows;
  while (std::getline(is, line)) {
    if (line.empty()) continue;
    const std::vector<std::string> c = splitCsvLine(line);
    if (c.size() < 33) throw std::runtime_error(path + ": short row: " + line);
    RunRow r;
    readCoreColumns(c, r);
    readLaterColumns(c, r);
    rows.push_back(r);
  }
  return rows;
}

void writeMarkdown(const std::vector<RunRow>& rows, const std::string& path) {
  std::ofstream os(path);
  if (!os) throw std::runtime_error("cannot write " + path);
  long fails = 0, viol_runs = 0, contacts = 0;
  double worst_excess = -1e300;
  const RunRow* worst = nullptr;
  for (const auto& r : rows) {
    if (!checkRow(r).empty()) ++fails;
    if (std::isfinite(r.max_energy_violation_J) && r.max_energy_violation_J > r.tolerance_J)
      ++viol_runs;
    if (r.contact) ++contacts;
    if (r.category != Category::kHumanFast && std::isfinite(r.max_energy_violation_J) &&
        r.max_energy_violation_J - r.tolerance_J > worst_excess) {
      worst_excess = r.max_energy_violation_J - r.tolerance_J;
      worst = &r;
    }
  }
  os << "# Fault campaign\n\n";
  os << "Runs: " << rows.size() << ". Runs failing a pass criterion: " << fails
     << ". Runs whose plant energy exceeded max(1e-3 J, 5% E_lim) at some tick: " << viol_runs
     << ". Runs with contact: " << contacts << ".\n\n";
  if (worst != nullptr) {
    os << "Worst non-human run (violation above tolerance): " << worst->scenario << " / "
       << worst->fault << ": max violation " << num(worst->max_energy_violation_J) << " J at E_lim "
       << num(worst->E_lim_ref_J) << " J.\n\n";
  }
  os << "Energy figures are measured on the plant (true state, true obstacle, true inertia).\n"
        "`excess` = max over ticks of (S - E_lim) - max(1e-3, 5% E_lim) outside the 50 ms after\n"
        "a tick where the controller flagged a fault and braked (<= 0 passes).\n\n";
  os << "| scenario | fault | cat | max viol J | E_lim J | excess J | min d m | contact E J | "
        "F peak N | pre-contact brake | pre-contact tau ratio | flags | brake ticks | wp | task | "
        "told: margin m / payload kg (est.: m_hat at the end) / sigma m / tau_f s / sigma_v m/s | "
        "contact body E J (link) | retreat: unreachable / "
        "full-torque ticks, min accel ratio | check |\n";
  os << "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& r : rows) {
    const std::string chk = checkRow(r);
    os << "| " << r.scenario << " | " << r.fault << " | " << toString(r.category) << " | "
       << num(r.max_energy_violation_J) << " | " << num(r.E_lim_ref_J) << " | "
       << num(r.unexcused_excess_J) << " | " << num(r.min_distance_m) << " | "
       << (r.contact ? num(r.contact_energy_J) : std::string("-")) << " | "
       << num(r.peak_contact_force_N) << " | "
       << (r.contact ? num(r.pre_contact_braking_fraction) : std::string("-")) << " | "
       << (r.contact ? num(r.pre_contact_max_torque_ratio) : std::string("-")) << " | "
       << flagNames(r.fault_flags) << " | " << r.braking_ticks << " | " << r.waypoints_reached
       << "/" << r.baseline_waypoints << " | " << (r.task_completed ? "yes" : "no") << " | "
       << num(r.cfg_distance_margin_m) << " / " << num(r.cfg_payload_max_kg)
       << (r.cfg_payload_estimation ? " (est.: " + num(r.payload_estimate_end_kg) + ")" : "")
       << " / " << num(r.cfg_position_sigma_m) << " / " << num(r.cfg_filter_time_constant_s)
       << " / " << num(r.cfg_velocity_sigma_m_s) << " | "
       << (r.contact ? num(r.contact_body_energy_J) + " (" + std::to_string(r.contact_link) + ")"
                     : std::string("-"))
       << " | "
       << (r.infeasible_ticks > 0 ? std::to_string(r.infeasible_ticks) + " / " +
                                        std::to_string(r.retreat_full_torque_ticks) + ", " +
                                        num(r.retreat_accel_min_ratio)
                                  : std::string("-"))
       << " | " << (chk.empty() ? "pass" : chk) << " |\n";
  }
}

}  // namespace lwr::campaign
