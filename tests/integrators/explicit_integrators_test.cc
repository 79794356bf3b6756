// Euler is the paper's baseline (17): its derivatives are exactly I + h fx, h fu, f. Observed
// orders of convergence over several halvings of h: Euler 1, RK4 4 (within 0.2), for the state
// and for the running-cost quadrature.
#include "integrators/explicit_integrators.h"

#include <cmath>

#include <gtest/gtest.h>

#include "integrators/integrator_factory.h"
#include "models/linear_switching.h"
#include "models/test_models.h"
#include "tests/test_support.h"

namespace multiphase {
namespace {

using testing::LogLogSlope;
using testing::MatricesClose;

struct Effort {
  template <typename T>
  void operator()(const T*, const T* u, T* r) const {
    r[0] = u[0];
  }
};

TEST(EulerIntegrator, IsThePapersLinearization) {
  const double k = 5.0, h = 0.01;
  const LinearOscillator dynamics(LinearOscillatorModel{k});
  const WeightedResidualCost<Effort, 2, 1, 1> cost({}, Vector::Constant(1, 0.1));
  EulerIntegrator euler;
  StepResult r;
  const Vector x = Eigen::Vector2d(0.3, -1.2), u = Vector::Constant(1, 2.0);
  ASSERT_TRUE(euler.Step(dynamics, &cost, x, u, h, StepOutput::kDerivatives, &r));
  Matrix Ai(2, 2);
  Ai << 0, 1, -k, 0;
  EXPECT_TRUE(MatricesClose(r.A, Matrix::Identity(2, 2) + h * Ai, 1e-15));
  EXPECT_TRUE(MatricesClose(r.B, h * Eigen::Vector2d(0, 1), 1e-15));
  EXPECT_TRUE(MatricesClose(r.F_h, Ai * x + Eigen::Vector2d(0, 1) * u[0], 1e-15));
  EXPECT_TRUE(MatricesClose(r.x_next, x + h * (Ai * x + Eigen::Vector2d(0, 1) * u[0]), 1e-15));
  EXPECT_DOUBLE_EQ(r.cost, h * 0.1 * 4.0);
  EXPECT_DOUBLE_EQ(r.cost_u[0], h * 0.2 * 2.0);
  EXPECT_DOUBLE_EQ(r.cost_h, 0.1 * 4.0);
}

struct Trajectory {
  Vector x;
  double cost;
};

// n fixed steps over [0, T] from x0 with constant u.
Trajectory Integrate(Integrator& integrator, const Dynamics& dynamics, const RunningCost* cost,
                     const Vector& x0, const Vector& u, double T, int n) {
  Trajectory t{x0, 0.0};
  StepResult r;
  for (int k = 0; k < n; ++k) {
    EXPECT_TRUE(integrator.Step(dynamics, cost, t.x, u, T / n, StepOutput::kValue, &r));
    t.x = r.x_next;
    t.cost += r.cost;
  }
  return t;
}

struct Position {
  template <typename T>
  void operator()(const T* x, const T*, T* r) const {
    using std::sin;
    r[0] = sin(x[0]);
  }
};

struct OrderCase {
  std::string integrator;
  double order;
};

class ConvergenceOrder : public ::testing::TestWithParam<OrderCase> {};

TEST_P(ConvergenceOrder, StateOnTheExactOscillatorFlow) {
  const double k = 2.0, T = 1.0;
  const LinearOscillator dynamics(LinearOscillatorModel{k});
  const Vector x0 = Eigen::Vector2d(1.0, 0.5), u = Vector::Constant(1, 0.3);
  const Vector exact = LinearOscillatorFlow(k, x0, u[0], T);
  auto integrator = MakeIntegrator(GetParam().integrator);
  std::vector<double> steps, errors;
  for (int n = 16; n <= 256; n *= 2) {
    steps.push_back(T / n);
    errors.push_back((Integrate(*integrator, dynamics, nullptr, x0, u, T, n).x - exact).norm());
  }
  EXPECT_NEAR(LogLogSlope(steps, errors), GetParam().order, 0.2);
}

TEST_P(ConvergenceOrder, StateAndCostOnANonlinearPendulum) {
  const double T = 1.0;
  const DampedPendulum dynamics(DampedPendulumModel{});
  const WeightedResidualCost<Position, 2, 1, 1> cost({}, Vector::Ones(1));
  const Vector x0 = Eigen::Vector2d(1.2, 0.0), u = Vector::Constant(1, 0.5);
  IntegratorOptions tight;
  tight.rtol = 1e-13;
  tight.atol = 1e-14;
  auto reference = MakeIntegrator("cvodes_bdf", tight);
  const Trajectory exact = Integrate(*reference, dynamics, &cost, x0, u, T, 1);
  auto integrator = MakeIntegrator(GetParam().integrator);
  std::vector<double> steps, state_errors, cost_errors;
  for (int n = 16; n <= 256; n *= 2) {
    const Trajectory t = Integrate(*integrator, dynamics, &cost, x0, u, T, n);
    steps.push_back(T / n);
    state_errors.push_back((t.x - exact.x).norm());
    cost_errors.push_back(std::abs(t.cost - exact.cost));
  }
  EXPECT_NEAR(LogLogSlope(steps, state_errors), GetParam().order, 0.2);
  EXPECT_NEAR(LogLogSlope(steps, cost_errors), GetParam().order, 0.2);
}

INSTANTIATE_TEST_SUITE_P(FixedStep, ConvergenceOrder,
                         ::testing::Values(OrderCase{"euler", 1.0}, OrderCase{"rk4", 4.0}),
                         [](const auto& info) { return info.param.integrator; });

}  // namespace
}  // namespace multiphase
