// LinearDynamics: f = A x + B u + c with its exact Jacobians and tangents, the same steps as the
// equivalent functor model, and its input checks.
#include "integrators/linear_dynamics.h"

#include <gtest/gtest.h>

#include <limits>

#include "integrators/integrator_factory.h"
#include "models/linear_switching.h"
#include "tests/test_support.h"

namespace multiphase {
namespace {

Matrix OscillatorA(double k) {
  Matrix A(2, 2);
  A << 0, 1, -k, 0;
  return A;
}

TEST(LinearDynamics, ValueJacobiansAndTangentsAreExact) {
  Matrix A(3, 3), B(3, 2);
  A << 0.1, 1, -2, 0.5, -0.3, 0, 4, 2, -1;
  B << 1, 0, 0, 2, -1, 3;
  const Vector c = Eigen::Vector3d(0.5, -1, 2);
  const LinearDynamics dynamics(A, B, c);
  EXPECT_EQ(dynamics.state_size(), 3);
  EXPECT_EQ(dynamics.control_size(), 2);
  const Vector x = Eigen::Vector3d(0.3, -0.7, 1.1), u = Eigen::Vector2d(-0.4, 0.9);
  Vector f;
  Matrix fx, fu;
  dynamics.Evaluate(x, u, &f, &fx, &fu);
  EXPECT_TRUE(testing::MatricesClose(f, A * x + B * u + c, 1e-15));
  EXPECT_EQ(fx, A);
  EXPECT_EQ(fu, B);
  const Matrix fu_fd = testing::CentralDifferences(
      [&](const Vector& v) {
        Vector g;
        dynamics.Evaluate(x, v, &g, nullptr, nullptr);
        return g;
      },
      u, 1e-6);
  EXPECT_TRUE(testing::MatricesClose(fu, fu_fd, 1e-8));

  // Tangents along p = n + m + 1 directions (what rk4 asks), row-major.
  const int p = 6;
  using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  RowMajor x_dot = RowMajor::Random(3, p), u_dot = RowMajor::Random(2, p), f_dot(3, p);
  Vector f_t;
  ASSERT_TRUE(dynamics.EvaluateTangents(x, u, p, x_dot.data(), u_dot.data(), &f_t, f_dot.data()));
  EXPECT_EQ(f_t, f);
  EXPECT_TRUE(testing::MatricesClose(f_dot, A * x_dot + B * u_dot, 1e-15));
}

// The Table I oscillator as matrices steps exactly as the functor model does on every
// integrator (rk4 through the tangents, cvodes through the Jacobians).
TEST(LinearDynamics, StepsAsTheEquivalentFunctorModel) {
  const double k = 3.0;
  const LinearOscillator functor(LinearOscillatorModel{k});
  const LinearDynamics linear(OscillatorA(k), Eigen::Vector2d(0, 1), Vector::Zero(2));
  const Vector x = Eigen::Vector2d(0.4, -0.2), u = Vector::Constant(1, 0.7);
  for (const std::string name : {"euler", "rk4", "cvodes_bdf"}) {
    auto integrator = MakeIntegrator(name);
    StepResult a, b;
    integrator->Step(functor, nullptr, x, u, 0.05, StepOutput::kDerivatives, &a);
    integrator->Step(linear, nullptr, x, u, 0.05, StepOutput::kDerivatives, &b);
    ASSERT_TRUE(a.ok && b.ok) << name;
    const double tol = integrator->is_adaptive() ? 1e-9 : 1e-15;
    EXPECT_TRUE(testing::MatricesClose(b.x_next, a.x_next, tol)) << name;
    EXPECT_TRUE(testing::MatricesClose(b.A, a.A, tol)) << name;
    EXPECT_TRUE(testing::MatricesClose(b.B, a.B, tol)) << name;
    EXPECT_TRUE(testing::MatricesClose(b.F_h, a.F_h, tol)) << name;
  }
}

TEST(LinearDynamics, AnUncontrolledModeHasNoControls) {
  const LinearDynamics drift(OscillatorA(1.0), Matrix(2, 0), Eigen::Vector2d(0, -9.81));
  EXPECT_EQ(drift.control_size(), 0);
  Vector f;
  Matrix fx, fu;
  drift.Evaluate(Eigen::Vector2d(1, 2), Vector(0), &f, &fx, &fu);
  EXPECT_TRUE(testing::MatricesClose(f, Eigen::Vector2d(2, -1 - 9.81), 1e-15));
  EXPECT_EQ(fu.rows(), 2);
  EXPECT_EQ(fu.cols(), 0);
}

TEST(LinearDynamics, BadInputsAreNamed) {
  const Matrix A = OscillatorA(1.0);
  const Vector b = Eigen::Vector2d(0, 1), c = Vector::Zero(2);
  auto message = [](const Matrix& a, const Matrix& b_matrix, const Vector& offset) {
    try {
      const LinearDynamics dynamics(a, b_matrix, offset);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no throw");
  };
  EXPECT_TRUE(testing::Contains(message(Matrix(2, 3), b, c),
                                "LinearDynamics: A has size 2x3: "
                                "expected 2x2"));
  EXPECT_TRUE(testing::Contains(message(Matrix(0, 0), Matrix(0, 1), Vector(0)),
                                "LinearDynamics: A has size 0x0"));
  EXPECT_TRUE(testing::Contains(message(A, Matrix::Ones(3, 1), c),
                                "LinearDynamics: B has size 3x1: expected 2x1"));
  EXPECT_TRUE(testing::Contains(message(A, b, Vector::Zero(3)),
                                "LinearDynamics: c has size 3: expected 2"));
  Matrix nan_b = b;
  nan_b(1, 0) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(testing::Contains(message(A, nan_b, c), "LinearDynamics: B"));
  Vector inf_c = c;
  inf_c[0] = std::numeric_limits<double>::infinity();
  EXPECT_TRUE(testing::Contains(message(A, b, inf_c), "LinearDynamics: c"));
}

}  // namespace
}  // namespace multiphase
