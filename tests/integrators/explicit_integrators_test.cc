// Euler is the paper's baseline (17): its derivatives are exactly I + h fx, h fu, f. Observed
// orders of convergence over several halvings of h: Euler 1, RK4 4 (within 0.2), for the state
// and for the running-cost quadrature.
#include "integrators/explicit_integrators.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <limits>
#include <string>

#include "hybrid/point_costs.h"
#include "integrators/integrator_factory.h"
#include "integrators/validation.h"
#include "models/linear_switching.h"
#include "models/servo_joint.h"
#include "models/test_models.h"
#include "tests/integrators/odeint_reference.h"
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

struct TensionLikeResidual {  // nonlinear in x and u
  template <typename T>
  void operator()(const T* x, const T* u, T* r) const {
    using std::cos;
    r[0] = cos(x[1] - x[0]) * (1.0 + u[1]) / (2.0 + x[2] * x[2]);
    r[1] = u[0] * x[3];
    r[2] = u[1];
  }
};

// |a - b| <= tolerance (1 + max |b|), entrywise over the whole block.
::testing::AssertionResult Close(const Matrix& a, const Matrix& b, double tolerance) {
  if (a.rows() != b.rows() || a.cols() != b.cols()) return ::testing::AssertionFailure() << "sizes";
  const double error = (a - b).cwiseAbs().maxCoeff();
  if (error <= tolerance * (1.0 + b.cwiseAbs().maxCoeff())) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "max error " << error << "\n" << a << "\nvs\n" << b;
}

// A 3-state, 1-control model: a size without a fixed-size path (Rk4Integrator's dynamic one).
struct Spinning {
  template <typename T>
  void operator()(const T* x, const T* u, T* xdot) const {
    using std::sin;
    xdot[0] = x[1] * x[2] + u[0];
    xdot[1] = -sin(x[0]) * x[2];
    xdot[2] = x[0] * x[1] / (1.0 + x[2] * x[2]);
  }
};
struct SpinningCost {
  template <typename T>
  void operator()(const T* x, const T* u, T* r) const {
    r[0] = x[0] * x[1] + u[0];
    r[1] = x[2];
  }
};

// A step's derivatives (A, B, F_h and the cost gradient) against another's, to `tolerance`.
void ExpectSameDerivatives(const StepResult& actual, const StepResult& expected, double tolerance) {
  EXPECT_TRUE(Close(actual.A, expected.A, tolerance));
  EXPECT_TRUE(Close(actual.B, expected.B, tolerance));
  EXPECT_TRUE(Close(actual.F_h, expected.F_h, tolerance));
  EXPECT_TRUE(Close(actual.cost_x, expected.cost_x, tolerance));
  EXPECT_TRUE(Close(actual.cost_u, expected.cost_u, tolerance));
  EXPECT_NEAR(actual.cost_h, expected.cost_h, tolerance * (1.0 + std::abs(expected.cost_h)));
}

class ClosedForm : public ::testing::TestWithParam<std::string> {};

TEST_P(ClosedForm, MatchesTheOdeintStepOnADynamicSize) {
  const AutoDiffDynamics<Spinning, 3, 1> dynamics(Spinning{});
  const WeightedResidualCost<SpinningCost, 3, 1, 2> cost({}, Eigen::Vector2d(0.5, 2.0));
  auto integrator = MakeIntegrator(GetParam());
  std::srand(3);
  for (int trial = 0; trial < 10; ++trial) {
    const Vector x = Vector::Random(3), u = Vector::Random(1);
    StepResult closed, reference;
    ASSERT_TRUE(integrator->Step(dynamics, &cost, x, u, 0.02, StepOutput::kDerivatives, &closed));
    testing::OdeintReferenceStep(GetParam(), dynamics, &cost, x, u, 0.02, StepOutput::kDerivatives,
                                 &reference);
    EXPECT_TRUE(Close(closed.x_next, reference.x_next, 1e-14));
    ExpectSameDerivatives(closed, reference, 1e-14);
  }
}

// The closed-form steps against the Odeint steps of the augmented sensitivity system they
// replaced: equal to 1e-14 with derivatives, and to the bit without (the state and cost
// arithmetic is the same), with and without a running cost, on a nonlinear 8-state model.
TEST_P(ClosedForm, MatchesTheOdeintStepOfTheAugmentedSystem) {
  const CoupledPendula dynamics(CoupledPendulaModel{9.81, 3.0, 0.1});
  const WeightedResidualCost<TensionLikeResidual, 8, 2, 3> residual_cost(
      {}, Eigen::Vector3d(0.5, 0.2, 0.1));
  const QuadraticRunningCost quadratic_cost(Matrix::Identity(8, 8), Vector::Constant(8, 0.1),
                                            2.0 * Matrix::Identity(2, 2), Vector::Zero(2));
  const RunningCost* costs[] = {&residual_cost, &quadratic_cost, nullptr};
  auto integrator = MakeIntegrator(GetParam());
  std::srand(7);
  for (int trial = 0; trial < 20; ++trial) {
    const Vector x = Vector::Random(8), u = 2.0 * Vector::Random(2);
    const double h = trial % 2 ? 1e-3 : 0.05;
    for (const RunningCost* cost : costs) {
      StepResult closed, reference, value;
      ASSERT_TRUE(integrator->Step(dynamics, cost, x, u, h, StepOutput::kDerivatives, &closed));
      ASSERT_TRUE(integrator->Step(dynamics, cost, x, u, h, StepOutput::kValue, &value));
      testing::OdeintReferenceStep(GetParam(), dynamics, cost, x, u, h, StepOutput::kDerivatives,
                                   &reference);
      EXPECT_TRUE(Close(closed.x_next, reference.x_next, 1e-14));
      EXPECT_TRUE(Close(closed.A, reference.A, 1e-14));
      EXPECT_TRUE(Close(closed.B, reference.B, 1e-14));
      EXPECT_TRUE(Close(closed.F_h, reference.F_h, 1e-14));
      if (cost == nullptr) {
        EXPECT_EQ(closed.cost, 0.0);
        EXPECT_TRUE(closed.cost_x.isZero(0.0) && closed.cost_u.isZero(0.0));
        EXPECT_TRUE(closed.cost_xx.isZero(0.0) && closed.cost_uu.isZero(0.0));
        continue;
      }
      EXPECT_NEAR(closed.cost, reference.cost, 1e-14 * (1.0 + std::abs(reference.cost)));
      EXPECT_TRUE(Close(closed.cost_x, reference.cost_x, 1e-14));
      EXPECT_TRUE(Close(closed.cost_u, reference.cost_u, 1e-14));
      EXPECT_NEAR(closed.cost_h, reference.cost_h, 1e-14 * (1.0 + std::abs(reference.cost_h)));
      // Euler's Hessian blocks are h times those of l at (x_k, u_k); rk4's exact model is
      // checked in tests/integrators/integrator_test.cc (CostModelIsExact...).
      if (GetParam() == "euler") {
        double l;
        Matrix lxx, lux, luu;
        cost->Evaluate(x, u, &l, nullptr, nullptr, &lxx, &lux, &luu);
        EXPECT_TRUE(Close(closed.cost_xx, h * lxx, 1e-15));
        EXPECT_TRUE(Close(closed.cost_ux, h * lux, 1e-15));
        EXPECT_TRUE(Close(closed.cost_uu, h * luu, 1e-15));
      }
      // Rollouts (values only) are those of Odeint to the bit.
      StepResult reference_value;
      testing::OdeintReferenceStep(GetParam(), dynamics, cost, x, u, h, StepOutput::kValue,
                                   &reference_value);
      EXPECT_TRUE(value.x_next == reference_value.x_next) << value.x_next.transpose();
      EXPECT_EQ(value.cost, reference_value.cost);
    }
  }
}

// A model's Jacobians only (Dynamics and RunningCost without EvaluateTangents): rk4 then takes
// the stage products h fx S_i; the same step as from the tangents, to rounding.
class JacobiansOnly : public Dynamics {
 public:
  explicit JacobiansOnly(const Dynamics& model) : model_(model) {}
  int state_size() const override { return model_.state_size(); }
  int control_size() const override { return model_.control_size(); }
  void Evaluate(const ConstVectorRef& x, const ConstVectorRef& u, Vector* f, Matrix* fx,
                Matrix* fu) const override {
    model_.Evaluate(x, u, f, fx, fu);
  }

 private:
  const Dynamics& model_;
};
class GradientsOnly : public RunningCost {
 public:
  explicit GradientsOnly(const RunningCost& cost) : cost_(cost) {}
  int state_size() const override { return cost_.state_size(); }
  int control_size() const override { return cost_.control_size(); }
  void Evaluate(const ConstVectorRef& x, const ConstVectorRef& u, double* l, Vector* lx, Vector* lu,
                Matrix* lxx, Matrix* lux, Matrix* luu) const override {
    cost_.Evaluate(x, u, l, lx, lu, lxx, lux, luu);
  }

 private:
  const RunningCost& cost_;
};

TEST(Rk4Integrator, TangentsAndJacobiansGiveTheSameStep) {
  const CoupledPendula pendula(CoupledPendulaModel{9.81, 3.0, 0.1});
  const WeightedResidualCost<TensionLikeResidual, 8, 2, 3> pendula_cost(
      {}, Eigen::Vector3d(0.5, 0.2, 0.1));
  const AutoDiffDynamics<Spinning, 3, 1> spinning(Spinning{});  // the dynamic-size path
  const WeightedResidualCost<SpinningCost, 3, 1, 2> spinning_cost({}, Eigen::Vector2d(0.5, 2.0));
  const std::pair<const Dynamics*, const RunningCost*> cases[] = {{&pendula, &pendula_cost},
                                                                  {&spinning, &spinning_cost}};
  auto integrator = MakeIntegrator("rk4");
  std::srand(11);
  for (const auto& [dynamics, cost] : cases) {
    const JacobiansOnly jacobians(*dynamics);
    const GradientsOnly gradients(*cost);
    const int n = dynamics->state_size(), m = dynamics->control_size();
    for (int trial = 0; trial < 5; ++trial) {
      const Vector x = Vector::Random(n), u = Vector::Random(m);
      StepResult tangent, jacobian;
      ASSERT_TRUE(
          integrator->Step(*dynamics, cost, x, u, 0.05, StepOutput::kDerivatives, &tangent));
      ASSERT_TRUE(
          integrator->Step(jacobians, &gradients, x, u, 0.05, StepOutput::kDerivatives, &jacobian));
      EXPECT_TRUE(tangent.x_next == jacobian.x_next);
      EXPECT_EQ(tangent.cost, jacobian.cost);
      ExpectSameDerivatives(tangent, jacobian, 1e-15);
      EXPECT_TRUE(MatricesClose(tangent.cost_xx, jacobian.cost_xx, 1e-14));
      EXPECT_TRUE(MatricesClose(tangent.cost_ux, jacobian.cost_ux, 1e-14));
      EXPECT_TRUE(MatricesClose(tangent.cost_uu, jacobian.cost_uu, 1e-14));
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Explicit, ClosedForm, ::testing::Values("euler", "rk4"));

INSTANTIATE_TEST_SUITE_P(FixedStep, ConvergenceOrder,
                         ::testing::Values(OrderCase{"euler", 1.0}, OrderCase{"rk4", 4.0}),
                         [](const auto& test) { return test.param.integrator; });

// The fast servo of models/servo_joint.h: its eigenvalue -alpha makes alpha h the stiffness.
ServoJoint FastServo(double alpha) { return ServoJoint(ServoJointModel{alpha, 25.0, 1.0}); }

struct StabilityCase {
  std::string integrator;
  double bound;
};
class ExplicitStability : public ::testing::TestWithParam<StabilityCase> {};

TEST_P(ExplicitStability, StepPastTheBoundFailsNamingTheCure) {
  const double h = 0.01, bound = GetParam().bound;
  auto integrator = MakeIntegrator(GetParam().integrator);
  const Vector x = Eigen::Vector3d(1.0, 0.0, 0.0), u = Vector::Zero(1);
  StepResult r;
  // Just inside the bound: a step; just past it: a failure that says why and what helps.
  EXPECT_TRUE(
      integrator->Step(FastServo(0.99 * bound / h), nullptr, x, u, h, StepOutput::kDerivatives, &r))
      << r.message;
  EXPECT_FALSE(integrator->Step(FastServo(1.05 * bound / h), nullptr, x, u, h,
                                StepOutput::kDerivatives, &r));
  EXPECT_TRUE(
      testing::Contains(r.message, "unstable step: h |lambda|max = " + FormatNumber(1.05 * bound)));
  EXPECT_TRUE(testing::Contains(r.message, "stability bound " + FormatNumber(bound)));
  EXPECT_TRUE(testing::Contains(r.message, "substeps >= 2"));
  EXPECT_TRUE(testing::Contains(r.message, "radau5"));
  EXPECT_TRUE(testing::Contains(r.message, "cvodes_bdf"));
  // Sub-steps of h / 2 are within the bound again.
  IntegratorOptions halved;
  halved.substeps = 2;
  EXPECT_TRUE(
      MakeIntegrator(GetParam().integrator, halved)
          ->Step(FastServo(1.05 * bound / h), nullptr, x, u, h, StepOutput::kDerivatives, &r))
      << r.message;
}

INSTANTIATE_TEST_SUITE_P(Bounds, ExplicitStability,
                         ::testing::Values(StabilityCase{"euler", 2.0},
                                           StabilityCase{"rk4", 2.785}),
                         [](const auto& test) { return test.param.integrator; });

TEST(Rk4Integrator, ValueStepPastTheBoundFailsWhenItExcitesTheFastMode) {
  // A rollout's value steps have no fx; their stages' stiffness estimate sees the excited
  // servo mode (m far from u) and the exact check refuses the step.
  Rk4Integrator rk4;
  StepResult r;
  EXPECT_FALSE(rk4.Step(FastServo(300.0), nullptr, Eigen::Vector3d(1.0, 0.0, 0.0), Vector::Zero(1),
                        0.01, StepOutput::kValue, &r));
  EXPECT_TRUE(testing::Contains(r.message, "unstable step"));
  // Inside the bound the same step succeeds, and its value is the derivative step's.
  StepResult value, derivatives;
  ASSERT_TRUE(rk4.Step(FastServo(250.0), nullptr, Eigen::Vector3d(1.0, 0.0, 0.0), Vector::Zero(1),
                       0.01, StepOutput::kValue, &value));
  ASSERT_TRUE(rk4.Step(FastServo(250.0), nullptr, Eigen::Vector3d(1.0, 0.0, 0.0), Vector::Zero(1),
                       0.01, StepOutput::kDerivatives, &derivatives));
  EXPECT_EQ(value.x_next, derivatives.x_next);
}

class Substeps : public ::testing::TestWithParam<std::string> {};

// k sub-steps are k steps of h / k (substep_growth 1), or of h r^j (r - 1) / (r^k - 1) (growth
// r), composed here by hand: the state and cost by the steps themselves, A, B, F_h and the
// cost gradient by the chain rule (d h_j / d h = h_j / h), the Hessian model by T' H T with
// T = d(x_j, u)/d(x, u).
void ExpectComposedByHand(const std::string& name, double growth) {
  const CoupledPendula dynamics(CoupledPendulaModel{});
  const WeightedResidualCost<Effort, 8, 2, 1> effort({}, Vector::Constant(1, 0.3));
  const int k = 3, n = 8, m = 2;
  const double h = 0.03;
  IntegratorOptions options;
  options.substeps = k;
  options.substep_growth = growth;
  auto composed = MakeIntegrator(name, options);
  auto single = MakeIntegrator(name);
  EXPECT_EQ(composed->substeps(), k);
  EXPECT_EQ(composed->substep_growth(), growth);
  const Vector x0 = Vector::LinSpaced(n, -0.4, 0.6), u = Eigen::Vector2d(0.5, -0.2);
  StepResult r;
  ASSERT_TRUE(composed->Step(dynamics, &effort, x0, u, h, StepOutput::kDerivatives, &r))
      << r.message;

  Vector x = x0;
  double cost = 0.0;
  Matrix S = Matrix::Zero(n, n + m + 1);  // d x_j / d(x0, u, h)
  S.leftCols(n).setIdentity();
  Vector gradient = Vector::Zero(n + m + 1);
  Matrix hessian = Matrix::Zero(n + m, n + m);
  for (int j = 0; j < k; ++j) {
    const double fraction =
        growth == 1.0 ? 1.0 / k : std::pow(growth, j) * (growth - 1) / (std::pow(growth, k) - 1);
    StepResult s;
    ASSERT_TRUE(single->Step(dynamics, &effort, x, u, fraction * h, StepOutput::kDerivatives, &s));
    Matrix T = Matrix::Identity(n + m, n + m);
    T.topRows(n) = S.leftCols(n + m);
    Matrix H(n + m, n + m);
    H << s.cost_xx, s.cost_ux.transpose(), s.cost_ux, s.cost_uu;
    hessian += T.transpose() * H * T;
    Vector g(n + m + 1);
    g << s.cost_x, s.cost_u, fraction * s.cost_h;
    gradient += S.transpose() * s.cost_x;
    gradient.tail(m + 1) += g.tail(m + 1);
    Matrix next = s.A * S;
    next.middleCols(n, m) += s.B;
    next.col(n + m) += fraction * s.F_h;
    S = next;
    cost += s.cost;
    x = s.x_next;
  }
  EXPECT_TRUE(MatricesClose(r.x_next, x, 1e-15));
  EXPECT_NEAR(r.cost, cost, 1e-15 * std::abs(cost));
  EXPECT_TRUE(MatricesClose(r.A, S.leftCols(n), 1e-14));
  EXPECT_TRUE(MatricesClose(r.B, S.middleCols(n, m), 1e-14));
  EXPECT_TRUE(MatricesClose(r.F_h, S.col(n + m), 1e-14));
  EXPECT_TRUE(MatricesClose(r.cost_x, gradient.head(n), 1e-14));
  EXPECT_TRUE(MatricesClose(r.cost_u, gradient.segment(n, m), 1e-14));
  EXPECT_NEAR(r.cost_h, gradient[n + m], 1e-14 * (1 + std::abs(gradient[n + m])));
  EXPECT_TRUE(MatricesClose(r.cost_xx, hessian.topLeftCorner(n, n), 1e-14));
  EXPECT_TRUE(MatricesClose(r.cost_ux, hessian.bottomLeftCorner(m, n), 1e-14));
  EXPECT_TRUE(MatricesClose(r.cost_uu, hessian.bottomRightCorner(m, m), 1e-14));
  // The value step composes the same sub-steps.
  StepResult value;
  ASSERT_TRUE(composed->Step(dynamics, &effort, x0, u, h, StepOutput::kValue, &value));
  EXPECT_EQ(value.x_next, r.x_next);
  EXPECT_EQ(value.cost, r.cost);
}

TEST_P(Substeps, AreStepsOfHOverKComposedByHand) {
  for (double growth : {1.0, 2.5}) {
    SCOPED_TRACE("substep_growth " + std::to_string(growth));
    ExpectComposedByHand(GetParam(), growth);
  }
}

TEST_P(Substeps, AFailedSubStepIsNamed) {
  IntegratorOptions options;
  options.substeps = 2;
  auto integrator = MakeIntegrator(GetParam(), options);
  StepResult r;
  // 3 times the bound in one step is 1.5 times it in each of two sub-steps: still unstable.
  EXPECT_FALSE(integrator->Step(FastServo(3 * 2.785 / 0.01), nullptr,
                                Eigen::Vector3d(1.0, 0.0, 0.0), Vector::Zero(1), 0.01,
                                StepOutput::kDerivatives, &r));
  EXPECT_TRUE(testing::Contains(r.message, "sub-step 1 of 2: "));
  EXPECT_TRUE(testing::Contains(r.message, "unstable step"));
}

INSTANTIATE_TEST_SUITE_P(FixedStep, Substeps, ::testing::Values("euler", "rk4"));

TEST(Substeps, AreValidated) {
  IntegratorOptions options;
  options.substeps = 0;
  EXPECT_THROW(MakeIntegrator("rk4", options), std::invalid_argument);
  options.substeps = 2;
  try {
    MakeIntegrator("cvodes_bdf", options);
    FAIL() << "expected a refusal";
  } catch (const std::invalid_argument& e) {
    EXPECT_TRUE(testing::Contains(e.what(), "substeps = 2: must be 1"));
  }
  for (double growth : {0.5, std::numeric_limits<double>::quiet_NaN(), 1e308}) {
    options.substep_growth = growth;
    try {
      MakeIntegrator("radau5", options);
      FAIL() << "expected a refusal of substep_growth " << growth;
    } catch (const std::invalid_argument& e) {
      EXPECT_TRUE(testing::Contains(e.what(), "substep_growth = "));
      EXPECT_TRUE(testing::Contains(e.what(), "must be >= 1"));
    }
  }
  options.substeps = 1;
  options.substep_growth = 2.0;
  try {
    MakeIntegrator("cvodes_bdf", options);
    FAIL() << "expected a refusal";
  } catch (const std::invalid_argument& e) {
    EXPECT_TRUE(testing::Contains(e.what(), "substep_growth = 2: must be 1"));
  }
}

}  // namespace
}  // namespace multiphase
