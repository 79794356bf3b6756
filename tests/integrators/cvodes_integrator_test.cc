// CVODES steps: the error against the exact flow follows the tolerance (state and
// sensitivities), and a solve that runs out of internal steps is reported, not thrown.
#include "integrators/cvodes_integrator.h"

#include <gtest/gtest.h>

#include <cmath>

#include "models/linear_switching.h"
#include "models/test_models.h"

namespace multiphase {
namespace {

class CvodesTolerance : public ::testing::TestWithParam<CvodesIntegrator::Method> {};

// Error measured in units of the tolerance, rtol |x| + atol, entrywise maximum.
double ErrorInTolerances(const Matrix& actual, const Matrix& exact, double rtol, double atol) {
  return ((actual - exact).cwiseAbs().array() / (rtol * exact.cwiseAbs().array() + atol))
      .maxCoeff();
}

TEST_P(CvodesTolerance, ErrorFollowsTheTolerance) {
  const double k = 2.0, h = 1.0, u = 0.3;
  const LinearOscillator dynamics(LinearOscillatorModel{k});
  const Vector x0 = Eigen::Vector2d(1.0, 0.5);
  const Vector exact = LinearOscillatorFlow(k, x0, u, h);
  Matrix exact_A(2, 2);  // The flow of the unit initial conditions with u = 0.
  exact_A << LinearOscillatorFlow(k, Eigen::Vector2d(1, 0), 0, h),
      LinearOscillatorFlow(k, Eigen::Vector2d(0, 1), 0, h);
  long previous_steps = 0;
  double previous_error = 1e300;
  for (double tol : {1e-4, 1e-6, 1e-8, 1e-10}) {
    IntegratorOptions options;
    options.rtol = tol;
    options.atol = tol;
    CvodesIntegrator integrator(GetParam(), options);
    StepResult r;
    ASSERT_TRUE(integrator.Step(dynamics, nullptr, x0, Vector::Constant(1, u), h,
                                StepOutput::kDerivatives, &r))
        << r.message;
    const double state_error = ErrorInTolerances(r.x_next, exact, tol, tol);
    const double sensitivity_error = ErrorInTolerances(r.A, exact_A, tol, tol);
    SCOPED_TRACE("tol = " + std::to_string(tol));
    // Global error of an adaptive solve: within a small factor of its local tolerance.
    EXPECT_LT(state_error, 30.0);
    EXPECT_LT(sensitivity_error, 30.0);
    const double absolute_error = (r.x_next - exact).cwiseAbs().maxCoeff();
    EXPECT_LT(absolute_error, previous_error);
    EXPECT_GT(integrator.last_internal_steps(), previous_steps);
    previous_error = absolute_error;
    previous_steps = integrator.last_internal_steps();
  }
}

TEST_P(CvodesTolerance, SensitivityErrorControlTakesMoreStepsAndStaysAccurate) {
  const double k = 5.0, h = 2.0;
  const LinearOscillator dynamics(LinearOscillatorModel{k});
  Matrix exact_A(2, 2);
  exact_A << LinearOscillatorFlow(k, Eigen::Vector2d(1, 0), 0, h),
      LinearOscillatorFlow(k, Eigen::Vector2d(0, 1), 0, h);
  long steps[2];
  for (bool control : {false, true}) {
    IntegratorOptions options;
    options.rtol = options.atol = 1e-8;
    options.sensitivity_error_control = control;
    CvodesIntegrator integrator(GetParam(), options);
    StepResult r;
    ASSERT_TRUE(integrator.Step(dynamics, nullptr, Eigen::Vector2d(1, 0), Vector::Zero(1), h,
                                StepOutput::kDerivatives, &r));
    EXPECT_LT(ErrorInTolerances(r.A, exact_A, 1e-8, 1e-8), 30.0);
    steps[control] = integrator.last_internal_steps();
  }
  EXPECT_GT(steps[1], steps[0]);
}

TEST_P(CvodesTolerance, TooMuchWorkIsReportedNotThrown) {
  IntegratorOptions options;
  options.max_internal_steps = 200;
  CvodesIntegrator integrator(GetParam(), options);
  const DampedPendulum dynamics(DampedPendulumModel{});
  StepResult r;
  bool ok = true;
  EXPECT_NO_THROW(ok = integrator.Step(dynamics, nullptr, Eigen::Vector2d(1, 0), Vector::Zero(1),
                                       1e4, StepOutput::kDerivatives, &r));
  EXPECT_FALSE(ok);
  EXPECT_NE(r.message.find("CV_TOO_MUCH_WORK"), std::string::npos) << r.message;
  // CVODES's own reason, read before the counters are: Adams has no linear solver, and its
  // Jacobian counter's failure used to overwrite the message.
  EXPECT_NE(r.message.find("mxstep steps taken"), std::string::npos) << r.message;
  EXPECT_EQ(r.message.find("Linear solver memory is NULL"), std::string::npos) << r.message;
  if (GetParam() == CvodesIntegrator::Method::kAdams) {
    EXPECT_EQ(integrator.last_stats().jacobian_evals, 0);
  }
  // The integrator recovers for the next step.
  EXPECT_TRUE(integrator.Step(dynamics, nullptr, Eigen::Vector2d(1, 0), Vector::Zero(1), 0.001,
                              StepOutput::kDerivatives, &r))
      << r.message;
}

TEST_P(CvodesTolerance, SwitchesBetweenModelSizes) {
  CvodesIntegrator integrator(GetParam(), IntegratorOptions{});
  const DampedPendulum small(DampedPendulumModel{});
  const CoupledPendula large(CoupledPendulaModel{});
  StepResult r;
  ASSERT_TRUE(integrator.Step(small, nullptr, Eigen::Vector2d(1, 0), Vector::Zero(1), 0.01,
                              StepOutput::kDerivatives, &r));
  EXPECT_EQ(r.A.rows(), 2);
  ASSERT_TRUE(integrator.Step(large, nullptr, Vector::Zero(8), Vector::Zero(2), 0.01,
                              StepOutput::kValue, &r));
  ASSERT_TRUE(integrator.Step(large, nullptr, Vector::Zero(8), Vector::Zero(2), 0.01,
                              StepOutput::kDerivatives, &r));
  EXPECT_EQ(r.A.rows(), 8);
  EXPECT_EQ(r.B.cols(), 2);
}

INSTANTIATE_TEST_SUITE_P(BothMethods, CvodesTolerance,
                         ::testing::Values(CvodesIntegrator::Method::kBdf,
                                           CvodesIntegrator::Method::kAdams),
                         [](const auto& test) {
                           return std::string(
                               test.param == CvodesIntegrator::Method::kBdf ? "bdf" : "adams");
                         });

}  // namespace
}  // namespace multiphase
