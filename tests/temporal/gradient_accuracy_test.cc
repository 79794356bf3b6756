// The error floor of dJ*/dtau at the default options: the error of the gradient that the
// temporal optimizer sees (inner iLQR at its default stopping tests, integrator at its default
// tolerances) against the exact gradient of the same discretized problem (the inner solve run
// to round-off; for CVODES also rtol = 1e-12). The floors asserted here are the ones documented
// in temporal/temporal_optimizer.h; the outer test gradient_tolerance * |J| can only be met
// where they are below it, and the Newton endgame decides convergence where they are not.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "integrators/integrator_factory.h"
#include "models/linear_switching.h"
#include "temporal/temporal_optimizer.h"
#include "tests/hybrid/hybrid_test_problems.h"

namespace multiphase {
namespace {

struct FloorCase {
  std::string integrator;
  std::string problem;
  double floor;        // documented: max_j |error of dJ*/dtau_j| / (1 + |J|)
  double rtol = 1e-8;  // of an adaptive integrator (the default)
};

HybridProblem MakeProblem(const std::string& name) {
  if (name == "linear") {
    HybridProblem p = MakeLinearSwitchingProblem();
    p.set_durations(Eigen::Vector3d(1.509, 1.221, 1.405));  // near Table I's stationary point
    return p;
  }
  return testing::PendulumSwingProblem(60);
}

Vector Gradient(const std::string& integrator_name, const IntegratorOptions& integrator_options,
                const IlqrOptions& inner, const HybridProblem& problem, double* J,
                double relative_accuracy = 0.0) {
  auto integrator = MakeIntegrator(integrator_name, integrator_options);
  TemporalOptions options;
  options.inner = inner;
  options.inner.num_threads = 1;
  TemporalOptimizer optimizer(*integrator, options);
  TemporalSolution at;
  IlqrSummary summary;
  EXPECT_TRUE(optimizer.Evaluate(problem, problem.durations(), nullptr, &at, &summary))
      << summary.BriefReport();
  if (relative_accuracy > 0) {  // as the outer loop asks near its end, from a warm start
    const Controls warm = at.solution.trajectory.controls();
    const double accuracy = relative_accuracy * std::abs(at.solution.cost());
    EXPECT_TRUE(optimizer.Evaluate(problem, problem.durations(), &warm, &at, &summary, accuracy))
        << summary.BriefReport();
  }
  *J = at.solution.cost();
  return at.gradient.duration;
}

class GradientFloorTest : public ::testing::TestWithParam<FloorCase> {};

TEST_P(GradientFloorTest, DefaultOptionsStayWithinTheDocumentedFloor) {
  const FloorCase& c = GetParam();
  const HybridProblem problem = MakeProblem(c.problem);
  double J = 0.0, J_exact = 0.0;
  // What the outer loop asks for at its end: a tenth of gradient_tolerance (1e-6) |J|.
  IntegratorOptions integrator_options;
  integrator_options.rtol = c.rtol;
  integrator_options.atol = 1e-2 * c.rtol;
  const Vector g = Gradient(c.integrator, integrator_options, IlqrOptions{}, problem, &J, 1e-7);
  IntegratorOptions tight;
  tight.rtol = 1e-12;
  tight.atol = 1e-14;
  IlqrOptions exact;
  exact.function_tolerance = 0;
  exact.expected_reduction_tolerance = 1e-18;
  exact.gradient_tolerance = 0;
  exact.max_iterations = 500;
  const bool adaptive = MakeIntegrator(c.integrator)->is_adaptive();
  const Vector g_exact =
      Gradient(adaptive ? "cvodes_bdf" : c.integrator, tight, exact, problem, &J_exact);
  const double error = (g - g_exact).cwiseAbs().maxCoeff() / (1.0 + std::abs(J_exact));
  std::printf("[ floor    ] %s %s rtol %g: relative gradient error %.2e (documented %.0e)\n",
              c.integrator.c_str(), c.problem.c_str(), c.rtol, error, c.floor);
  EXPECT_LE(error, c.floor);
}

// Measured on this code (relative errors at rtol 1e-8: euler and rk4 0 on the linear problem,
// 2e-8 and 6e-8 on the pendulum; cvodes_bdf 1.1e-5 and 4e-7; cvodes_adams 6e-7 and 1e-7;
// cvodes_bdf on the linear problem 2.3e-4 at rtol 1e-6 and 4.6e-8 at rtol 1e-10), with a
// margin of 3-5.
std::vector<FloorCase> Cases() {
  return {{"euler", "linear", 1e-12},           {"rk4", "linear", 1e-12},
          {"cvodes_bdf", "linear", 5e-5},       {"cvodes_adams", "linear", 5e-5},
          {"euler", "pendulum", 3e-7},          {"rk4", "pendulum", 3e-7},
          {"cvodes_bdf", "pendulum", 5e-5},     {"cvodes_adams", "pendulum", 5e-5},
          {"cvodes_bdf", "linear", 1e-3, 1e-6}, {"cvodes_bdf", "linear", 2e-7, 1e-10}};
}

INSTANTIATE_TEST_SUITE_P(EveryIntegrator, GradientFloorTest, ::testing::ValuesIn(Cases()),
                         [](const auto& test) {
                           return test.param.integrator + "_" + test.param.problem + "_rtol" +
                                  std::to_string(static_cast<int>(-std::log10(test.param.rtol)));
                         });

}  // namespace
}  // namespace multiphase
