// Independent checks of a solver answer (tests/qp): KKT conditions of the conic problem
// and validity of a Farkas certificate, computed from the problem data only.
#pragma once

#include <algorithm>
#include <cmath>

#include "lwr/qp/problem.hpp"

namespace lwr::qp::check {

struct Kkt {
  double primal = 0.0;           // max scaled constraint violation
  double dual = 0.0;             // max wrong-sign multiplier (and ||z|| - y for cones)
  double complementarity = 0.0;  // max |multiplier * slack| / max(1, |objective|)
  double stationarity = 0.0;     // ||H x + f - y_b - A^T y_r - sum(y c - F^T z)||_inf / scale
};

template <int N, int M, int NC, int CD>
Kkt kkt(const Problem<N, M, NC, CD>& p, const Solution<N, M, NC, CD>& s) {
  Kkt k;
  const auto& x = s.x;
  const double obj_scale = std::max(1.0, std::fabs(s.objective));
  Eigen::Matrix<double, N, 1> res = p.H * x + p.f - s.y_bounds - p.A.transpose() * s.y_rows;
  double scale = 1.0 + (p.H * x).cwiseAbs().maxCoeff() + p.f.cwiseAbs().maxCoeff();
  for (int j = 0; j < N; ++j) {
    const double y = s.y_bounds(j);
    k.primal = std::max({k.primal, p.lb(j) - x(j), x(j) - p.ub(j)});
    if (y > 0) {
      if (!std::isfinite(p.lb(j)))
        k.dual = std::max(k.dual, y);
      else
        k.complementarity = std::max(k.complementarity, y * std::fabs(x(j) - p.lb(j)) / obj_scale);
    } else if (y < 0) {
      if (!std::isfinite(p.ub(j)))
        k.dual = std::max(k.dual, -y);
      else
        k.complementarity = std::max(k.complementarity, -y * std::fabs(p.ub(j) - x(j)) / obj_scale);
    }
    scale = std::max(scale, std::fabs(y));
  }
  const Eigen::Matrix<double, M, 1> ax = p.A * x;
  for (int r = 0; r < M; ++r) {
    const double nr = p.A.row(r).norm();
    const double y = s.y_rows(r);
    if (nr > 0) k.primal = std::max({k.primal, (p.lbA(r) - ax(r)) / nr, (ax(r) - p.ubA(r)) / nr});
    if (y > 0) {
      if (!std::isfinite(p.lbA(r)))
        k.dual = std::max(k.dual, y);
      else
        k.complementarity =
            std::max(k.complementarity, y * std::fabs(ax(r) - p.lbA(r)) / obj_scale);
    } else if (y < 0) {
      if (!std::isfinite(p.ubA(r)))
        k.dual = std::max(k.dual, -y);
      else
        k.complementarity =
            std::max(k.complementarity, -y * std::fabs(p.ubA(r) - ax(r)) / obj_scale);
    }
    scale = std::max(scale, std::fabs(y) * nr);
  }
  for (int i = 0; i < NC; ++i) {
    const auto& c = p.cones[i];
    if (!c.enabled) {
      k.dual = std::max({k.dual, std::fabs(s.y_cones[i]), s.z_cones[i].cwiseAbs().maxCoeff()});
      continue;
    }
    const Eigen::Matrix<double, CD, 1> w = c.F * x + c.g;
    const double nw = w.norm();
    const double t = c.c.dot(x) + c.d;
    double gn = 1.0;
    if (nw > 0) {
      const double g2 = (c.c - c.F.transpose() * (w / nw)).norm();
      if (g2 > 1e-12) gn = g2;
    }
    k.primal = std::max(k.primal, (nw - t) / gn);
    k.dual = std::max({k.dual, -s.y_cones[i], s.z_cones[i].norm() - s.y_cones[i] * (1 + 1e-12)});
    // complementarity of the cone pair (t, w) and (y, z): y t - z^T w = 0 at an optimum (dual pair
    // (y, -z))
    k.complementarity =
        std::max(k.complementarity, std::fabs(s.y_cones[i] * t - s.z_cones[i].dot(w)) / obj_scale);
    res -= s.y_cones[i] * c.c - c.F.transpose() * s.z_cones[i];
    scale = std::max(
        scale, std::fabs(s.y_cones[i]) * (c.c.cwiseAbs().maxCoeff() + c.F.cwiseAbs().maxCoeff()));
  }
  k.stationarity = res.cwiseAbs().maxCoeff() / scale;
  return k;
}

// Farkas certificate (solver.hpp, kInfeasible): returns the stationarity residual
// (relative) and writes the "b-side" sum (must be > 0).
template <int N, int M, int NC, int CD>
double farkas(const Problem<N, M, NC, CD>& p, const Solution<N, M, NC, CD>& s, double& bsum,
              double& cone_dual_violation) {
  Eigen::Matrix<double, N, 1> res = s.y_bounds + p.A.transpose() * s.y_rows;
  double scale = s.y_bounds.cwiseAbs().maxCoeff();
  bsum = 0.0;
  cone_dual_violation = 0.0;
  for (int j = 0; j < N; ++j) {
    const double y = s.y_bounds(j);
    if (y > 0) bsum += y * p.lb(j);
    if (y < 0) bsum += y * p.ub(j);
  }
  for (int r = 0; r < M; ++r) {
    const double y = s.y_rows(r);
    if (y > 0) bsum += y * p.lbA(r);
    if (y < 0) bsum += y * p.ubA(r);
    scale = std::max(scale, std::fabs(y) * p.A.row(r).cwiseAbs().maxCoeff());
  }
  for (int i = 0; i < NC; ++i) {
    const auto& c = p.cones[i];
    if (!c.enabled) continue;
    res += s.y_cones[i] * c.c - c.F.transpose() * s.z_cones[i];
    bsum += s.z_cones[i].dot(c.g) - s.y_cones[i] * c.d;
    cone_dual_violation =
        std::max(cone_dual_violation, s.z_cones[i].norm() - s.y_cones[i] * (1 + 1e-12));
    scale = std::max(
        scale, std::fabs(s.y_cones[i]) * (c.c.cwiseAbs().maxCoeff() + c.F.cwiseAbs().maxCoeff()));
  }
  return res.cwiseAbs().maxCoeff() / std::max(scale, 1e-300);
}

}  // namespace lwr::qp::check
