// Unit tests of the factorisation module (lwr/qp/factorization.hpp) and of the firmware's
// one Cholesky (lwr/linalg/cholesky.hpp): the Givens updates of the working-set factor
// against a factorisation from scratch, and the invariants J^T H J = I, J^T N_W = [R; 0].
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <random>

#include "lwr/linalg/cholesky.hpp"
#include "lwr/qp/factorization.hpp"

namespace {

constexpr int kN = 7;
using Mat = Eigen::Matrix<double, kN, kN>;
using Vec = Eigen::Matrix<double, kN, 1>;
using lwr::qp::FactorState;
namespace d = lwr::qp::detail;

Mat randomSpd(std::mt19937& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  Mat B;
  for (int i = 0; i < kN; ++i)
    for (int j = 0; j < kN; ++j) B(i, j) = g(rng);
  return B * B.transpose() + 0.1 * Mat::Identity();
}

Vec randomVec(std::mt19937& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  Vec v;
  for (int i = 0; i < kN; ++i) v(i) = g(rng);
  return v;
}

// Adds normals to an empty factor in order (the way the solver does).
void addAll(FactorState<kN>& f, const Vec* normals, int count) {
  for (int k = 0; k < count; ++k) {
    Vec dvec = f.J.transpose() * normals[k];
    d::addColumn<kN>(f, dvec, k);
  }
}

// J^T H J = I and J^T n_k = R(:, k) with zeros below row k, for the first `size` columns.
void expectFactorOf(const FactorState<kN>& f, const Mat& H, const Vec* normals, int size) {
  EXPECT_LE((f.J.transpose() * H * f.J - Mat::Identity()).cwiseAbs().maxCoeff(), 1e-10);
  for (int k = 0; k < size; ++k) {
    const Vec t = f.J.transpose() * normals[k];
    for (int i = 0; i < kN; ++i) {
      const double expected = i <= k ? f.R(i, k) : 0.0;
      EXPECT_NEAR(t(i), expected, 1e-10) << "column " << k << " row " << i;
    }
  }
  for (int k = size; k < kN; ++k) EXPECT_EQ(f.R.col(k).cwiseAbs().maxCoeff(), 0.0);
}

TEST(Cholesky, FactorReproducesMatrixAndEigen) {
  std::mt19937 rng(1);
  for (int t = 0; t < 50; ++t) {
    const Mat A = randomSpd(rng);
    Mat L;
    ASSERT_TRUE((lwr::choleskyLower<double, kN>(A, 0.0, L)));
    EXPECT_LE((L * L.transpose() - A).cwiseAbs().maxCoeff(), 1e-12 * A.cwiseAbs().maxCoeff());
    const Mat L_eigen = Eigen::LLT<Mat>(A).matrixL();
    EXPECT_LE((L - L_eigen).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_EQ(L.triangularView<Eigen::StrictlyUpper>().toDenseMatrix().cwiseAbs().maxCoeff(), 0.0);
  }
}

TEST(Cholesky, RejectsIndefiniteAndNonFiniteLeavingLUnchanged) {
  Mat A = Mat::Identity();
  A(3, 3) = -1.0;
  Mat L = Mat::Constant(7.0);
  EXPECT_FALSE((lwr::choleskyLower<double, kN>(A, 0.0, L)));
  EXPECT_EQ(L, Mat::Constant(7.0));
  A = Mat::Identity();
  A(5, 2) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE((lwr::choleskyLower<double, kN>(A, 0.0, L)));
  EXPECT_EQ(L, Mat::Constant(7.0));
  // The relative pivot floor of the QP solver: a pivot 1e-16 of the largest is singular.
  A = Mat::Identity();
  A(6, 6) = 1e-16;
  FactorState<kN> f;
  EXPECT_FALSE(d::factorHessian<kN>(A, f));
  A(6, 6) = 1e-12;
  EXPECT_TRUE(d::factorHessian<kN>(A, f));
}

TEST(Cholesky, ForwardSubstitutionSolvesLowerSystem) {
  std::mt19937 rng(2);
  const Mat A = randomSpd(rng);
  Mat L;
  ASSERT_TRUE((lwr::choleskyLower<double, kN>(A, 0.0, L)));
  Eigen::Matrix<double, kN, 3> B;
  for (int c = 0; c < 3; ++c) B.col(c) = randomVec(rng);
  Eigen::Matrix<double, kN, 3> X = B;
  lwr::solveLowerInPlace(L, X);
  EXPECT_LE((L * X - B).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(Factorization, EmptyFactorIsInverseTransposeOfL) {
  std::mt19937 rng(3);
  const Mat H = randomSpd(rng);
  FactorState<kN> f;
  ASSERT_TRUE(d::factorHessian<kN>(H, f));
  d::resetWorkingSetFactor<kN>(f);
  EXPECT_LE((f.J - f.L.inverse().transpose()).cwiseAbs().maxCoeff(), 1e-10);
  expectFactorOf(f, H, nullptr, 0);
}

TEST(Factorization, AddKeepsInvariants) {
  std::mt19937 rng(4);
  for (int t = 0; t < 20; ++t) {
    const Mat H = randomSpd(rng);
    Vec normals[kN];
    for (auto& n : normals) n = randomVec(rng);
    FactorState<kN> f;
    ASSERT_TRUE(d::factorHessian<kN>(H, f));
    d::resetWorkingSetFactor<kN>(f);
    for (int k = 0; k < kN; ++k) {
      Vec dvec = f.J.transpose() * normals[k];
      d::addColumn<kN>(f, dvec, k);
      expectFactorOf(f, H, normals, k + 1);
    }
  }
}

// Dropping column l by Givens rotations gives the factor that adding the remaining
// normals to a fresh factor gives (QR with positive diagonal is unique).
TEST(Factorization, DropMatchesRefactorisation) {
  std::mt19937 rng(5);
  for (int t = 0; t < 20; ++t) {
    const Mat H = randomSpd(rng);
    Vec normals[kN];
    for (auto& n : normals) n = randomVec(rng);
    const int size = 5;
    for (int l = 0; l < size; ++l) {
      FactorState<kN> upd;
      ASSERT_TRUE(d::factorHessian<kN>(H, upd));
      d::resetWorkingSetFactor<kN>(upd);
      addAll(upd, normals, size);
      d::dropColumn<kN>(upd, size, l);
      Vec remaining[kN];
      int r = 0;
      for (int k = 0; k < size; ++k) {
        if (k != l) remaining[r++] = normals[k];
      }
      expectFactorOf(upd, H, remaining, size - 1);
      FactorState<kN> fresh;
      ASSERT_TRUE(d::factorHessian<kN>(H, fresh));
      d::resetWorkingSetFactor<kN>(fresh);
      addAll(fresh, remaining, size - 1);
      EXPECT_LE((upd.R - fresh.R).cwiseAbs().maxCoeff(), 1e-9) << "drop " << l;
      // The range of the free columns J2 is the same (the null space of N_W^T J).
      const auto J2u = upd.J.rightCols(kN - size + 1);
      const auto J2f = fresh.J.rightCols(kN - size + 1);
      EXPECT_LE((J2u * J2u.transpose() - J2f * J2f.transpose()).cwiseAbs().maxCoeff(), 1e-9);
    }
  }
}

TEST(Factorization, SolveUpperAndDependencyTest) {
  std::mt19937 rng(6);
  const Mat H = randomSpd(rng);
  Vec normals[3];
  for (auto& n : normals) n = randomVec(rng);
  FactorState<kN> f;
  ASSERT_TRUE(d::factorHessian<kN>(H, f));
  d::resetWorkingSetFactor<kN>(f);
  addAll(f, normals, 3);
  const Vec rhs = randomVec(rng);
  Vec r;
  d::solveUpper<kN>(f, 3, rhs, r);
  const Eigen::Vector3d back = f.R.topLeftCorner<3, 3>() * r.head<3>();
  EXPECT_LE((back - rhs.head<3>()).cwiseAbs().maxCoeff(), 1e-10);
  EXPECT_EQ(r.tail<kN - 3>().cwiseAbs().maxCoeff(), 0.0);
  double tail2 = 0.0;
  const Vec dep = f.J.transpose() * (2.0 * normals[0] - normals[2]);
  EXPECT_FALSE(d::independentOfWorkingSet<kN>(dep, 3, 1e-11, tail2));
  const Vec indep = f.J.transpose() * randomVec(rng);
  EXPECT_TRUE(d::independentOfWorkingSet<kN>(indep, 3, 1e-11, tail2));
}

}  // namespace
