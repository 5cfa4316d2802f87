#include "plant_meter.hpp"

#include "lwr/control/contact_point.hpp"
#include "lwr/control/controller.hpp"

namespace lwr::campaign {

namespace {

// The plant's inertia: link-mass scale and payload on the model, the same composition as
// sim::faults::applyPlantModelError applies to the plant's URDF chain (parallel axis).
void applyModelError(const sim::faults::PlantModelError& e, Model<double>& model) {
  for (int j = 0; j < kDof; ++j) {
    model.mass_kg[j] *= e.link_mass_scale[j];
    model.inertia_com_kgm2[j] *= e.link_mass_scale[j];
  }
  if (e.payload_kg > 0.0) {
    const int j = kDof - 1;
    const double m1 = model.mass_kg[j], m2 = e.payload_kg, m = m1 + m2;
    const Vec3<double> c1 = model.com_m[j], c2 = e.payload_com_m;
    const Vec3<double> c = (m1 * c1 + m2 * c2) / m;
    auto shift = [](double mass, const Vec3<double>& r) {
      return Mat3<double>(mass * (r.squaredNorm() * Mat3<double>::Identity() - r * r.transpose()));
    };
    model.inertia_com_kgm2[j] = model.inertia_com_kgm2[j] + shift(m1, c1 - c) + shift(m2, c2 - c);
    model.mass_kg[j] = m;
    model.com_m[j] = c;
  }
}

}  // namespace

PlantMeter::PlantMeter(const control::ControllerConfig& cfg, const sim::faults::PlantModelError& e)
    : model_(makeLwr4Model<double>()), cfg_(cfg) {
  applyModelError(e, model_);
}

// The EE capsule of link_7 (the controller's, obstacle_geometry.hpp) -> closest points ->
// J_C, m_eq at C with the plant's inertia (control::contactPointTerms, eq. 2, 3) -> v, S
// (eq. 8) and E_lim(d) (eq. 4-7) of the true state.
PlantMeter::Out PlantMeter::eval(const sim::Vec7d& q, const sim::Vec7d& qd,
                                 const control::ObstacleGeom& obs, const Vec3<double>& obs_vel) {
  Out o;
  if (!ok(updateModel(model_, data_, q, qd))) return o;
  o.ee = data_.ee_pose.p;
  const control::BodyCapsule ee{cfg_.ee_capsule_a_m, cfg_.ee_capsule_b_m, cfg_.ee_radius_m};
  control::ClosestPoints cp;
  if (!ok(control::closestPoints(control::bodyCapsuleInBase(data_, kDof, ee), obs, last_n_, cp)))
    return o;
  last_n_ = cp.n;
  o.d = cp.d_m;
  control::ContactPointTerms terms;
  if (!ok(control::contactPointTerms(model_, data_, kDof, cp.c, cp.n, qd, terms))) return o;
  o.m_eq = terms.m_eq_kg;  // 0 when C cannot move along n
  o.v_arm = terms.J_C.dot(qd);
  o.v = o.v_arm - cp.n.dot(obs_vel);
  o.S = control::signedEnergy(o.m_eq, o.v);
  const control::EnergyLimit el = control::energyLimit(cp.d_m, cfg_.energy);
  o.applies = el.applies;
  o.E_lim = el.E_lim_J;
  o.ok = true;
  return o;
}

PlantMeter::Body PlantMeter::closestBody(const sim::ArmGeometry& g, const sim::Vec7d& qd,
                                         const control::ObstacleGeom& obs,
                                         const Vec3<double>& obs_vel) {
  Body best;
  control::ClosestPoints best_cp;
  auto consider = [&](int link, const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, double r) {
    if (link < 0 || link > kDof) return;
    const control::CapsuleGeom c =
        control::bodyCapsuleInBase(data_, link, control::BodyCapsule{p0, p1, r});
    control::ClosestPoints cp;
    if (!ok(control::closestPoints(c, obs, Vec3<double>::UnitX(), cp))) return;
    if (best.link < 0 || cp.d_m < best.d) {
      best.link = link;
      best.d = cp.d_m;
      best_cp = cp;
    }
  };
  for (const auto& c : g.capsules) consider(c.link, c.p0_m, c.p1_m, c.radius_m);
  for (const auto& sp : g.spheres) consider(sp.link, sp.center_m, sp.center_m, sp.radius_m);
  if (best.link < 0) return best;
  double v_arm = 0.0, m_eq = 0.0;
  if (best.link > 0) {  // link_0 is fixed: m_eq = 0, v_arm = 0 (see the header)
    control::ContactPointTerms terms;
    if (!ok(control::contactPointTerms(model_, data_, best.link, best_cp.c, best_cp.n, qd, terms)))
      return Body{};
    m_eq = terms.m_eq_kg;  // 0 when C cannot move along n
    v_arm = terms.J_C.dot(qd);
  }
  best.m_eq = m_eq;
  best.v = v_arm - best_cp.n.dot(obs_vel);
  best.S = control::signedEnergy(m_eq, best.v);
  return best;
}

control::ObstacleGeom trueObstacle(const sim::OdeWorld& w, int k) {
  control::ObstacleGeom g;
  const sim::ObstacleSpec& s = w.obstacle(k);
  g.p0 = w.obstaclePosition(k);
  g.p1 = g.p0;
  if (s.kind == sim::ObstacleKind::kSphere) {
    g.shape = hal::ObstacleShape::kSphere;
    g.radius_m = s.radius_m;
  } else {
    g.shape = hal::ObstacleShape::kBox;
    g.half_extents_m = s.half_extents_m;
  }
  return g;
}

}  // namespace lwr::campaign
