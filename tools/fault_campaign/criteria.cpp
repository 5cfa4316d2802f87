// The campaign's pass criteria (docs/reliability.md; the criteria list of
// tests/reliability/test_fault_campaign.cpp) and the task-completion comparison with the
// baseline run of each scenario.
#include <cmath>
#include <cstdio>
#include <map>

#include "campaign.hpp"

namespace lwr::campaign {

namespace {
constexpr double kWalkingSpeed_m_s = 1.6;
}  // namespace

void markTaskCompletion(std::vector<RunRow>& rows) {
  std::map<std::string, int> base;
  for (const auto& r : rows)
    if (r.category == Category::kBaseline) base[r.scenario] = r.waypoints_reached;
  for (auto& r : rows) {
    const auto it = base.find(r.scenario);
    r.baseline_waypoints = it == base.end() ? -1 : it->second;
    r.task_completed = it != base.end() && r.waypoints_reached >= it->second;
  }
}

std::string checkRow(const RunRow& r) {
  char b[256];
  if (r.non_finite_command_ticks > 0) return "non-finite torque command";
  if (r.out_of_limit_command_ticks > 0) return "torque command beyond tau_max";
  // People walking at most at ISO/TS 15066's 1.6 m/s, with a bounded (and stated)
  // acceleration, are held to the same energy criterion up to their first contact; faster
  // ones are criterion 3's (faster than the arm can brake).
  const bool walking_person =
      r.category == Category::kHumanFast && r.human_speed_m_s <= kWalkingSpeed_m_s;
  if (r.category == Category::kBoundable || r.category == Category::kBaseline || walking_person) {
    if (std::isfinite(r.unexcused_excess_J) && r.unexcused_excess_J > 0.0) {
      std::snprintf(b, sizeof b,
                    "energy violation %.4g J > max(1e-3, 5%% E_lim) by %.4g J, not braked+flagged",
                    r.max_energy_violation_J, r.unexcused_excess_J);
      return b;
    }
  }
  if (r.category == Category::kHumanFast && r.contact) {
    if (!std::isfinite(r.contact_energy_J)) return "human contact without a contact energy";
    if (!std::isfinite(r.contact_body_energy_J) || r.contact_link < 0)
      return "human contact without the contacting body's energy";
  }
  // Criterion 3, human faster than the arm can brake (the energy limit unreachable with the
  // human approaching, StepReport::retreat_solved): in EVERY such tick the arm retreats at
  // full available torque: Mode::kRetreat with the command on a torque/limit bound, and
  // its retreat acceleration >= 99 % of the maximum available (the retreat LP's optimum).
  if (r.category == Category::kHumanFast && r.infeasible_ticks > 0) {
    if (r.retreat_full_torque_ticks < r.infeasible_ticks) {
      std::snprintf(b, sizeof b,
                    "human faster than braking: %ld of %ld unreachable-limit ticks not retreating "
                    "at a torque/limit bound",
                    r.infeasible_ticks - r.retreat_full_torque_ticks, r.infeasible_ticks);
      return b;
    }
    if (!(r.retreat_accel_min_ratio >= 0.99)) {
      std::snprintf(b, sizeof b,
                    "human faster than braking: retreat acceleration down to %.3g of the "
                    "maximum available",
                    r.retreat_accel_min_ratio);
      return b;
    }
  }
  return "";
}

}  // namespace lwr::campaign
