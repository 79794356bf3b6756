// The automatic-differentiation wrappers take views as inputs and write into preallocated
// outputs: no copy of the inputs, no heap allocation (counted by a replaced operator new).
#include "integrators/autodiff.h"

#include <gtest/gtest.h>

#include <array>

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

}  // namespace
}  // namespace multiphase
