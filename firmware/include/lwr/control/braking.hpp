// Damped braking, the fallback torque of every tick that cannot track (docs/controller.md
// "Safe behaviours"): tau = g - s kappa M qd with the largest s in [0, 1] such that tau is
// within the torque limits (if g alone is outside, it is clipped). With exact gravity
// compensation d/dt(1/2 qd^T M qd) = -s kappa qd^T M qd <= 0: it only removes kinetic
// energy, so it never increases S (eq. 8) towards any obstacle.
#pragma once

#include <cmath>

#include "lwr/common/types.hpp"
#include "lwr/math/finite.hpp"

namespace lwr::control {

namespace detail {

// -kappa M qd, or 0 if that is not finite.
inline Vec7<double> brakingDamping(const Mat7<double>& M, const Vec7<double>& qd,
                                   double damping_1_s) {
  Vec7<double> damp = Vec7<double>::Zero();
  if (lwr::allFinite(qd) && lwr::allFinite(M)) damp = -damping_1_s * (M * qd);
  if (!lwr::allFinite(damp)) damp.setZero();
  return damp;
}

// g (0 if not finite) clipped to the limits, plus the largest s in [0, 1] of damp that stays
// within them.
inline Vec7<double> scaledBrakingTorque(const Vec7<double>& g, const Vec7<double>& damp,
                                        const Vec7<double>& tau_max_Nm) {
  Vec7<double> gc = g;
  if (!lwr::allFinite(gc)) gc.setZero();
  gc = gc.cwiseMax(-tau_max_Nm).cwiseMin(tau_max_Nm);
  double s = 1.0;
  for (int i = 0; i < kDof; ++i) {
    const double room = damp(i) > 0.0 ? tau_max_Nm(i) - gc(i) : tau_max_Nm(i) + gc(i);
    const double mag = std::fabs(damp(i));
    if (mag > room && mag > 0.0) s = std::fmin(s, room / mag);
  }
  if (!(s >= 0.0)) s = 0.0;
  return gc + s * damp;
}

}  // namespace detail

inline Vec7<double> dampedBrakingTorque(const Vec7<double>& g, const Mat7<double>& M,
                                        const Vec7<double>& qd, const Vec7<double>& tau_max_Nm,
                                        double damping_1_s) {
  return detail::scaledBrakingTorque(g, detail::brakingDamping(M, qd, damping_1_s), tau_max_Nm);
}

// Damped braking with the whole bias b = g + C(q, qd) qd compensated when that still only
// removes energy. tau = b - s kappa M qd gives qdd = -s kappa qd: every joint's speed
// decays, none can pass its limit. With g alone the Coriolis terms stay in qdd and can
// speed one joint up while the others brake (the soak run: joint 1 at 1.12 qd_max during
// a braking after an obstacle timeout, docs/reliability.md §6). d/dt(1/2 qd^T M qd) =
// qd^T (tau - g) for any tau (skew symmetry of Mdot - 2C), so the compensated torque is
// taken only when qd^T (tau - g) <= 0; otherwise the gravity-only brake above, whose rate
// is -s kappa qd^T M qd <= 0. Either way the command removes kinetic energy.
inline Vec7<double> dampedBrakingTorque(const Vec7<double>& g, const Vec7<double>& b,
                                        const Mat7<double>& M, const Vec7<double>& qd,
                                        const Vec7<double>& tau_max_Nm, double damping_1_s) {
  const Vec7<double> damp = detail::brakingDamping(M, qd, damping_1_s);  // once for both
  if (lwr::allFinite(b) && lwr::allFinite(g) && lwr::allFinite(qd)) {
    const Vec7<double> compensated = detail::scaledBrakingTorque(b, damp, tau_max_Nm);
    const double power_W = qd.dot(compensated - g);
    if (power_W <= 0.0) return compensated;
  }
  return detail::scaledBrakingTorque(g, damp, tau_max_Nm);
}

}  // namespace lwr::control
