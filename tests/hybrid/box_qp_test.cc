#include "hybrid/box_qp.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <random>
#include <vector>

namespace multiphase {
namespace {

double Value(const Matrix& H, const Vector& g, const Vector& x) {
  return 0.5 * x.dot(H * x) + g.dot(x);
}

// The exact minimizer by enumerating every active set (n <= 4).
Vector BruteForce(const Matrix& H, const Vector& g, const Vector& lo, const Vector& hi) {
  const int n = static_cast<int>(g.size());
  Vector best;
  double best_value = std::numeric_limits<double>::infinity();
  int patterns = 1;
  for (int i = 0; i < n; ++i) patterns *= 3;
  for (int code = 0; code < patterns; ++code) {
    Vector x = Vector::Zero(n);
    std::vector<int> free;
    int c = code;
    for (int i = 0; i < n; ++i, c /= 3) {
      if (c % 3 == 0) free.push_back(i);
      if (c % 3 == 1) x[i] = lo[i];
      if (c % 3 == 2) x[i] = hi[i];
    }
    if (!free.empty()) {
      Matrix Hff(free.size(), free.size());
      Vector rhs(free.size());
      for (size_t a = 0; a < free.size(); ++a) {
        rhs[a] = g[free[a]];
        for (int i = 0; i < n; ++i) {
          if (std::find(free.begin(), free.end(), i) == free.end()) rhs[a] += H(free[a], i) * x[i];
        }
        for (size_t b = 0; b < free.size(); ++b) Hff(a, b) = H(free[a], free[b]);
      }
      const Vector xf = -Hff.ldlt().solve(rhs);
      for (size_t a = 0; a < free.size(); ++a) x[free[a]] = xf[a];
    }
    if ((x.array() < lo.array() - 1e-12).any() || (x.array() > hi.array() + 1e-12).any()) continue;
    if (Value(H, g, x) < best_value) {
      best_value = Value(H, g, x);
      best = x;
    }
  }
  return best;
}

TEST(BoxQp, MatchesEnumerationOfActiveSets) {
  std::mt19937 random(3);
  std::normal_distribution<double> normal;
  for (int trial = 0; trial < 200; ++trial) {
    const int n = 1 + trial % 4;
    Matrix M(n, n);
    for (int i = 0; i < n * n; ++i) M.data()[i] = normal(random);
    const Matrix H = M * M.transpose() + 0.1 * Matrix::Identity(n, n);
    Vector g(n), lo(n), hi(n);
    for (int i = 0; i < n; ++i) {
      g[i] = 3 * normal(random);
      lo[i] = -std::abs(normal(random));
      hi[i] = std::abs(normal(random));
    }
    BoxQpResult result;
    ASSERT_TRUE(SolveBoxQp(H, g, lo, hi, Vector::Zero(n), &result));
    const Vector expected = BruteForce(H, g, lo, hi);
    EXPECT_NEAR(Value(H, g, result.x), Value(H, g, expected),
                1e-10 * (1 + std::abs(Value(H, g, expected))));
    EXPECT_LT((result.x - expected).norm(), 1e-6);
    // Free components are interior or have zero gradient.
    const Vector grad = g + H * result.x;
    for (int i = 0; i < n; ++i) {
      if (result.free[i]) {
        EXPECT_NEAR(grad[i], 0.0, 1e-8);
      }
    }
  }
}

TEST(BoxQp, UnboundedIsTheNewtonStep) {
  Matrix H(2, 2);
  H << 2, 0.5, 0.5, 1;
  const Vector g = Eigen::Vector2d(1, -2);
  const double inf = std::numeric_limits<double>::infinity();
  BoxQpResult result;
  ASSERT_TRUE(SolveBoxQp(H, g, Vector::Constant(2, -inf), Vector::Constant(2, inf), Vector::Zero(2),
                         &result));
  EXPECT_LT((result.x + H.ldlt().solve(g)).norm(), 1e-12);
  EXPECT_TRUE(result.free.all());
}

TEST(BoxQp, ClampedComponentsAreNotFree) {
  const Matrix H = Matrix::Identity(2, 2);
  const Vector g = Eigen::Vector2d(-10, 0.5);  // pushes x0 up past 1, x1 down within bounds
  BoxQpResult result;
  ASSERT_TRUE(
      SolveBoxQp(H, g, Vector::Constant(2, -1), Vector::Constant(2, 1), Vector::Zero(2), &result));
  EXPECT_DOUBLE_EQ(result.x[0], 1.0);
  EXPECT_NEAR(result.x[1], -0.5, 1e-12);
  EXPECT_FALSE(result.free[0]);
  EXPECT_TRUE(result.free[1]);
}

TEST(BoxQp, ReportsAnIndefiniteHessian) {
  Matrix H(2, 2);
  H << 1, 0, 0, -1;
  BoxQpResult result;
  EXPECT_FALSE(SolveBoxQp(H, Vector::Ones(2), Vector::Constant(2, -1), Vector::Constant(2, 1),
                          Vector::Zero(2), &result));
}

// H_ff^-1 b_f by the compact restriction (the free rows and columns gathered), zero elsewhere.
Matrix CompactSolve(const Matrix& H, const FreeSet& free, const Matrix& b) {
  std::vector<int> index;
  for (int i = 0; i < free.size(); ++i)
    if (free[i]) index.push_back(i);
  const int f = static_cast<int>(index.size());
  Matrix Hff(f, f), bf(f, b.cols());
  for (int a = 0; a < f; ++a) {
    bf.row(a) = b.row(index[a]);
    for (int c = 0; c < f; ++c) Hff(a, c) = H(index[a], index[c]);
  }
  const Matrix xf = Hff.llt().solve(bf);
  Matrix x = Matrix::Zero(b.rows(), b.cols());
  for (int a = 0; a < f; ++a) x.row(index[a]) = xf.row(a);
  return x;
}

TEST(FreeSetFactor, SolvesOnTheFreeSetAsTheCompactRestriction) {
  std::mt19937 random(5);
  std::normal_distribution<double> normal;
  for (int trial = 0; trial < 300; ++trial) {
    const int n = 1 + trial % 6;
    Matrix M(n, n), b(n, 3);
    for (int i = 0; i < n * n; ++i) M.data()[i] = normal(random);
    for (int i = 0; i < 3 * n; ++i) b.data()[i] = normal(random);
    const Matrix H = M * M.transpose() + 0.1 * Matrix::Identity(n, n);
    FreeSet free(n);
    for (int i = 0; i < n; ++i) free[i] = normal(random) > -0.3;
    FreeSetFactor factor;
    ASSERT_TRUE(factor.Compute(H, free));
    Matrix x;
    factor.Solve(b, &x);
    const Matrix expected = CompactSolve(H, free, b);
    for (int i = 0; i < n; ++i) {
      if (!free[i]) {
        EXPECT_TRUE(x.row(i).isZero(0.0));
      }
    }
    // The identity's exact zeros leave the free rows' arithmetic unchanged: the same bits up
    // to 4 components (one panel of Eigen's triangular matrix solve; every control size of the
    // project's models, so the periodic gains, once compact, kept their bits), rounding beyond.
    if (n <= 4) {
      EXPECT_EQ(x, expected) << "n = " << n << ", free = " << free.transpose();
    } else {
      EXPECT_LT((x - expected).norm(), 1e-12 * (1.0 + expected.norm()));
    }
    // One right-hand side (Eigen's vector solve: a division where the matrix solve multiplies
    // by the reciprocal, so equal to rounding only).
    Vector xv;
    factor.Solve(Vector(b.col(0)), &xv);
    EXPECT_LT((xv - expected.col(0)).norm(), 1e-12 * (1.0 + expected.norm()));
    for (int i = 0; i < n; ++i) {
      if (!free[i]) {
        EXPECT_EQ(xv[i], 0.0);
      }
    }
  }
}

TEST(FreeSetFactor, OnlyTheFreeBlockMustBePositiveDefinite) {
  Matrix H(2, 2);
  H << 2, 0, 0, -1;
  FreeSetFactor factor;
  EXPECT_FALSE(factor.Compute(H, FreeSet::Constant(2, true)));
  FreeSet first(2);
  first << true, false;
  ASSERT_TRUE(factor.Compute(H, first));
  Vector x, masked;
  factor.Solve(Vector(Eigen::Vector2d(4.0, 7.0)), &x);
  EXPECT_NEAR(x[0], 2.0, 1e-15);  // 4 / sqrt(2) / sqrt(2)
  EXPECT_EQ(x[1], 0.0);
  factor.Mask(Eigen::Vector2d(4.0, 7.0), &masked);
  EXPECT_EQ(masked, Eigen::Vector2d(4.0, 0.0));
  // Nothing free: nothing to factor, and every solve is zero.
  ASSERT_TRUE(factor.Compute(H, FreeSet::Constant(2, false)));
  Matrix X;
  factor.Solve(Matrix::Ones(2, 3), &X);
  EXPECT_EQ(X, Matrix::Zero(2, 3));
}

}  // namespace
}  // namespace multiphase
