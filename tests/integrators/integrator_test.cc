// The contract every integrator of the factory keeps: exact first derivatives of its own step
// (A, B, dF/dh, the running cost and its gradient) against central differences, clear errors
// on bad input, and independent clones.
#include "integrators/integrator.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "hybrid/point_costs.h"
#include "integrators/integrator_factory.h"
#include "models/linear_switching.h"
#include "models/servo_joint.h"
#include "models/test_models.h"
#include "tests/test_support.h"

namespace multiphase {
namespace {

using testing::CentralDifferences;
using testing::MatricesClose;

// A running cost that is nonlinear in x and couples x and u.
template <int kStates, int kControls>
struct NonlinearResidual {
  template <typename T>
  void operator()(const T* x, const T* u, T* r) const {
    using std::sin;
    r[0] = sin(x[0]) + x[kStates - 1] * u[0];
    r[1] = u[kControls - 1];
    r[2] = x[1] * x[1];
  }
};
template <int kStates, int kControls>
using NonlinearCost =
    WeightedResidualCost<NonlinearResidual<kStates, kControls>, kStates, kControls, 3>;

// A test parameter is a factory name, with "_xK" for K sub-steps ("rk4_x3").
std::string BaseName(const std::string& param) { return param.substr(0, param.find("_x")); }
IntegratorOptions TightOptions(const std::string& param) {
  IntegratorOptions options;
  options.rtol = 1e-11;
  options.atol = 1e-13;
  const auto at = param.find("_x");
  if (at != std::string::npos) options.substeps = std::stoi(param.substr(at + 2));
  return options;
}

bool IsAdaptive(const std::string& param) { return MakeIntegrator(BaseName(param))->is_adaptive(); }

class IntegratorContract : public ::testing::TestWithParam<std::string> {
 protected:
  std::unique_ptr<Integrator> Make() const {
    return MakeIntegrator(BaseName(GetParam()), TightOptions(GetParam()));
  }

  // Checks [A B F_h; cost_x' cost_u' cost_h] against central differences of (x_next, cost).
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
                                   StepOutput::kValue, &v));
      Vector out(n + 1);
      out << v.x_next, v.cost;
      return out;
    };
    const bool adaptive = IsAdaptive(GetParam());
    // Adaptive solves are smooth in p only to their tolerance: a larger step keeps the
    // difference quotient's noise (tol / step) below the check's tolerance.
    const Matrix numeric = CentralDifferences(value, p, adaptive ? 1e-4 : 1e-6);
    EXPECT_TRUE(MatricesClose(analytic, numeric, adaptive ? 2e-6 : 1e-7));

    // The value-only step agrees with the derivative step.
    const Vector plain = value(p);
    EXPECT_TRUE(MatricesClose(plain.head(n), r.x_next, adaptive ? 1e-9 : 1e-14));
    EXPECT_NEAR(plain[n], r.cost, adaptive ? 1e-9 : 1e-14);
  }
};

TEST_P(IntegratorContract, PendulumDerivativesMatchCentralDifferences) {
  const DampedPendulum dynamics(DampedPendulumModel{});
  const NonlinearCost<2, 1> cost({}, Eigen::Vector3d(1.0, 0.1, 0.5));
  CheckDerivatives(dynamics, &cost, Eigen::Vector2d(0.7, -0.3), Vector::Constant(1, 0.4), 0.05);
}

TEST_P(IntegratorContract, EightStateDerivativesMatchCentralDifferences) {
  const CoupledPendula dynamics(CoupledPendulaModel{});
  const NonlinearCost<8, 2> cost({}, Eigen::Vector3d(1.0, 0.1, 0.5));
  Vector x(8);
  x << 0.3, -0.2, 0.5, 0.1, 0.4, -0.6, 0.2, 0.9;
  CheckDerivatives(dynamics, &cost, x, Eigen::Vector2d(0.5, -1.0), 0.02);
}

TEST_P(IntegratorContract, WithoutRunningCostTheCostIsZero) {
  const LinearOscillator dynamics(LinearOscillatorModel{2.0});
  auto integrator = Make();
  StepResult r;
  ASSERT_TRUE(integrator->Step(dynamics, nullptr, Eigen::Vector2d(1, 0), Vector::Ones(1), 0.1,
                               StepOutput::kDerivatives, &r));
  EXPECT_EQ(r.cost, 0.0);
  EXPECT_EQ(r.cost_h, 0.0);
  EXPECT_TRUE(r.cost_x.isZero());
  EXPECT_TRUE(r.cost_uu.isZero());
}

// A residual cost linear in (x, u), so quadratic: through the models' tangents (rk4) as well as
// their Hessian blocks.
struct LinearResidual {
  template <typename T>
  void operator()(const T* x, const T* u, T* r) const {
    r[0] = x[0] - x[1] + 0.3 * u[0];
    r[1] = x[2] - 0.5;
    r[2] = u[0] + 0.2 * x[1];
  }
};
using LinearResidualCost = WeightedResidualCost<LinearResidual, 3, 1, 3>;

// On linear dynamics with a quadratic running cost, the step's cost is exactly quadratic in
// (x_k, u_k), and the model the step reports (cost, gradient, Hessian blocks) must be it: its
// value at another point equals the step's cost there. A fast servo (alpha h = 1.5, stable for
// every explicit step) moves the state far within the step, where h times l's Hessian at the
// step's start is far off.
TEST_P(IntegratorContract, CostModelIsExactForLinearDynamicsAndQuadraticCost) {
  const ServoJoint dynamics(ServoJointModel{150.0, 40.0, 1.0});
  Matrix Q = Matrix::Identity(3, 3);
  Q(0, 1) = Q(1, 0) = -0.5;
  const QuadraticRunningCost quadratic(Q, Eigen::Vector3d(0.1, -0.2, 0.3),
                                       Matrix::Constant(1, 1, 2), Vector::Constant(1, 0.4));
  const LinearResidualCost residual({}, Eigen::Vector3d(1.0, 2.0, 0.5));
  const Vector x = Eigen::Vector3d(0.2, -0.1, 0.4), u = Vector::Constant(1, 0.7);
  const Vector dx = Eigen::Vector3d(-0.3, 0.2, 0.1), du = Vector::Constant(1, -0.5);
  const double h = 0.01;
  const bool adaptive = IsAdaptive(GetParam());
  for (const RunningCost* cost :
       {static_cast<const RunningCost*>(&quadratic), static_cast<const RunningCost*>(&residual)}) {
    auto integrator = Make();
    StepResult r, moved;
    ASSERT_TRUE(integrator->Step(dynamics, cost, x, u, h, StepOutput::kDerivatives, &r))
        << r.message;
    ASSERT_TRUE(integrator->Step(dynamics, cost, x + dx, u + du, h, StepOutput::kValue, &moved))
        << moved.message;
    const double model = r.cost + r.cost_x.dot(dx) + r.cost_u.dot(du) +
                         0.5 * dx.dot(r.cost_xx * dx) + du.dot(r.cost_ux * dx) +
                         0.5 * du.dot(r.cost_uu * du);
    // The quadratic part alone: h times l's Hessian at (x_k, u_k) would miss it by O(1).
    const double curvature = moved.cost - r.cost - r.cost_x.dot(dx) - r.cost_u.dot(du);
    EXPECT_NEAR(moved.cost, model, (adaptive ? 1e-8 : 1e-12) * std::abs(curvature))
        << "curvature " << curvature;
    EXPECT_TRUE(MatricesClose(r.cost_xx, r.cost_xx.transpose(), 1e-15));
    const Vector affine = r.x_next + r.A * dx + r.B * du;
    EXPECT_TRUE(MatricesClose(moved.x_next, affine, adaptive ? 1e-9 : 1e-14));
  }
}

TEST_P(IntegratorContract, EulerCostHessianIsStepTimesRunningCostHessian) {
  if (Make()->name() != "euler") GTEST_SKIP() << "Euler's model only";
  const DampedPendulum dynamics(DampedPendulumModel{});
  const NonlinearCost<2, 1> cost({}, Eigen::Vector3d(1.0, 0.1, 0.5));
  const Vector x = Eigen::Vector2d(0.7, -0.3), u = Vector::Constant(1, 0.4);
  const double h = 0.05;
  auto integrator = Make();
  StepResult r;
  ASSERT_TRUE(integrator->Step(dynamics, &cost, x, u, h, StepOutput::kDerivatives, &r));
  double l;
  Matrix lxx, lux, luu;
  cost.Evaluate(x, u, &l, nullptr, nullptr, &lxx, &lux, &luu);
  const double k = integrator->substeps();
  if (k == 1) {
    EXPECT_TRUE(MatricesClose(r.cost_xx, h * lxx, 1e-14));
    EXPECT_TRUE(MatricesClose(r.cost_ux, h * lux, 1e-14));
    EXPECT_TRUE(MatricesClose(r.cost_uu, h * luu, 1e-14));
  } else {  // sub-steps: near it, not equal
    EXPECT_TRUE(MatricesClose(r.cost_uu, h * luu, 0.1));
  }
}

TEST_P(IntegratorContract, CloneGivesTheSameStep) {
  const CoupledPendula dynamics(CoupledPendulaModel{});
  auto a = Make();
  auto b = a->Clone();
  EXPECT_EQ(a->name(), b->name());
  EXPECT_EQ(a->substeps(), b->substeps());
  Vector x = Vector::LinSpaced(8, -0.5, 0.5);
  StepResult ra, rb;
  ASSERT_TRUE(
      a->Step(dynamics, nullptr, x, Eigen::Vector2d(1, 2), 0.01, StepOutput::kDerivatives, &ra));
  ASSERT_TRUE(
      b->Step(dynamics, nullptr, x, Eigen::Vector2d(1, 2), 0.01, StepOutput::kDerivatives, &rb));
  EXPECT_EQ(ra.x_next, rb.x_next);
  EXPECT_EQ(ra.A, rb.A);
}

TEST_P(IntegratorContract, RejectsBadInput) {
  const LinearOscillator dynamics(LinearOscillatorModel{1.0});
  const NonlinearCost<8, 2> wrong_cost({}, Eigen::Vector3d::Ones());
  auto integrator = Make();
  StepResult r;
  const Vector x = Eigen::Vector2d(0, 0), u = Vector::Zero(1);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  auto step = [&](const Vector& xs, const Vector& us, double h, const RunningCost* c) {
    integrator->Step(dynamics, c, xs, us, h, StepOutput::kValue, &r);
  };
  EXPECT_THROW(step(Vector::Zero(3), u, 0.1, nullptr), std::invalid_argument);
  EXPECT_THROW(step(x, Vector::Zero(2), 0.1, nullptr), std::invalid_argument);
  EXPECT_THROW(step(x, u, 0.0, nullptr), std::invalid_argument);
  EXPECT_THROW(step(x, u, -0.1, nullptr), std::invalid_argument);
  EXPECT_THROW(step(x, u, nan, nullptr), std::invalid_argument);
  EXPECT_THROW(step(x, u, inf, nullptr), std::invalid_argument);
  EXPECT_THROW(step(Eigen::Vector2d(nan, 0), u, 0.1, nullptr), std::invalid_argument);
  EXPECT_THROW(step(x, Vector::Constant(1, inf), 0.1, nullptr), std::invalid_argument);
  EXPECT_THROW(step(x, u, 0.1, &wrong_cost), std::invalid_argument);
  try {
    step(Vector::Zero(3), u, 0.1, nullptr);
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "state x has size 3: expected 2");
  }
  try {
    step(x, u, -0.1, nullptr);
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "step length h = -0.1: must be > 0 and finite");
  }
}

// The oscillator of LinearOscillatorModel written by hand as a user may, relying on the
// interface's promise that outputs arrive preallocated: it writes by index and comma
// initializer, never resizes, and throws if an output came without its size.
void RequireSize(const char* what, Eigen::Index rows, Eigen::Index cols, Eigen::Index r,
                 Eigen::Index c) {
  if (rows != r || cols != c) throw std::logic_error(std::string(what) + " not preallocated");
}

class PreallocatedOscillator : public Dynamics {
 public:
  int state_size() const override { return 2; }
  int control_size() const override { return 1; }
  void Evaluate(const ConstVectorRef& x, const ConstVectorRef& u, Vector* f, Matrix* fx,
                Matrix* fu) const override {
    RequireSize("f", f->rows(), f->cols(), 2, 1);
    (*f) << x[1], -2.0 * x[0] + u[0];
    if (fx) {
      RequireSize("fx", fx->rows(), fx->cols(), 2, 2);
      (*fx) << 0.0, 1.0, -2.0, 0.0;
    }
    if (fu) {
      RequireSize("fu", fu->rows(), fu->cols(), 2, 1);
      (*fu) << 0.0, 1.0;
    }
  }
};

// l = x0^2 + x0 u + u^2, by hand in the same manner.
class PreallocatedCost : public RunningCost {
 public:
  int state_size() const override { return 2; }
  int control_size() const override { return 1; }
  void Evaluate(const ConstVectorRef& x, const ConstVectorRef& u, double* l, Vector* lx, Vector* lu,
                Matrix* lxx, Matrix* lux, Matrix* luu) const override {
    *l = x[0] * x[0] + x[0] * u[0] + u[0] * u[0];
    if (lx) {
      RequireSize("lx", lx->rows(), lx->cols(), 2, 1);
      (*lx) << 2.0 * x[0] + u[0], 0.0;
    }
    if (lu) {
      RequireSize("lu", lu->rows(), lu->cols(), 1, 1);
      (*lu)[0] = x[0] + 2.0 * u[0];
    }
    if (lxx) {
      RequireSize("lxx", lxx->rows(), lxx->cols(), 2, 2);
      (*lxx) << 2.0, 0.0, 0.0, 0.0;
    }
    if (lux) {
      RequireSize("lux", lux->rows(), lux->cols(), 1, 2);
      (*lux) << 1.0, 0.0;
    }
    if (luu) {
      RequireSize("luu", luu->rows(), luu->cols(), 1, 1);
      (*luu)(0, 0) = 2.0;
    }
  }
};

struct OscillatorCostResidual {  // r = (x0 + u / 2, sqrt(3) u / 2): |r|^2 = x0^2 + x0 u + u^2
  template <typename T>
  void operator()(const T* x, const T* u, T* r) const {
    r[0] = x[0] + 0.5 * u[0];
    r[1] = (0.5 * std::sqrt(3.0)) * u[0];
  }
};

TEST_P(IntegratorContract, ModelOutputsArrivePreallocated) {
  const PreallocatedOscillator dynamics;
  const PreallocatedCost cost;
  // The same model and cost through the library's own implementations.
  const LinearOscillator reference(LinearOscillatorModel{2.0});
  const WeightedResidualCost<OscillatorCostResidual, 2, 1, 2> reference_cost(
      {}, Eigen::Vector2d::Ones());
  const Vector x = Eigen::Vector2d(0.3, -0.7), u = Vector::Constant(1, 0.2);
  for (StepOutput output : {StepOutput::kValue, StepOutput::kDerivatives}) {
    auto integrator = Make();  // fresh: its scratch has no sizes yet
    StepResult r, expected;
    ASSERT_TRUE(integrator->Step(dynamics, &cost, x, u, 0.05, output, &r)) << r.message;
    ASSERT_TRUE(Make()->Step(reference, &reference_cost, x, u, 0.05, output, &expected));
    EXPECT_TRUE(MatricesClose(r.x_next, expected.x_next, 1e-12));
    EXPECT_NEAR(r.cost, expected.cost, 1e-12);
    if (output == StepOutput::kDerivatives) {
      EXPECT_TRUE(MatricesClose(r.A, expected.A, 1e-10));
      EXPECT_TRUE(MatricesClose(r.cost_x, expected.cost_x, 1e-10));
      EXPECT_TRUE(MatricesClose(r.cost_uu, expected.cost_uu, 1e-12));
    }
  }
}

// A model whose vector field overflows: the step reports a failure instead of returning Inf.
struct BlowUpModel {
  template <typename T>
  void operator()(const T* x, const T*, T* xdot) const {
    xdot[0] = x[0] * x[0] * x[0] * 1e200;
  }
};

TEST_P(IntegratorContract, NonFiniteResultIsAFailureNotAnException) {
  const AutoDiffDynamics<BlowUpModel, 1, 1> dynamics(BlowUpModel{});
  auto integrator = MakeIntegrator(BaseName(GetParam()), [this] {
    IntegratorOptions o = TightOptions(GetParam());
    o.max_internal_steps = 50;
    return o;
  }());
  StepResult r;
  bool ok = true;
  EXPECT_NO_THROW(ok = integrator->Step(dynamics, nullptr, Vector::Constant(1, 1e50),
                                        Vector::Zero(1), 1.0, StepOutput::kDerivatives, &r));
  EXPECT_FALSE(ok);
  EXPECT_FALSE(r.ok);
  EXPECT_FALSE(r.message.empty());
}

// f and fu finite, fx(0, 1) NaN: the step's failure names the Jacobian entry and where, as the
// cost and jump checks name theirs.
class NanJacobianPendulum : public Dynamics {
 public:
  int state_size() const override { return 2; }
  int control_size() const override { return 1; }
  void Evaluate(const ConstVectorRef& x, const ConstVectorRef& u, Vector* f, Matrix* fx,
                Matrix* fu) const override {
    inner_.Evaluate(x, u, f, fx, fu);
    if (fx) (*fx)(0, 1) = std::numeric_limits<double>::quiet_NaN();
  }

 private:
  DampedPendulum inner_{DampedPendulumModel{}};
};

TEST_P(IntegratorContract, ANanJacobianIsNamed) {
  const NanJacobianPendulum dynamics;
  auto integrator = Make();
  StepResult r;
  const bool ok = integrator->Step(dynamics, nullptr, Eigen::Vector2d(0.5, 0.0), Vector::Zero(1),
                                   0.01, StepOutput::kDerivatives, &r);
  EXPECT_FALSE(ok);
  EXPECT_NE(r.message.find("the dynamics' Jacobian fx[0,1] = nan at x = "), std::string::npos)
      << r.message;
}

INSTANTIATE_TEST_SUITE_P(AllIntegrators, IntegratorContract,
                         ::testing::Values("euler", "rk4", "cvodes_bdf", "cvodes_adams", "radau5",
                                           "implicit_euler", "euler_x3", "rk4_x3", "radau5_x2"),
                         [](const auto& test) { return test.param; });

}  // namespace
}  // namespace multiphase
