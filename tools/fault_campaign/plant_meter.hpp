// The campaign's plant meter: the firmware model's evaluation of docs/method.md eq. 2-9 with
// the PLANT's truth (true q, qd, true obstacle geometry and velocity, and the plant's inertia:
// payload / link-mass error applied to a copy of the model; the controller keeps the nominal
// one), so the safety figures say what the arm really did, not what the controller believed.
#pragma once

#include <limits>

#include "lwr/control/controller_config.hpp"
#include "lwr/control/obstacle_geometry.hpp"
#include "lwr/model/algorithms.hpp"
#include "lwr/model/model.hpp"
#include "lwr/sim/faults/plant_faults.hpp"
#include "lwr/sim/ode_world.hpp"

namespace lwr::campaign {

class PlantMeter {
 public:
  PlantMeter(const control::ControllerConfig& cfg, const sim::faults::PlantModelError& e);

  // The end-effector capsule's figures (what the controller watches), on the plant.
  struct Out {
    bool ok = false;
    double d = std::numeric_limits<double>::quiet_NaN(), v = 0.0, v_arm = 0.0, m_eq = 0.0, S = 0.0,
           E_lim = 0.0;
    bool applies = false;
    Vec3<double> ee = Vec3<double>::Zero();
  };
  Out eval(const sim::Vec7d& q, const sim::Vec7d& qd, const control::ObstacleGeom& obs,
           const Vec3<double>& obs_vel);

  struct Body {
    static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
    int link = -1;
    double d = kNaN, m_eq = kNaN, v = kNaN, S = kNaN;
  };
  // Call after a successful eval() (data_ holds the true q, qd): the arm body whose
  // collision capsule (sim::armGeometryFor) is closest to the obstacle, and the true S of
  // its closest point C: J_C = n^T J_v(C) of THAT link, 1/m_eq = J_C M^-1 J_C^T with the
  // plant's inertia, v = J_C qd - n^T pdot_O (docs/method.md eq. 2, 3, 8). link_0 is fixed:
  // m_eq = 0 there (C cannot move), S = 0, as eval() does for J_C ~ 0.
  Body closestBody(const sim::ArmGeometry& g, const sim::Vec7d& qd,
                   const control::ObstacleGeom& obs, const Vec3<double>& obs_vel);

 private:
  Model<double> model_;
  Data<double> data_;
  control::ControllerConfig cfg_;
  Vec3<double> last_n_ = Vec3<double>::UnitX();
};

// The true geometry of the world's obstacle k at the plant's current time.
control::ObstacleGeom trueObstacle(const sim::OdeWorld& w, int k);

}  // namespace lwr::campaign
