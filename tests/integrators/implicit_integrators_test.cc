// The Radau IIA integrators (radau5, implicit_euler): the exact derivatives of their discrete map
// against central differences; on linear dynamics the method's stability function, computed
// here independently, and a cost model exact to second order; the observed orders (radau5 5,
// implicit Euler 1) and L-stability; the value and derivative passes giving the same step to
// the bit; Newton's failures as messages; no allocation after the first step.
#include "integrators/implicit_integrators.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>

#include "integrators/integrator_factory.h"
#include "models/linear_switching.h"
#include "models/test_models.h"
#include "tests/counting_allocator.h"
#include "tests/test_support.h"

namespace multiphase {
namespace {

using testing::CentralDifferences;
using testing::Contains;
using testing::LogLogSlope;
using testing::MatricesClose;

// A running cost nonlinear in x and coupling x and u.
template <int kStates, int kControls>
struct NonlinearResidual {
  template <typename T>
  void operator()(const T* x, const T* u, T* r) const {
    using std::sin;
    r[0] = sin(x[0]) + x[kStates - 1] * u[0];
    r[1] = u[kControls - 1] / (2.0 + x[1] * x[1]);  // a division: Jets round it differently
    r[2] = x[1] * x[1];
  }
};
template <int kStates, int kControls>
using NonlinearCost =
    WeightedResidualCost<NonlinearResidual<kStates, kControls>, kStates, kControls, 3>;

// A 3-state, 1-control model with divisions (a size without fixed-size paths anywhere).
struct Spinning {
  template <typename T>
  void operator()(const T* x, const T* u, T* xdot) const {
    using std::sin;
    xdot[0] = x[1] * x[2] + u[0];
    xdot[1] = -sin(x[0]) * x[2];
    xdot[2] = x[0] * x[1] / (1.0 + x[2] * x[2]);
  }
};

// f = J x + G u + c, by hand.
class LinearDynamics : public Dynamics {
 public:
  LinearDynamics(Matrix J, Matrix G, Vector c) : J_(std::move(J)), G_(std::move(G)), c_(c) {}
  int state_size() const override { return static_cast<int>(J_.rows()); }
  int control_size() const override { return static_cast<int>(G_.cols()); }
  void Evaluate(const ConstVectorRef& x, const ConstVectorRef& u, Vector* f, Matrix* fx,
                Matrix* fu) const override {
    *f = J_ * x + G_ * u + c_;
    if (fx) *fx = J_;
    if (fu) *fu = G_;
  }

 private:
  Matrix J_, G_;
  Vector c_;
};

// l = 1/2 z' H z + g' z with z = (x, u): a full Hessian, cross terms included.
class QuadraticCost : public RunningCost {
 public:
  QuadraticCost(int n, int m, Matrix H, Vector g) : n_(n), m_(m), H_(std::move(H)), g_(g) {}
  int state_size() const override { return n_; }
  int control_size() const override { return m_; }
  void Evaluate(const ConstVectorRef& x, const ConstVectorRef& u, double* l, Vector* lx, Vector* lu,
                Matrix* lxx, Matrix* lux, Matrix* luu) const override {
    Vector z(n_ + m_);
    z << x, u;
    const Vector gradient = H_ * z + g_;
    *l = 0.5 * z.dot(H_ * z) + g_.dot(z);
    if (lx) *lx = gradient.head(n_);
    if (lu) *lu = gradient.tail(m_);
    if (lxx) *lxx = H_.topLeftCorner(n_, n_);
    if (lux) *lux = H_.bottomLeftCorner(m_, n_);
    if (luu) *luu = H_.bottomRightCorner(m_, m_);
  }

 private:
  int n_, m_;
  Matrix H_;
  Vector g_;
};

Matrix RandomMatrix(int rows, int cols, double scale) { return scale * Matrix::Random(rows, cols); }

// The stability function R(z) of the method at z = hJ, independently of its Butcher matrix:
// implicit Euler 1 / (1 - z); radau5 the (2, 3) Pade approximation of exp(z),
// (1 + 2z/5 + z^2/20) / (1 - 3z/5 + 3z^2/20 - z^3/60) (Hairer & Wanner II, Sec. IV.5).
Matrix StabilityMatrix(const std::string& name, const Matrix& Z) {
  const Matrix I = Matrix::Identity(Z.rows(), Z.cols());
  if (name == "implicit_euler") return (I - Z).inverse();
  const Matrix Z2 = Z * Z, Z3 = Z2 * Z;
  const Matrix numerator = I + 0.4 * Z + Z2 / 20.0;
  const Matrix denominator = I - 0.6 * Z + 0.15 * Z2 - Z3 / 60.0;
  return denominator.partialPivLu().solve(numerator);
}

double Order(const std::string& name) { return name == "radau5" ? 5.0 : 1.0; }

class ImplicitIntegrator : public ::testing::TestWithParam<std::string> {
 protected:
  std::unique_ptr<Integrator> Make() const { return MakeIntegrator(GetParam()); }

  // [A B F_h; cost_x' cost_u' cost_h] against central differences of the value step, and the
  // value step against the derivative step to the bit.
  void CheckDerivatives(const Dynamics& dynamics, const RunningCost* cost, const Vector& x,
                        const Vector& u, double h) {
    const int n = dynamics.state_size(), m = dynamics.control_size();
    auto integrator = Make();
    StepResult r;
    ASSERT_TRUE(integrator->Step(dynamics, cost, x, u, h, StepOutput::kDerivatives, &r))
        << r.message;
    Matrix analytic(n + 1, n + m + 1);
    analytic << r.A, r.B, r.F_h, r.cost_x.transpose(), r.cost_u.transpose(), r.cost_h;
    Vector p(n + m + 1);
    p << x, u, h;
    auto value = [&](const Vector& q) {
      StepResult v;
      EXPECT_TRUE(integrator->Step(dynamics, cost, q.head(n), q.segment(n, m), q[n + m],
                                   StepOutput::kValue, &v))
          << v.message;
      Vector out(n + 1);
      out << v.x_next, v.cost;
      return out;
    };
    EXPECT_TRUE(MatricesClose(analytic, CentralDifferences(value, p, 1e-6), 1e-7));
    StepResult v;
    ASSERT_TRUE(integrator->Step(dynamics, cost, x, u, h, StepOutput::kValue, &v));
    EXPECT_TRUE(v.x_next == r.x_next) << (v.x_next - r.x_next).transpose();
    EXPECT_EQ(v.cost, r.cost);
  }
};

TEST_P(ImplicitIntegrator, PendulumDerivativesMatchCentralDifferences) {
  const DampedPendulum dynamics(DampedPendulumModel{});
  const NonlinearCost<2, 1> cost({}, Eigen::Vector3d(1.0, 0.1, 0.5));
  for (double h : {0.01, 0.05, 0.3}) {
    CheckDerivatives(dynamics, &cost, Eigen::Vector2d(0.7, -0.3), Vector::Constant(1, 0.4), h);
  }
}

TEST_P(ImplicitIntegrator, EightStateDerivativesMatchCentralDifferences) {
  const CoupledPendula dynamics(CoupledPendulaModel{});
  const NonlinearCost<8, 2> cost({}, Eigen::Vector3d(1.0, 0.1, 0.5));
  Vector x(8);
  x << 0.3, -0.2, 0.5, 0.1, 0.4, -0.6, 0.2, 0.9;
  CheckDerivatives(dynamics, &cost, x, Eigen::Vector2d(0.5, -1.0), 0.02);
  CheckDerivatives(dynamics, &cost, x, Eigen::Vector2d(0.5, -1.0), 0.2);
  CheckDerivatives(dynamics, nullptr, x, Eigen::Vector2d(0.5, -1.0), 0.2);
}

TEST_P(ImplicitIntegrator, DynamicSizeDerivativesMatchCentralDifferences) {
  const AutoDiffDynamics<Spinning, 3, 1> dynamics(Spinning{});
  const NonlinearCost<3, 1> cost({}, Eigen::Vector3d(0.5, 2.0, 1.0));
  std::srand(3);
  for (int trial = 0; trial < 5; ++trial) {
    CheckDerivatives(dynamics, &cost, Vector::Random(3), Vector::Random(1), 0.1);
  }
}

// On f = J x + G u + c the step is x_next = R(hJ) x + ..., R the stability function.
TEST_P(ImplicitIntegrator, LinearStepIsTheStabilityFunction) {
  std::srand(5);
  const int n = 4, m = 2;
  const Matrix J = RandomMatrix(n, n, 2.0);
  const LinearDynamics dynamics(J, RandomMatrix(n, m, 1.0), Vector::Random(n));
  const LinearDynamics homogeneous(J, Matrix::Zero(n, m), Vector::Zero(n));
  const Vector x = Vector::Random(n), u = Vector::Random(m);
  auto integrator = Make();
  for (double h : {0.01, 0.1, 0.5}) {
    const Matrix R = StabilityMatrix(GetParam(), h * J);
    StepResult r;
    ASSERT_TRUE(integrator->Step(dynamics, nullptr, x, u, h, StepOutput::kDerivatives, &r))
        << r.message;
    EXPECT_TRUE(MatricesClose(r.A, R, 1e-13)) << "h = " << h;
    ASSERT_TRUE(integrator->Step(homogeneous, nullptr, x, u, h, StepOutput::kValue, &r));
    EXPECT_TRUE(MatricesClose(r.x_next, R * x, 1e-13)) << "h = " << h;
  }
}

// For linear f and quadratic l, c is quadratic in (x_k, u_k), and the step's model
// c + cost_x' dx + cost_u' du + dx' cost_xx dx / 2 + du' cost_ux dx + du' cost_uu du / 2 is c
// itself; so is x_next + A dx + B du for x_next.
TEST_P(ImplicitIntegrator, StepModelIsExactForLinearDynamicsAndQuadraticCost) {
  std::srand(9);
  const int n = 3, m = 2;
  const LinearDynamics dynamics(RandomMatrix(n, n, 1.5), RandomMatrix(n, m, 1.0),
                                Vector::Random(n));
  const Matrix root = Matrix::Random(n + m, n + m);
  const QuadraticCost cost(n, m, root.transpose() * root, Vector::Random(n + m));
  const Vector x = Vector::Random(n), u = Vector::Random(m);
  const double h = 0.3;
  auto integrator = Make();
  StepResult r;
  ASSERT_TRUE(integrator->Step(dynamics, &cost, x, u, h, StepOutput::kDerivatives, &r))
      << r.message;
  EXPECT_TRUE(MatricesClose(r.cost_xx, r.cost_xx.transpose(), 1e-14));
  EXPECT_TRUE(MatricesClose(r.cost_uu, r.cost_uu.transpose(), 1e-14));
  for (int trial = 0; trial < 5; ++trial) {
    const Vector dx = Vector::Random(n), du = Vector::Random(m);
    StepResult perturbed;
    ASSERT_TRUE(
        integrator->Step(dynamics, &cost, x + dx, u + du, h, StepOutput::kValue, &perturbed));
    const double model = r.cost + r.cost_x.dot(dx) + r.cost_u.dot(du) +
                         0.5 * dx.dot(r.cost_xx * dx) + du.dot(r.cost_ux * dx) +
                         0.5 * du.dot(r.cost_uu * du);
    EXPECT_NEAR(model, perturbed.cost, 1e-12 * std::abs(perturbed.cost));
    EXPECT_TRUE(MatricesClose(r.x_next + r.A * dx + r.B * du, perturbed.x_next, 1e-13));
  }
}

// The Newton iteration count: a linear step converges in one update (the second confirms it),
// a smooth nonlinear one in a few.
TEST(RadauIIAIntegrator, NewtonIterations) {
  Radau5Integrator radau5;
  StepResult r;
  const LinearOscillator linear(LinearOscillatorModel{2.0});
  ASSERT_TRUE(radau5.Step(linear, nullptr, Eigen::Vector2d(1.0, 0.5), Vector::Ones(1), 0.1,
                          StepOutput::kValue, &r));
  EXPECT_EQ(radau5.last_newton_iterations(), 2);
  const CoupledPendula pendula(CoupledPendulaModel{});
  ASSERT_TRUE(radau5.Step(pendula, nullptr, Vector::LinSpaced(8, -0.5, 0.5), Vector::Ones(2), 0.01,
                          StepOutput::kValue, &r));
  EXPECT_LE(radau5.last_newton_iterations(), 5);
}

// f = -x + 3 (rounding error of x at the exponent of 1024): noise of up to 3e-13 in f, above
// the update tolerance of 10 eps. Newton still stops in a few iterations (at a stalled update).
struct NoisyDecay {
  template <typename T>
  void operator()(const T* x, const T* u, T* xdot) const {
    xdot[0] = -x[0] + 3.0 * (((x[0] + 1024.0) - 1024.0) - x[0]) + u[0];
  }
};

TEST_P(ImplicitIntegrator, NewtonStopsAtTheRoundingNoiseOfTheModel) {
  const AutoDiffDynamics<NoisyDecay, 1, 1> dynamics(NoisyDecay{});
  auto integrator = Make();
  for (double x0 : {0.3, 0.7, 1.1}) {
    StepResult r;
    ASSERT_TRUE(integrator->Step(dynamics, nullptr, Vector::Constant(1, x0), Vector::Zero(1), 1.0,
                                 StepOutput::kDerivatives, &r))
        << r.message;
    EXPECT_LE(static_cast<RadauIIAIntegrator&>(*integrator).last_newton_iterations(), 5);
    EXPECT_NEAR(r.x_next[0], StabilityMatrix(GetParam(), -Matrix::Ones(1, 1))(0, 0) * x0, 1e-11);
  }
}

// The tableau: row sums c, the order conditions B(5) (sum_i b_i c_i^(k-1) = 1/k, k <= 5) and
// C(3) (sum_j a_ij c_j^(k-1) = c_i^k / k, k <= 3) of Radau IIA with three stages.
TEST(Radau5Integrator, ButcherMatrixMeetsTheOrderConditions) {
  const Matrix a = Radau5Integrator().ButcherMatrix();
  const double sqrt6 = std::sqrt(6.0);
  const Eigen::Vector3d c((4.0 - sqrt6) / 10.0, (4.0 + sqrt6) / 10.0, 1.0);
  const Eigen::Vector3d b = a.row(2).transpose();
  for (int k = 1; k <= 5; ++k) {
    EXPECT_NEAR(b.dot(c.array().pow(k - 1).matrix()), 1.0 / k, 1e-15) << k;
  }
  for (int k = 1; k <= 3; ++k) {
    const Eigen::Vector3d lhs = a * c.array().pow(k - 1).matrix();
    EXPECT_TRUE(MatricesClose(lhs, c.array().pow(k).matrix() / k, 1e-15)) << k;
  }
  EXPECT_EQ(ImplicitEulerIntegrator().ButcherMatrix(), Matrix::Ones(1, 1));
}

struct Trajectory {
  Vector x;
  double cost;
};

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

// The step counts: radau5's errors reach rounding by 64 steps, so it is observed on coarser
// grids than implicit Euler.
std::vector<int> StepCounts(const std::string& name) {
  if (name == "radau5") return {4, 8, 16, 32};
  return {16, 32, 64, 128, 256};
}

TEST_P(ImplicitIntegrator, OrderOnTheExactOscillatorFlow) {
  const double k = 2.0, T = 1.0;
  const LinearOscillator dynamics(LinearOscillatorModel{k});
  const Vector x0 = Eigen::Vector2d(1.0, 0.5), u = Vector::Constant(1, 0.3);
  const Vector exact = LinearOscillatorFlow(k, x0, u[0], T);
  auto integrator = Make();
  std::vector<double> steps, errors;
  for (int n : StepCounts(GetParam())) {
    steps.push_back(T / n);
    errors.push_back((Integrate(*integrator, dynamics, nullptr, x0, u, T, n).x - exact).norm());
  }
  EXPECT_NEAR(LogLogSlope(steps, errors), Order(GetParam()), 0.2);
}

struct Position {
  template <typename T>
  void operator()(const T* x, const T*, T* r) const {
    using std::sin;
    r[0] = sin(x[0]);
  }
};

TEST_P(ImplicitIntegrator, OrderOfStateAndCostOnANonlinearPendulum) {
  const double T = 1.0;
  const DampedPendulum dynamics(DampedPendulumModel{});
  const WeightedResidualCost<Position, 2, 1, 1> cost({}, Vector::Ones(1));
  const Vector x0 = Eigen::Vector2d(1.2, 0.0), u = Vector::Constant(1, 0.5);
  IntegratorOptions tight;
  tight.rtol = 1e-13;
  tight.atol = 1e-14;
  auto reference = MakeIntegrator("cvodes_bdf", tight);
  const Trajectory exact = Integrate(*reference, dynamics, &cost, x0, u, T, 1);
  auto integrator = Make();
  std::vector<double> steps, state_errors, cost_errors;
  for (int n : StepCounts(GetParam())) {
    const Trajectory t = Integrate(*integrator, dynamics, &cost, x0, u, T, n);
    steps.push_back(T / n);
    state_errors.push_back((t.x - exact.x).norm());
    cost_errors.push_back(std::abs(t.cost - exact.cost));
  }
  EXPECT_NEAR(LogLogSlope(steps, state_errors), Order(GetParam()), 0.2);
  EXPECT_NEAR(LogLogSlope(steps, cost_errors), Order(GetParam()), 0.2);
}

// The derivatives of one step against those of the exact flow (the variational equations,
// solved by CVODES to 1e-13): A and B have the local error of the state, O(h^(order + 1)).
TEST_P(ImplicitIntegrator, DerivativesApproachTheVariationalEquationsAtTheMethodsOrder) {
  const DampedPendulum dynamics(DampedPendulumModel{});
  const Vector x = Eigen::Vector2d(1.2, -0.4), u = Vector::Constant(1, 0.5);
  IntegratorOptions tight;
  tight.rtol = 1e-13;
  tight.atol = 1e-14;
  tight.sensitivity_error_control = true;
  auto reference = MakeIntegrator("cvodes_bdf", tight);
  auto integrator = Make();
  std::vector<double> steps, errors;
  // radau5's errors reach the reference's accuracy below h = 0.01; implicit Euler's come
  // nearer their asymptotic slope on shorter steps.
  const double longest = GetParam() == "radau5" ? 0.2 : 0.05;
  for (double h = longest; h > longest / 20.0; h /= 2.0) {
    StepResult exact, r;
    ASSERT_TRUE(reference->Step(dynamics, nullptr, x, u, h, StepOutput::kDerivatives, &exact));
    ASSERT_TRUE(integrator->Step(dynamics, nullptr, x, u, h, StepOutput::kDerivatives, &r));
    Matrix error(2, 3);
    error << r.A - exact.A, r.B - exact.B;
    steps.push_back(h);
    errors.push_back(error.norm());
  }
  EXPECT_NEAR(LogLogSlope(steps, errors), Order(GetParam()) + 1.0, 0.3);
}

// L-stability: on x' = lambda (x - g) with h lambda = -1e6 the step all but removes the
// deviation from g, |R(h lambda)| = 1e-6 (implicit Euler) or 3e-6 (radau5), where an
// A-stable method such as the trapezoidal rule would keep |R| near 1. The slow state of a
// stiff pair keeps its accuracy.
TEST_P(ImplicitIntegrator, LStableOnAStiffLinearProblem) {
  const double h = 0.1, lambda = -1e7;
  Matrix J(2, 2);
  J << lambda, -lambda, 0.0, -1.0;  // the fast state follows the slow one
  const LinearDynamics dynamics(J, Matrix::Zero(2, 1), Vector::Zero(2));
  auto integrator = Make();
  StepResult r;
  const Vector x = Eigen::Vector2d(1.0, 0.0);  // the fast state far from the slow one
  ASSERT_TRUE(
      integrator->Step(dynamics, nullptr, x, Vector::Zero(1), h, StepOutput::kDerivatives, &r))
      << r.message;
  EXPECT_LT(std::abs(r.x_next[0]), 5e-6);
  EXPECT_NEAR(r.x_next[0], StabilityMatrix(GetParam(), h * J)(0, 0), 1e-15);
  EXPECT_LT(std::abs(r.A(0, 0)), 5e-6);
  // The slow mode from x2 = 1: exp(-h) to the method's order, the fast state on it.
  ASSERT_TRUE(integrator->Step(dynamics, nullptr, Eigen::Vector2d(1.0, 1.0), Vector::Zero(1), h,
                               StepOutput::kValue, &r));
  const double slow_error = GetParam() == "radau5" ? 1e-8 : 1e-2;
  EXPECT_NEAR(r.x_next[1], std::exp(-h), slow_error);
  EXPECT_NEAR(r.x_next[0], r.x_next[1], 1e-6);
}

TEST_P(ImplicitIntegrator, ValueAndDerivativePassesAgreeToTheBit) {
  const CoupledPendula pendula(CoupledPendulaModel{9.81, 3.0, 0.1});
  const NonlinearCost<8, 2> pendula_cost({}, Eigen::Vector3d(0.5, 0.2, 0.1));
  const AutoDiffDynamics<Spinning, 3, 1> spinning(Spinning{});
  const NonlinearCost<3, 1> spinning_cost({}, Eigen::Vector3d(0.5, 2.0, 1.0));
  const std::pair<const Dynamics*, const RunningCost*> cases[] = {{&pendula, &pendula_cost},
                                                                  {&spinning, &spinning_cost}};
  auto integrator = Make();
  std::srand(7);
  for (const auto& [dynamics, cost] : cases) {
    for (int trial = 0; trial < 20; ++trial) {
      const int n = dynamics->state_size(), m = dynamics->control_size();
      const Vector x = Vector::Random(n), u = 2.0 * Vector::Random(m);
      const double h = trial % 2 ? 1e-3 : 0.1;
      StepResult value, derivatives;
      ASSERT_TRUE(integrator->Step(*dynamics, cost, x, u, h, StepOutput::kValue, &value));
      ASSERT_TRUE(
          integrator->Step(*dynamics, cost, x, u, h, StepOutput::kDerivatives, &derivatives));
      EXPECT_TRUE(value.x_next == derivatives.x_next);
      EXPECT_EQ(value.cost, derivatives.cost);
    }
  }
}

// x' = x^2 from x = 1 blows up at t = 1; a step of h = 10 has no real stages (implicit Euler:
// X = 1 + 10 X^2 has none), so Newton cannot converge: a failed step with a message, no
// exception.
struct Quadratic {
  template <typename T>
  void operator()(const T* x, const T*, T* xdot) const {
    xdot[0] = x[0] * x[0];
  }
};

TEST_P(ImplicitIntegrator, NewtonFailureIsAMessage) {
  const AutoDiffDynamics<Quadratic, 1, 1> dynamics(Quadratic{});
  auto integrator = Make();
  StepResult r;
  bool ok = true;
  for (StepOutput output : {StepOutput::kValue, StepOutput::kDerivatives}) {
    EXPECT_NO_THROW(ok = integrator->Step(dynamics, nullptr, Vector::Ones(1), Vector::Zero(1), 10.0,
                                          output, &r));
    EXPECT_FALSE(ok);
    EXPECT_FALSE(r.ok);
    EXPECT_TRUE(Contains(r.message, GetParam() + ": "));
    EXPECT_TRUE(Contains(r.message, "h = 10"));
    EXPECT_TRUE(Contains(r.message, "Newton iteration"));
    EXPECT_TRUE(Contains(r.message, "residual norm"));
    EXPECT_TRUE(Contains(r.message, "substeps"));
    EXPECT_TRUE(Contains(r.message, "cvodes_bdf"));
  }
  // The integrator recovers: the next (small) step succeeds.
  EXPECT_TRUE(integrator->Step(dynamics, nullptr, Vector::Ones(1), Vector::Zero(1), 0.01,
                               StepOutput::kDerivatives, &r))
      << r.message;
}

TEST(ImplicitEulerIntegrator, SingularNewtonMatrixIsAMessage) {
  // x' = x with h = 1: M = 1 - h fx = 0.
  const LinearDynamics dynamics(Matrix::Ones(1, 1), Matrix::Zero(1, 1), Vector::Zero(1));
  ImplicitEulerIntegrator integrator;
  StepResult r;
  EXPECT_FALSE(integrator.Step(dynamics, nullptr, Vector::Ones(1), Vector::Zero(1), 1.0,
                               StepOutput::kValue, &r));
  EXPECT_TRUE(Contains(r.message, "implicit_euler: the Newton matrix"));
  EXPECT_TRUE(Contains(r.message, "singular"));
  EXPECT_TRUE(Contains(r.message, "h = 1"));
}

TEST_P(ImplicitIntegrator, ByNameFixedStepAndCloned) {
  auto integrator = Make();
  EXPECT_EQ(integrator->name(), GetParam());
  EXPECT_FALSE(integrator->is_adaptive());
  EXPECT_EQ(integrator->relative_accuracy(), 0.0);
  auto clone = integrator->Clone();
  EXPECT_EQ(clone->name(), GetParam());
  const CoupledPendula dynamics(CoupledPendulaModel{});
  const NonlinearCost<8, 2> cost({}, Eigen::Vector3d(1.0, 0.1, 0.5));
  const Vector x = Vector::LinSpaced(8, -0.5, 0.5), u = Eigen::Vector2d(1, 2);
  StepResult a, b;
  ASSERT_TRUE(integrator->Step(dynamics, &cost, x, u, 0.05, StepOutput::kDerivatives, &a));
  ASSERT_TRUE(clone->Step(dynamics, &cost, x, u, 0.05, StepOutput::kDerivatives, &b));
  EXPECT_EQ(a.x_next, b.x_next);
  EXPECT_EQ(a.A, b.A);
  EXPECT_EQ(a.cost_uu, b.cost_uu);
}

// No heap allocation after the first step of a size, with and without derivatives (the
// counting operator new of tests/counting_allocator.h).
TEST_P(ImplicitIntegrator, AllocatesNothingAfterTheFirstStep) {
  const CoupledPendula pendula(CoupledPendulaModel{});
  const NonlinearCost<8, 2> pendula_cost({}, Eigen::Vector3d(1.0, 0.1, 0.5));
  const DampedPendulum pendulum(DampedPendulumModel{});
  const NonlinearCost<2, 1> pendulum_cost({}, Eigen::Vector3d(1.0, 0.1, 0.5));
  const AutoDiffDynamics<Spinning, 3, 1> spinning(Spinning{});
  const NonlinearCost<3, 1> spinning_cost({}, Eigen::Vector3d(0.5, 2.0, 1.0));
  const std::pair<const Dynamics*, const RunningCost*> cases[] = {
      {&pendula, &pendula_cost}, {&pendulum, &pendulum_cost}, {&spinning, &spinning_cost}};
  for (const auto& [dynamics, cost] : cases) {
    auto integrator = Make();
    const Vector x = Vector::LinSpaced(dynamics->state_size(), -0.5, 0.5);
    const Vector u = Vector::Constant(dynamics->control_size(), 0.3);
    StepResult value, derivatives;
    ASSERT_TRUE(
        integrator->Step(*dynamics, cost, x, u, 0.05, StepOutput::kDerivatives, &derivatives));
    ASSERT_TRUE(integrator->Step(*dynamics, cost, x, u, 0.05, StepOutput::kValue, &value));
    const long before = g_allocations.load();
    bool ok = true;
    for (int k = 0; k < 5; ++k) {
      ok = integrator->Step(*dynamics, cost, x, u, 0.05, StepOutput::kDerivatives, &derivatives) &&
           ok;
      ok = integrator->Step(*dynamics, cost, x, u, 0.05, StepOutput::kValue, &value) && ok;
    }
    const long allocations = g_allocations.load() - before;
    EXPECT_TRUE(ok);
    EXPECT_EQ(allocations, 0) << dynamics->state_size() << " states";
  }
}

INSTANTIATE_TEST_SUITE_P(RadauIIA, ImplicitIntegrator,
                         ::testing::Values("implicit_euler", "radau5"),
                         [](const auto& test) { return test.param; });

}  // namespace
}  // namespace multiphase
