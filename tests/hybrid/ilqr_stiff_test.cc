// The iLQR on stiff linear-quadratic problems (models/servo_joint.h at servo bandwidths with
// alpha h from 0.1 to 100): with an exact model of every step, one Newton step reaches the
// optimum (plus one iteration to confirm it), on every integrator where it is stable.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <tuple>

#include "hybrid/ilqr.h"
#include "hybrid/lq_reference.h"
#include "integrators/integrator_factory.h"
#include "integrators/validation.h"
#include "models/servo_joint.h"

namespace multiphase {
namespace {

constexpr double kStep = 0.01;  // h of models/servo_joint.h's defaults (1 s in 100 steps)

HybridProblem ServoProblem(double alpha_h) {
  ServoJointParameters p;
  p.servo_bandwidth = alpha_h / kStep;
  return MakeServoJointProblem(p);
}

// The explicit steps' stability bounds on the negative real axis.
bool StableAt(const std::string& integrator, double alpha_h) {
  if (integrator == "euler") return alpha_h <= 2.0;
  if (integrator == "rk4") return alpha_h <= 2.785;
  return true;
}

using StiffCase = std::tuple<std::string, double>;

class StiffLqTest : public ::testing::TestWithParam<StiffCase> {};

TEST_P(StiffLqTest, ConvergesInOneNewtonStepToTheExactOptimum) {
  const auto& [name, alpha_h] = GetParam();
  if (!StableAt(name, alpha_h)) GTEST_SKIP() << name << " is unstable at alpha h = " << alpha_h;
  const HybridProblem problem = ServoProblem(alpha_h);
  // The sensitivities in CVODES's error test: the first iterate is at rest (x = 0, u = 0),
  // where the state alone needs no internal steps and the sensitivities, left to the state's
  // step sizes, come out of a few giant ones (alpha h = 1: the first step's model off by
  // 1.5e-5 relative, at any rtol, and one iteration more).
  IntegratorOptions integrator_options;
  integrator_options.sensitivity_error_control = true;
  auto integrator = MakeIntegrator(name, integrator_options);
  // Fixed-step integrators against their own discrete optimum, adaptive ones against the exact
  // zero-order-hold optimum.
  const double reference =
      SolveLqExactly(problem, integrator->is_adaptive() ? nullptr : integrator.get()).cost;
  HybridIlqr ilqr(*integrator);
  IlqrSolution solution;
  const IlqrSummary summary = ilqr.Solve(problem, nullptr, &solution);
  const int max_iterations = integrator->is_adaptive() ? 3 : 2;
  EXPECT_EQ(summary.termination, IlqrTermination::kConvergence) << summary.BriefReport();
  EXPECT_LE(static_cast<int>(summary.iterations.size()), max_iterations) << summary.BriefReport();
  EXPECT_NEAR(summary.final_cost, reference, 1e-6 * reference) << summary.BriefReport();
  // The model of the first full step is exact: its actual reduction is the expected one.
  ASSERT_FALSE(summary.iterations.empty());
  const IlqrIteration& first = summary.iterations.front();
  EXPECT_EQ(first.step_size, 1.0) << summary.BriefReport();
  const double tolerance = integrator->is_adaptive() ? 1e-5 : 1e-9;
  EXPECT_NEAR(first.cost_change, first.expected_reduction,
              tolerance * std::abs(first.expected_reduction))
      << summary.BriefReport();
}

// Past its stability bound an explicit step gives no usable result: the first rollout fails
// with the message that names the cure, and the solve is a FAILURE.
TEST(StiffLq, Rk4PastItsBoundFailsNamingTheCure) {
  const HybridProblem problem = ServoProblem(3.0);
  auto rk4 = MakeIntegrator("rk4");
  HybridIlqr ilqr(*rk4);
  IlqrSolution solution;
  const IlqrSummary summary = ilqr.Solve(problem, nullptr, &solution);
  EXPECT_EQ(summary.termination, IlqrTermination::kFailure) << summary.BriefReport();
  EXPECT_FALSE(summary.IsSolutionUsable());
  EXPECT_NE(summary.message.find("unstable step"), std::string::npos) << summary.message;
  EXPECT_NE(summary.message.find("substeps >= 2"), std::string::npos) << summary.message;
  // With two sub-steps per step it is the two-iteration solve again.
  IntegratorOptions halved;
  halved.substeps = 2;
  auto rk4_halved = MakeIntegrator("rk4", halved);
  HybridIlqr stable(*rk4_halved);
  const IlqrSummary solved = stable.Solve(problem, nullptr, &solution);
  EXPECT_EQ(solved.termination, IlqrTermination::kConvergence) << solved.BriefReport();
  EXPECT_LE(solved.iterations.size(), 2u) << solved.BriefReport();
  EXPECT_NEAR(solved.final_cost, SolveLqExactly(problem, rk4_halved.get()).cost,
              1e-6 * solved.final_cost);
}

INSTANTIATE_TEST_SUITE_P(EveryIntegrator, StiffLqTest,
                         ::testing::Combine(::testing::Values("euler", "rk4", "radau5",
                                                              "implicit_euler", "cvodes_bdf",
                                                              "cvodes_adams"),
                                            ::testing::Values(0.1, 1.0, 10.0, 100.0)),
                         [](const ::testing::TestParamInfo<StiffCase>& test) {
                           std::string alpha = FormatNumber(std::get<1>(test.param));
                           std::replace(alpha.begin(), alpha.end(), '.', 'p');
                           return std::get<0>(test.param) + "_alpha_h_" + alpha;
                         });

}  // namespace
}  // namespace multiphase
