// The rigid-body model (firmware/include/lwr/model) on the target, against oracles
// that do not use the code under test's dynamics:
//  - FK at hand-computed configurations (link lengths summed from robot_params),
//  - Jacobian columns vs central differences of FK,
//  - g(q) vs central differences of the potential energy sum_j -m_j g^T c_j(q),
//  - M(q) vs the kinetic energy sum_j 1/2 m_j |v_cj|^2 + 1/2 w_j^T I_j w_j with the body
//    velocities obtained by differentiating FK along qd (no Jacobian, no CRBA),
//  - M symmetric positive definite (Cholesky, x^T M x > 0) and M e_i = RNEA(q, 0, e_i) - g.
// Runs as a bare-metal image on the Cortex-M7, under qemu-aarch64 and on the host.
#include <cmath>

#include "harness/target_test.hpp"
#include "lwr/model/algorithms.hpp"
#include "lwr/model/model.hpp"
#include "target_fixtures.hpp"

namespace {

using lwr::Mat3;
using lwr::Mat6x7;
using lwr::Mat7;
using lwr::Vec3;
using lwr::Vec6;
using lwr::Vec7;
namespace rp = lwr::robot_params;
constexpr double kHalfPi = 1.57079632679489661923;

// Static storage: a 64 KiB RAM target keeps large objects out of the stack.
lwr::Model<double> g_model;
lwr::Data<double> g_data;
lwr::Data<double> g_fd;  // a second workspace for finite differences

Vec3<double> flange(const Vec7<double>& q) {
  (void)lwr::forwardKinematics(g_model, g_fd, q);
  return g_fd.body_pose[lwr::kDof].p;
}

double potentialEnergy(const Vec7<double>& q) {
  (void)lwr::forwardKinematics(g_model, g_fd, q);
  double V = 0.0;
  for (int j = 0; j < lwr::kDof; ++j) {
    const lwr::Pose<double>& X = g_fd.body_pose[j + 1];
    const Vec3<double> c = X.p + X.R * g_model.com_m[j];
    V -= g_model.mass_kg[j] * g_model.gravity_m_s2.dot(c);
  }
  return V;
}

// Kinetic energy from FK differences along qd (h in seconds of motion).
double kineticEnergyByDifferences(const Vec7<double>& q, const Vec7<double>& qd) {
  const double h = 1e-6;
  lwr::Pose<double> plus[lwr::kNumBodies], minus[lwr::kNumBodies];
  (void)lwr::forwardKinematics(g_model, g_fd, Vec7<double>(q + h * qd));
  for (int k = 0; k < lwr::kNumBodies; ++k) plus[k] = g_fd.body_pose[k];
  (void)lwr::forwardKinematics(g_model, g_fd, Vec7<double>(q - h * qd));
  for (int k = 0; k < lwr::kNumBodies; ++k) minus[k] = g_fd.body_pose[k];
  (void)lwr::forwardKinematics(g_model, g_fd, q);
  double T = 0.0;
  for (int j = 0; j < lwr::kDof; ++j) {
    const lwr::Pose<double>& X = g_fd.body_pose[j + 1];
    const Vec3<double> cp = plus[j + 1].p + plus[j + 1].R * g_model.com_m[j];
    const Vec3<double> cm = minus[j + 1].p + minus[j + 1].R * g_model.com_m[j];
    const Vec3<double> v = (cp - cm) / (2.0 * h);
    const Mat3<double> A = plus[j + 1].R * minus[j + 1].R.transpose();  // ~ I + 2h [w]x
    const Vec3<double> w(A(2, 1) - A(1, 2), A(0, 2) - A(2, 0), A(1, 0) - A(0, 1));
    const Vec3<double> omega = w / (4.0 * h);
    const Mat3<double> I_world = X.R * g_model.inertia_com_kgm2[j] * X.R.transpose();
    T += 0.5 * g_model.mass_kg[j] * v.squaredNorm() + 0.5 * omega.dot(I_world * omega);
  }
  return T;
}

}  // namespace

int main() {
  g_model = lwr::makeLwr4Model<double>();

  // ---- FK at hand-computed configurations ----
  double height = 0.0;  // all joint origins are along +z of the previous frame at q = 0
  for (int j = 0; j < rp::kNumJoints; ++j) height += rp::joints[j].origin_xyz_m[2];
  LWR_TT_NEAR(height, 0.102 + 0.2085 + 0.1915 + 0.2085 + 0.1915 + 0.1985 + 0.078, 1e-12);
  Vec7<double> q = Vec7<double>::Zero();
  LWR_TT_CHECK(lwr::ok(lwr::forwardKinematics(g_model, g_data, q)));
  LWR_TT_NEAR(g_data.body_pose[7].p.x(), 0.0, 1e-12);
  LWR_TT_NEAR(g_data.body_pose[7].p.y(), 0.0, 1e-12);
  LWR_TT_NEAR(g_data.body_pose[7].p.z(), height, 1e-12);
  LWR_TT_NEAR((g_data.body_pose[7].R - Mat3<double>::Identity()).norm(), 0.0, 1e-12);
  // Joint 2 (index 1, axis -y) at +90 deg folds the arm above the shoulder (z = 0.3105)
  // onto -x; joint 1 at +90 deg (axis +z) then turns it onto -y.
  const double shoulder = rp::joints[0].origin_xyz_m[2] + rp::joints[1].origin_xyz_m[2];
  const double upper = height - shoulder;
  q(1) = kHalfPi;
  LWR_TT_CHECK(lwr::ok(lwr::forwardKinematics(g_model, g_data, q)));
  LWR_TT_NEAR(g_data.body_pose[7].p.x(), -upper, 1e-12);
  LWR_TT_NEAR(g_data.body_pose[7].p.y(), 0.0, 1e-12);
  LWR_TT_NEAR(g_data.body_pose[7].p.z(), shoulder, 1e-12);
  q(0) = kHalfPi;
  LWR_TT_CHECK(lwr::ok(lwr::forwardKinematics(g_model, g_data, q)));
  LWR_TT_NEAR(g_data.body_pose[7].p.x(), 0.0, 1e-12);
  LWR_TT_NEAR(g_data.body_pose[7].p.y(), -upper, 1e-12);
  LWR_TT_NEAR(g_data.body_pose[7].p.z(), shoulder, 1e-12);
  // Elbow (joint 4, index 3, axis +y) at +90 deg: the forearm points along +x.
  q.setZero();
  q(3) = kHalfPi;
  const double elbow = shoulder + rp::joints[2].origin_xyz_m[2] + rp::joints[3].origin_xyz_m[2];
  LWR_TT_CHECK(lwr::ok(lwr::forwardKinematics(g_model, g_data, q)));
  LWR_TT_NEAR(g_data.body_pose[7].p.x(), height - elbow, 1e-12);
  LWR_TT_NEAR(g_data.body_pose[7].p.z(), elbow, 1e-12);

  // ---- random states: Jacobian, gravity, mass matrix ----
  lwr::targets::Rng rng(20261213);
  double worst_J = 0.0, worst_g = 0.0, worst_T = 0.0, worst_rnea = 0.0, worst_sym = 0.0,
         worst_llt = 0.0, min_quad = 1e300;
  int cholesky_ok = 0;
  constexpr int kStates = 20;
  for (int s = 0; s < kStates; ++s) {
    q = lwr::targets::randomPosture(rng);
    const Vec7<double> qd = lwr::targets::randomVelocity(rng);
    const lwr::Status st = lwr::updateModel(g_model, g_data, q, qd);
    LWR_TT_CHECK(lwr::ok(st));
    cholesky_ok += g_data.cholesky_ok ? 1 : 0;

    // Jacobian of the flange origin vs FK differences.
    Mat6x7<double> J;
    LWR_TT_CHECK(lwr::ok(lwr::pointJacobian(g_model, g_data, 7, Vec3<double>::Zero(), J)));
    for (int i = 0; i < lwr::kDof; ++i) {
      const double h = 1e-6;
      Vec7<double> qp = q, qm = q;
      qp(i) += h;
      qm(i) -= h;
      const Vec3<double> col = (flange(qp) - flange(qm)) / (2.0 * h);
      const double e = (col - J.block<3, 1>(0, i)).norm();
      worst_J = e > worst_J ? e : worst_J;
    }

    // Gravity vs the gradient of the potential energy.
    (void)lwr::updateModel(g_model, g_data, q, qd);
    for (int i = 0; i < lwr::kDof; ++i) {
      const double h = 1e-6;
      Vec7<double> qp = q, qm = q;
      qp(i) += h;
      qm(i) -= h;
      const double dV = (potentialEnergy(qp) - potentialEnergy(qm)) / (2.0 * h);
      const double e = std::fabs(dV - g_data.g(i));
      worst_g = e > worst_g ? e : worst_g;
    }

    // Kinetic energy 1/2 qd^T M qd vs the bodies' kinetic energy from FK differences.
    (void)lwr::updateModel(g_model, g_data, q, qd);
    const Mat7<double> M = g_data.M;
    const double T_model = 0.5 * qd.dot(M * qd);
    const double T_fd = kineticEnergyByDifferences(q, qd);
    const double eT = std::fabs(T_model - T_fd) / (T_fd > 1e-3 ? T_fd : 1e-3);
    worst_T = eT > worst_T ? eT : worst_T;

    // Symmetric, L L^T = M, positive definite on random directions.
    worst_sym = (M - M.transpose()).norm() > worst_sym ? (M - M.transpose()).norm() : worst_sym;
    const double llt = (g_data.L * g_data.L.transpose() - M).norm() / M.norm();
    worst_llt = llt > worst_llt ? llt : worst_llt;
    for (int r = 0; r < 5; ++r) {
      const Vec7<double> x = lwr::targets::randomVelocity(rng);
      const double quad = x.dot(M * x) / x.squaredNorm();
      min_quad = quad < min_quad ? quad : min_quad;
    }

    // CRBA column i == RNEA(q, 0, e_i) - RNEA(q, 0, 0).
    Vec7<double> tau0, taui;
    LWR_TT_CHECK(
        lwr::ok(lwr::rnea(g_model, g_data, q, Vec7<double>::Zero(), Vec7<double>::Zero(), tau0)));
    for (int i = 0; i < lwr::kDof; ++i) {
      LWR_TT_CHECK(lwr::ok(
          lwr::rnea(g_model, g_data, q, Vec7<double>::Zero(), Vec7<double>::Unit(i), taui)));
      const double e = (taui - tau0 - M.col(i)).norm();
      worst_rnea = e > worst_rnea ? e : worst_rnea;
    }
  }
  lwr::tt::metric("model_jacobian_fd_error", worst_J);
  lwr::tt::metric("model_gravity_fd_error_Nm", worst_g);
  lwr::tt::metric("model_kinetic_energy_rel_error", worst_T);
  lwr::tt::metric("model_min_rayleigh_kgm2", min_quad);
  LWR_TT_CHECK(cholesky_ok == kStates);
  LWR_TT_CHECK(worst_J < 1e-7);
  LWR_TT_CHECK(worst_g < 1e-6);
  LWR_TT_CHECK(worst_T < 1e-6);
  LWR_TT_CHECK(worst_sym < 1e-12);
  LWR_TT_CHECK(worst_llt < 1e-13);
  LWR_TT_CHECK(min_quad > 0.0);
  LWR_TT_CHECK(worst_rnea < 1e-10);

  // Fail-safe on non-finite input: the model reports it and leaves Data untouched.
  const Mat7<double> M_before = g_data.M;
  Vec7<double> bad = q;
  bad(3) = std::nan("");
  LWR_TT_CHECK(lwr::updateModel(g_model, g_data, bad, Vec7<double>::Zero()) ==
               lwr::Status::kNonFiniteInput);
  LWR_TT_CHECK((g_data.M - M_before).norm() == 0.0);

  return lwr::tt::finish("model_on_target");
}
