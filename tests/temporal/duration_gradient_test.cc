// dJ*/dtau by the discrete adjoint against central differences of the re-optimized cost, for
// every integrator, on the linear problem and on a nonlinear problem with a nonlinear jump.
#include "temporal/duration_gradient.h"

#include <gtest/gtest.h>

#include "integrators/integrator_factory.h"
#include "models/linear_switching.h"
#include "temporal/temporal_optimizer.h"
#include "tests/hybrid/hybrid_test_problems.h"

namespace multiphase {
namespace {

struct GradientCase {
  std::string integrator;
  std::string problem;
};

HybridProblem MakeProblem(const std::string& name) {
  if (name == "linear") {
    HybridProblem p = MakeLinearSwitchingProblem();
    p.phases[0].time_cost_weight = 0.7;  // time costs enter the gradient too
    return p;
  }
  return testing::PendulumSwingProblem(60);
}

class DurationGradientTest : public ::testing::TestWithParam<GradientCase> {};

TEST_P(DurationGradientTest, MatchesCentralDifferencesOfTheReoptimizedCost) {
  IntegratorOptions tight;
  tight.rtol = 1e-11;
  tight.atol = 1e-13;
  auto integrator = MakeIntegrator(GetParam().integrator, tight);
  TemporalOptions options;
  options.inner.function_tolerance = 1e-15;
  options.inner.expected_reduction_tolerance = 1e-16;
  options.inner.max_iterations = 500;
  TemporalOptimizer optimizer(*integrator, options);
  const HybridProblem problem = MakeProblem(GetParam().problem);
  const Vector tau = problem.durations() + Vector::LinSpaced(problem.phase_count(), 0.1, 0.3);
  TemporalSolution at;
  IlqrSummary inner;
  ASSERT_TRUE(optimizer.Evaluate(problem, tau, nullptr, &at, &inner)) << inner.BriefReport();
  const Controls warm = at.solution.trajectory.controls();
  const bool adaptive = integrator->is_adaptive();
  const double step = adaptive ? 1e-4 : 1e-5;
  for (int j = 0; j < problem.phase_count(); ++j) {
    double J[2];
    for (int side = 0; side < 2; ++side) {
      Vector shifted = tau;
      shifted[j] += (side == 0 ? 1 : -1) * step * tau[j];
      TemporalSolution probe;
      ASSERT_TRUE(optimizer.Evaluate(problem, shifted, &warm, &probe, &inner));
      J[side] = probe.solution.cost();
    }
    const double numeric = (J[0] - J[1]) / (2 * step * tau[j]);
    const double analytic = at.gradient.duration[j];
    EXPECT_NEAR(analytic, numeric, 1e-4 * std::max(1.0, std::abs(numeric)))
        << "phase " << j << " (" << GetParam().integrator << ", " << GetParam().problem << ")";
    // dJ/dh_j = n_j (dJ/dtau_j - w_j).
    EXPECT_NEAR(at.gradient.step[j],
                problem.phases[j].steps * (analytic - problem.phases[j].time_cost_weight),
                1e-9 * (1 + std::abs(at.gradient.step[j])));
  }
  // The paper's scaling factors: dJ/dbeta_j = -(tau_j / beta_j) dJ/dtau_j, by central
  // differences in beta around beta = 1.
  const Vector nominal = tau;
  const Vector beta = Vector::Ones(tau.size());
  const Vector grad_beta = ScalingGradient(tau, beta, at.gradient.duration);
  for (int j = 0; j < problem.phase_count(); ++j) {
    double J[2];
    for (int side = 0; side < 2; ++side) {
      Vector b = beta;
      b[j] += (side == 0 ? 1 : -1) * step;
      TemporalSolution probe;
      ASSERT_TRUE(
          optimizer.Evaluate(problem, DurationsFromScaling(nominal, b), &warm, &probe, &inner));
      J[side] = probe.solution.cost();
    }
    EXPECT_NEAR(grad_beta[j], (J[0] - J[1]) / (2 * step),
                1e-4 * std::max(1.0, std::abs(grad_beta[j])));
  }
}

std::vector<GradientCase> AllCases() {
  std::vector<GradientCase> cases;
  for (const std::string integrator :
       {"euler", "rk4", "implicit_euler", "radau5", "cvodes_bdf", "cvodes_adams"})
    for (const std::string problem : {"linear", "pendulum"}) cases.push_back({integrator, problem});
  return cases;
}

INSTANTIATE_TEST_SUITE_P(EveryIntegrator, DurationGradientTest, ::testing::ValuesIn(AllCases()),
                         [](const auto& test) {
                           return test.param.integrator + "_" + test.param.problem;
                         });

}  // namespace
}  // namespace multiphase
