// What the stages of one controller tick found, collected while the tick runs and copied
// into the StepReport once, at the end (the report is written last and never read to take
// a decision). Defaults are the report's values for a stage that did not run.
#pragma once

#include <cstdint>

#include "lwr/common/types.hpp"
#include "lwr/control/energy_constraint.hpp"
#include "lwr/control/obstacle_geometry.hpp"
#include "lwr/qp/problem.hpp"

namespace lwr::control {

// The joint state check (docs/controller.md "Fault flags").
struct JointReading {
  bool usable = true;          // a new, finite, valid sample
  bool out_of_range = false;   // usable but implausible: brake, do not track
  bool velocity_known = true;  // false: qd estimated from positions has no estimate yet
  std::uint32_t faults = 0;
};

struct PayloadTrace {
  double estimate_kg = 0.0;  // m_hat in the model this tick
  bool frozen = false;       // not learning this tick
};

struct TaskTrace {
  bool evaluated = false;  // the reference and the task acceleration were computed
  int segment = -1;
  double phase_s = 0.0;
  double phase_rate = 1.0;
  Pose<double> ee_desired{};
  Vec6<double> tracking_error = Vec6<double>::Zero();
  Vec6<double> xdd_c = Vec6<double>::Zero();  // eq. 11
};

// Obstacle freshness, the distance used and the energy terms at C (eq. 2-9).
struct ObstacleTrace {
  bool known = false;       // the tracker holds a sample
  bool fresh = false;       // this tick's message was taken
  double age_s = 0.0;       // since the last sample (or its stamp, use_measurement_age)
  bool evaluated = false;   // the energy stage ran this tick
  bool closest_ok = false;  // closest points found
  ClosestPoints closest{};
  double d_used_m = 0.0;  // shrunk by the worst-case approach over age, the margins
  double filtered_sigma_m = 0.0;
  double filter_margin_m = 0.0;
  double lag_bound_m = 0.0;
  double n_error_bound = 0.0;
  bool contact_ok = false;  // J_C, m_eq and (if applicable) the energy row/cone are in the QP
  EnergyContact contact{};
  Row7<double> JC_Minv = Row7<double>::Zero();  // dv+/dtau / dt (eq. 14)
  bool terms_ok = false;                        // v, m_eq, S and the limit computed
  double v_m_s = 0.0;                           // eq. 3
  double S_J = 0.0;                             // eq. 8
  EnergyLimit limit{};                          // eq. 4-6, 9
};

// The whole-arm rows (controller_arm_rows.cpp).
struct ArmRowsTrace {
  bool evaluated = false;  // the link pairs were computed this tick
  int rows = 0;            // link rows put into the QP
  double min_d_m = 0.0;
  double max_excess_J = 0.0;  // over link pairs inside d_max; -inf when none
  int critical_body = -1;
  bool any_in_zone = false;
};

struct SolveTrace {
  bool solved = false;  // the solver ran this tick
  qp::SolveStatus status = qp::SolveStatus::kInvalidInput;
  int iterations = 0;
  int work = 0;  // priced work the solve charged (qp/work_meter.hpp)
  double objective = 0.0;
  Vec7<double> x = Vec7<double>::Zero();
};

struct RetreatTrace {
  int iterations = 0;
  bool solved = false;
  bool budget_exhausted = false;  // the tick's work budget stopped the retreat solve
  int work = 0;                   // priced work the retreat solve charged
  double accel_max_m_s2 = 0.0;    // -n^T a_C at the retreat point
};

// The QP's rows at the selected torque (before post-processing).
struct AppliedTrace {
  int active_bounds = 0;
  int limits_active = 0;
  int active_rows = 0;
  int active_cones = 0;
  bool constraint_binding = false;
  double predicted_energy_J = 0.0;
  double retreat_accel_m_s2 = 0.0;
  double predicted_v_m_s = 0.0;
  double predicted_S_J = 0.0;
  int arm_rows_binding = 0;
};

struct TickTrace {
  double arm_kinetic_energy_J = 0.0;
  Pose<double> ee_pose{};
  PayloadTrace payload{};
  TaskTrace task{};
  ObstacleTrace obstacle{};
  ArmRowsTrace arm{};
  SolveTrace solve{};
  RetreatTrace retreat{};
  AppliedTrace applied{};
};

}  // namespace lwr::control
