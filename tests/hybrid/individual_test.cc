#include "hybrid/individual.h"

#include <gtest/gtest.h>

#include "integrators/integrator_factory.h"
#include "models/linear_switching.h"
#include "tests/hybrid/hybrid_test_problems.h"

namespace multiphase {
namespace {

TEST(IndividualOptimization, TotalIsTheSumOfThePhaseCosts) {
  auto rk4 = MakeIntegrator("rk4");
  HybridIlqr solver(*rk4);
  const HybridProblem problem = testing::PendulumSwingProblem();
  const IndividualSolution individual = SolveIndividually(problem, solver);
  ASSERT_TRUE(individual.IsSolutionUsable());
  ASSERT_EQ(individual.phase_costs.size(), 2u);
  EXPECT_NEAR(individual.cost(), individual.phase_costs[0] + individual.phase_costs[1],
              1e-10 * individual.cost());
  // Phase 1 starts from phase 0's end mapped through the jump.
  Vector expected_start;
  problem.switches[0].jump->Evaluate(individual.phases[0].trajectory.final_state(), &expected_start, nullptr);
  EXPECT_TRUE(individual.subproblems[1].initial_state.isApprox(expected_start));
  // Optimizing the whole movement at once is at least as good.
  IlqrSolution complete;
  const Controls warm = individual.combined.trajectory.controls();
  solver.Solve(problem, &warm, &complete);
  EXPECT_LE(complete.cost(), individual.cost() + 1e-9);
}

TEST(IndividualOptimization, SubproblemUsesTheViaCostAsTerminal) {
  const HybridProblem problem = MakeLinearSwitchingProblem();
  const HybridProblem sub = PhaseSubproblem(problem, 1, Eigen::Vector2d(1, 2));
  EXPECT_EQ(sub.phase_count(), 1);
  EXPECT_EQ(sub.terminal_cost, problem.switches[1].via_cost);
  EXPECT_DOUBLE_EQ(sub.initial_time, 1.0);
  EXPECT_EQ(PhaseSubproblem(problem, 2, Eigen::Vector2d(0, 0)).terminal_cost, problem.terminal_cost);
  EXPECT_THROW(PhaseSubproblem(problem, 3, Eigen::Vector2d(0, 0)), std::invalid_argument);
}

}  // namespace
}  // namespace multiphase
