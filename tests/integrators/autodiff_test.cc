// The automatic-differentiation wrappers take views as inputs and write into preallocated
// outputs: no copy of the inputs, no heap allocation (counted by a replaced operator new).
#include "integrators/autodiff.h"

#include <gtest/gtest.h>

#include <array>
#include <cstdlib>

#include "models/test_models.h"
#include "tests/counting_allocator.h"

namespace multiphase {
namespace {

struct Residual {  // a cost coupling x and u, nonlinear in both
  template <typename T>
  void operator()(const T* x, const T* u, T* r) const {
    using std::sin;
    r[0] = sin(x[0]) * u[1];
    r[1] = x[7] * x[7] + u[0];
  }
};
using Cost = WeightedResidualCost<Residual, 8, 2, 2>;

TEST(AutoDiffDynamics, ViewsOfSolverMemoryGiveTheSameResultsAsVectors) {
  const CoupledPendula dynamics(CoupledPendulaModel{});
  // x and u inside one buffer, as a solver would hold them: passed as views, not copies.
  std::array<double, 10> buffer;
  for (int i = 0; i < 10; ++i) buffer[i] = 0.1 * i - 0.3;
  const Eigen::Map<const Vector> memory(buffer.data(), 10);
  const Vector x = memory.head(8), u = memory.tail(2);
  Vector f, f_view;
  Matrix fx, fu, fx_view, fu_view;
  dynamics.Evaluate(x, u, &f, &fx, &fu);
  dynamics.Evaluate(memory.head(8), memory.tail(2), &f_view, &fx_view, &fu_view);
  EXPECT_EQ(f, f_view);
  EXPECT_EQ(fx, fx_view);
  EXPECT_EQ(fu, fu_view);
  Vector plain;
  dynamics.Evaluate(memory.head(8), memory.tail(2), &plain, nullptr, nullptr);
  EXPECT_EQ(plain, f);
}

TEST(AutoDiffDynamics, AllocatesNothingWithPreallocatedOutputs) {
  const CoupledPendula dynamics(CoupledPendulaModel{});
  const Vector x = Vector::LinSpaced(8, -0.4, 0.4), u = Eigen::Vector2d(0.3, -0.2);
  Vector f(8);
  Matrix fx(8, 8), fu(8, 2);
  const long before = g_allocations.load();
  dynamics.Evaluate(x, u, &f, &fx, &fu);
  dynamics.Evaluate(x, u, &f, nullptr, &fu);
  dynamics.Evaluate(x, u, &f, nullptr, nullptr);
  EXPECT_EQ(g_allocations.load() - before, 0);
}

TEST(AutoDiffDynamics, SizesOutputsThatArriveEmpty) {
  const CoupledPendula dynamics(CoupledPendulaModel{});
  const Vector x = Vector::LinSpaced(8, -0.4, 0.4), u = Eigen::Vector2d(0.3, -0.2);
  Vector f;
  Matrix fx, fu;
  dynamics.Evaluate(x, u, &f, &fx, &fu);
  EXPECT_EQ(f.size(), 8);
  EXPECT_EQ(fx.rows(), 8);
  EXPECT_EQ(fx.cols(), 8);
  EXPECT_EQ(fu.rows(), 8);
  EXPECT_EQ(fu.cols(), 2);
}

TEST(WeightedResidualCost, AllocatesNothingWithPreallocatedOutputsAndAcceptsViews) {
  const Cost cost({}, Eigen::Vector2d(1.0, 3.0));
  std::array<double, 10> buffer;
  for (int i = 0; i < 10; ++i) buffer[i] = 0.2 * i - 0.5;
  const Eigen::Map<const Vector> memory(buffer.data(), 10);
  double l = 0.0, l_plain = 0.0;
  Vector lx(8), lu(2);
  Matrix lxx(8, 8), lux(2, 8), luu(2, 2);
  const long before = g_allocations.load();
  cost.Evaluate(memory.head(8), memory.tail(2), &l, &lx, &lu, &lxx, &lux, &luu);
  cost.Evaluate(memory.head(8), memory.tail(2), &l_plain, nullptr, nullptr, nullptr, nullptr,
                nullptr);
  EXPECT_EQ(g_allocations.load() - before, 0);
  EXPECT_EQ(l, l_plain);
  // The same numbers as from copies of the inputs.
  const Vector x = memory.head(8), u = memory.tail(2);
  double l_copy = 0.0;
  Vector lx_copy, lu_copy;
  cost.Evaluate(x, u, &l_copy, &lx_copy, &lu_copy, nullptr, nullptr, nullptr);
  EXPECT_EQ(l, l_copy);
  EXPECT_EQ(lx, lx_copy);
  EXPECT_EQ(lu, lu_copy);
}

// The tangents along p = n + m + 1 directions are the Jacobians times the directions (to
// rounding: the Jets sum the chain rule in another order), and f and l are Evaluate's to the bit.
TEST(AutoDiff, TangentsAreTheJacobiansTimesTheDirections) {
  const CoupledPendula dynamics(CoupledPendulaModel{});
  const Cost cost({}, Eigen::Vector2d(1.0, 3.0));
  const Vector x = Vector::LinSpaced(8, -0.4, 0.7), u = Eigen::Vector2d(0.3, -0.2);
  std::srand(5);
  using Directions = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  const Directions x_dot = Directions::Random(8, 11), u_dot = Directions::Random(2, 11);
  Vector f, f_plain, lx, lu;
  Matrix fx, fu;
  Directions f_dot(8, 11);
  ASSERT_TRUE(dynamics.EvaluateTangents(x, u, 11, x_dot.data(), u_dot.data(), &f, f_dot.data()));
  dynamics.Evaluate(x, u, &f_plain, &fx, &fu);
  EXPECT_EQ(f, f_plain);
  const Matrix expected = fx * x_dot + fu * u_dot;
  EXPECT_LE((f_dot - expected).cwiseAbs().maxCoeff(), 1e-14 * expected.cwiseAbs().maxCoeff());
  double l = 0.0, l_plain = 0.0;
  Vector l_dot(11);
  Directions l_ddot(11, 11);
  ASSERT_TRUE(
      cost.EvaluateTangents(x, u, 11, x_dot.data(), u_dot.data(), &l, l_dot.data(), l_ddot.data()));
  Matrix lxx, lux, luu;
  cost.Evaluate(x, u, &l_plain, &lx, &lu, &lxx, &lux, &luu);
  EXPECT_EQ(l, l_plain);
  const Vector expected_l = x_dot.transpose() * lx + u_dot.transpose() * lu;
  EXPECT_LE((l_dot - expected_l).cwiseAbs().maxCoeff(), 1e-14 * expected_l.cwiseAbs().maxCoeff());
  // The Hessian along the directions is Evaluate's (Gauss-Newton) Hessian projected on them.
  Directions D(10, 11);
  D << x_dot, u_dot;
  Matrix H(10, 10);
  H << lxx, lux.transpose(), lux, luu;
  const Matrix expected_ll = D.transpose() * H * D;
  EXPECT_LE((l_ddot - expected_ll).cwiseAbs().maxCoeff(),
            1e-13 * expected_ll.cwiseAbs().maxCoeff());
  // Without l_ddot, the same l and l_dot.
  Vector l_dot_only(11);
  ASSERT_TRUE(
      cost.EvaluateTangents(x, u, 11, x_dot.data(), u_dot.data(), &l, l_dot_only.data(), nullptr));
  EXPECT_EQ(l_dot_only, l_dot);
  // Other numbers of directions are left to the Jacobians.
  EXPECT_FALSE(dynamics.EvaluateTangents(x, u, 10, x_dot.data(), u_dot.data(), &f, f_dot.data()));
  EXPECT_FALSE(
      cost.EvaluateTangents(x, u, 10, x_dot.data(), u_dot.data(), &l, l_dot.data(), nullptr));
}

}  // namespace
}  // namespace multiphase
