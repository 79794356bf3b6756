#include "hybrid/box_qp.h"

#include <gtest/gtest.h>

#include <limits>
#include <random>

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

}  // namespace
}  // namespace multiphase
