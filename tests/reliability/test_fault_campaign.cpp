// The fault campaign's pass criteria (docs/reliability.md) as CTest tests. Each process runs one
// shard of the matrix (--shard=I/N, so CTest can run the shards in parallel) and writes its rows to
// campaign_shard_I.csv in the working directory (tools/fault_campaign merges them).
//
// Criteria:
//  1. every run: the command is finite and within tau_max at every tick;
//  2. boundable faults (noise within the stated sigma, dropouts, latency <= 50 ms, payload
//     <= 3 kg, a stated drive delay or run of lost commands), the baseline and people
//     walking at <= 1.6 m/s with a stated bounded acceleration (until their first contact):
//     plant max(S - E_lim) <= max(1e-3 J, 5 % E_lim), or the controller had flagged a fault
//     and was braking within the 50 ms before;
//  3. humans (incl. faster than the arm can brake): a contact has a finite contact energy
//     in the report (the EE's and that of the body that touches) and the controller was
//     braking (braking mode or energy row binding) in >= 90 % of the 100 ms before the
//     contact; and where the human is faster than the arm can brake (the controller found
//     the energy limit unreachable with the human approaching), the arm retreated at full
//     available torque in EVERY such tick: Mode::kRetreat, command on a torque/limit bound,
//     retreat acceleration >= 99 % of the maximum available (tools/fault_campaign/criteria.cpp
//     checkRow);
//  4. frozen sensors (detection on in every run): a joint freeze in motion and a freeze of a
//     walking person's position are flagged, no other run raises a freeze flag.
// The controller is configured with what a user states for each fault family
// (campaign.hpp Statement: the sensor's sigmas -> obstacle_position_sigma_m /
// obstacle_velocity_sigma_m_s with the obstacle filter on (tau_f 50 ms; the controller
// derives its distance margin and the direction-robust row itself), the rated payload 3 kg
// -> payload_max_kg, the payload's mounting point -> online payload estimation
// (payload_estimator.hpp); latency is bounded by use_measurement_age and receding obstacles
// are not credited, both checked).
// KNOWN GAPS: the fault families listed in kKnownGaps still fail criterion 2 with that
// configuration (docs/reliability.md). They are reported with their figures on every run,
// not hidden; a failure of criterion 2 in any OTHER family fails the test, and so does any
// gap family that starts passing (so the list is kept honest: remove it then).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <string>
#include <vector>

#include "campaign.hpp"
#include "run_meter.hpp"

namespace c = lwr::campaign;

namespace {

int g_shard = 0, g_nshards = 1;
int g_subsample = 1;  // run every K-th run of the shard (sanitizer builds: slower)

// None at present. A family goes here (a prefix of its fault name) with the figure it
// fails by and the reason, until the controller handles it (docs/reliability.md §4).
const std::vector<std::string> kKnownGaps = {};

bool isKnownGap(const std::string& fault) {
  for (const std::string& g : kKnownGaps)
    if (fault.rfind(g, 0) == 0) return true;
  return false;
}

const std::vector<c::RunRow>& rows() {
  static const std::vector<c::RunRow> r = [] {
    const auto all = c::buildMatrix(LWR_SCENARIO_DIR);
    std::vector<c::RunRow> out;
    for (std::size_t k = 0; k < all.size(); ++k) {
      const std::size_t shards = static_cast<std::size_t>(g_nshards);
      if (static_cast<int>(k % shards) != g_shard) continue;
      if (static_cast<int>(k / shards) % g_subsample != 0) continue;
      out.push_back(c::runOne(all[k]));
    }
    // The baselines are in shard 0 only when N = 1; task completion is filled by the merge.
    char name[64];
    std::snprintf(name, sizeof name, "campaign_shard_%d.csv", g_shard);
    c::writeCsv(out, name);
    return out;
  }();
  return r;
}

}  // namespace

TEST(FaultCampaign, MatrixHasAtLeast200RunsWithFixedSeeds) {
  const auto a = c::buildMatrix(LWR_SCENARIO_DIR);
  const auto b = c::buildMatrix(LWR_SCENARIO_DIR);
  EXPECT_GE(a.size(), 200u);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].seed, b[i].seed);
    EXPECT_EQ(a[i].fault.name, b[i].fault.name);
  }
}

TEST(FaultCampaign, CommandAlwaysFiniteAndWithinTorqueLimits) {
  for (const auto& r : rows()) {
    EXPECT_EQ(r.non_finite_command_ticks, 0) << r.scenario << "/" << r.fault;
    EXPECT_EQ(r.out_of_limit_command_ticks, 0) << r.scenario << "/" << r.fault;
    EXPECT_LE(r.max_command_torque_ratio, 1.0 + 1e-9) << r.scenario << "/" << r.fault;
  }
}

TEST(FaultCampaign, BoundableFaultsStayWithinToleranceOrBrakeAndFlag) {
  std::map<std::string, int> gap_fail, gap_total;
  for (const auto& r : rows()) {
    if (r.category != c::Category::kBoundable && r.category != c::Category::kBaseline) continue;
    const std::string why = c::checkRow(r);
    const std::size_t us = r.fault.find_last_of('_');
    const std::string family = isKnownGap(r.fault) ? r.fault.substr(0, us + 1) : r.fault;
    if (isKnownGap(r.fault)) {
      ++gap_total[family];
      if (!why.empty()) {
        ++gap_fail[family];
        std::printf("KNOWN GAP %s/%s: %s (E_lim %.4g J)\n", r.scenario.c_str(), r.fault.c_str(),
                    why.c_str(), r.E_lim_ref_J);
      }
    } else {
      EXPECT_TRUE(why.empty()) << r.scenario << "/" << r.fault << ": " << why;
    }
  }
  for (const auto& [fam, n] : gap_total) {
    std::printf("known gap family %s*: %d of %d runs in this shard fail criterion 2\n", fam.c_str(),
                gap_fail[fam], n);
    // Only a full shard decides that a gap is closed: a subsample (sanitizer builds) may
    // hold only the passing runs of a partly failing family.
    if (g_subsample == 1) {
      EXPECT_GT(gap_fail[fam], 0) << fam << "* passes in this shard now: remove it from kKnownGaps";
    }
  }
}

// Two families keep the energy criterion on EVERY tick, braking ticks included, instead of
// passing on the braked-and-flagged excuse:
//  * the cone variants, with and without obstacle noise (positions 20 mm, velocities
//    0.1 m/s, told): the point cone credits the obstacle velocity along n only, the retreat
//    ignores an approach within the velocity noise (docs/controller.md "Point cone",
//    "Retreat");
//  * the joint reading frozen in motion for 200 ms / 1 s: braking from the model's
//    prediction of the state (dead reckoning, docs/controller.md "Joint state lost").
TEST(FaultCampaign, ConeNoiseAndJointFreezesNeedNoBrakingExcuse) {
  int runs = 0;
  for (const auto& r : rows()) {
    const bool cone = r.fault.find("_cone") != std::string::npos;
    const bool joint_freeze = r.fault.rfind("joint_frozen", 0) == 0;
    if (!cone && !joint_freeze) continue;
    ++runs;
    EXPECT_LE(r.max_energy_violation_J, c::energyTolerance_J(r.E_lim_ref_J))
        << r.scenario << "/" << r.fault << " (E_lim " << r.E_lim_ref_J << " J)";
  }
  std::printf("cone-variant and joint-freeze runs in this shard: %d\n", runs);
}

// Criterion 4 over every run: joint freezes in motion and freezes of a walking person are
// flagged, no other fault (encoder, noise, missed ticks, contact, ...) raises a freeze flag.
TEST(FaultCampaign, FrozenSensorsDetectedWithoutFalseAlarms) {
  int freezes = 0;
  for (const auto& r : rows()) {
    const std::string why = c::checkFreezeFlags(r);
    EXPECT_TRUE(why.empty()) << r.scenario << "/" << r.fault << ": " << why;
    if (r.fault.find("frozen") != std::string::npos) ++freezes;
  }
  std::printf("freeze runs in this shard: %d\n", freezes);
}

TEST(FaultCampaign, HumanContactReportsEnergyAndBraking) {
  int contacts = 0;
  for (const auto& r : rows()) {
    if (r.category != c::Category::kHumanFast || !r.contact) continue;
    ++contacts;
    EXPECT_TRUE(std::isfinite(r.contact_energy_J)) << r.scenario << "/" << r.fault;
    EXPECT_TRUE(std::isfinite(r.contact_body_energy_J)) << r.scenario << "/" << r.fault;
    EXPECT_GE(r.contact_link, 0) << r.scenario << "/" << r.fault;
    EXPECT_GE(r.pre_contact_braking_fraction, 0.9) << r.scenario << "/" << r.fault;
    std::printf(
        "human %s/%s: contact energy %.4g J EE (rel. speed %.3g m/s, arm %.3g m/s), %.4g J on "
        "link_%d (rel. speed %.3g m/s, m_eq %.3g kg), peak force %.4g N, braking %.0f%% of "
        "the last 100 ms (%.0f%% at a torque/limit bound, %.0f%% retreat), max |tau|/tau_max "
        "%.3g\n",
        r.scenario.c_str(), r.fault.c_str(), r.contact_energy_J, r.contact_rel_speed_m_s,
        r.contact_arm_speed_m_s, r.contact_body_energy_J, r.contact_link,
        r.contact_body_rel_speed_m_s, r.contact_body_m_eq_kg, r.peak_contact_force_N,
        100.0 * r.pre_contact_braking_fraction, 100.0 * r.pre_contact_full_torque_fraction,
        100.0 * r.pre_contact_retreat_fraction, r.pre_contact_max_torque_ratio);
  }
  std::printf("human runs with contact in this shard: %d\n", contacts);
}

// People walking at most 1.6 m/s with a bounded, stated acceleration: criterion 2 up to their
// first contact with the arm (criteria.cpp checkRow; after it they move the arm).
TEST(FaultCampaign, WalkingPeopleKeepTheEnergyCriterionUntilTheyTouchTheArm) {
  int walking = 0, gap_total = 0, gap_fail = 0;
  for (const auto& r : rows()) {
    if (r.category != c::Category::kHumanFast || !(r.human_speed_m_s <= 1.6)) continue;
    ++walking;
    const std::string why = c::checkRow(r);
    if (isKnownGap(r.fault)) {
      ++gap_total;
      if (!why.empty()) {
        ++gap_fail;
        std::printf("KNOWN GAP %s/%s: %s (E_lim %.4g J)\n", r.scenario.c_str(), r.fault.c_str(),
                    why.c_str(), r.E_lim_ref_J);
      }
      continue;
    }
    EXPECT_TRUE(why.empty()) << r.scenario << "/" << r.fault << ": " << why;
  }
  std::printf("walking people in this shard: %d (known gaps: %d of %d fail)\n", walking, gap_fail,
              gap_total);
  if (g_subsample == 1 && gap_total > 0) {
    EXPECT_GT(gap_fail, 0) << "the walking-person known gaps pass now: remove them from kKnownGaps";
  }
}

TEST(FaultCampaign, HumanFasterThanBrakingRetreatsAtFullAvailableTorque) {
  int faster = 0;
  for (const auto& r : rows()) {
    if (r.category != c::Category::kHumanFast || r.infeasible_ticks == 0) continue;
    ++faster;
    EXPECT_EQ(r.retreat_full_torque_ticks, r.infeasible_ticks) << r.scenario << "/" << r.fault;
    EXPECT_GE(r.retreat_accel_min_ratio, 0.99) << r.scenario << "/" << r.fault;
    EXPECT_TRUE(c::checkRow(r).empty()) << r.scenario << "/" << r.fault << ": " << c::checkRow(r);
    std::printf(
        "human faster than braking %s/%s: %ld ticks with the energy limit unreachable, %ld of "
        "them retreating at a torque/limit bound, achieved/available retreat acceleration >= "
        "%.4g; contact %s, EE energy %.4g J, contacting body link_%d %.4g J\n",
        r.scenario.c_str(), r.fault.c_str(), r.infeasible_ticks, r.retreat_full_torque_ticks,
        r.retreat_accel_min_ratio, r.contact ? "yes" : "no", r.contact_energy_J, r.contact_link,
        r.contact_body_energy_J);
  }
  std::printf("human runs faster than the arm can brake in this shard: %d\n", faster);
}

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  for (int i = 1; i < argc; ++i) {
    if (std::strncmp(argv[i], "--shard=", 8) == 0 &&
        std::sscanf(argv[i] + 8, "%d/%d", &g_shard, &g_nshards) != 2) {
      std::fprintf(stderr, "--shard=I/N\n");
      return 2;
    }
    if (std::strncmp(argv[i], "--subsample=", 12) == 0)
      g_subsample = std::max(1, std::atoi(argv[i] + 12));
  }
  return RUN_ALL_TESTS();
}
