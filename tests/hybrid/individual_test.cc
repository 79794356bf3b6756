#include "hybrid/individual.h"

#include <gtest/gtest.h>

#include "integrators/integrator_factory.h"
#include "models/linear_switching.h"
#include "temporal/temporal_optimizer.h"
#include "tests/hybrid/hybrid_test_problems.h"
#include "tests/test_support.h"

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
  problem.jump(0)->Evaluate(individual.phases[0].trajectory.final_state(), &expected_start,
                            nullptr);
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
  EXPECT_EQ(PhaseSubproblem(problem, 2, Eigen::Vector2d(0, 0)).terminal_cost,
            problem.terminal_cost);
  EXPECT_THROW(PhaseSubproblem(problem, 3, Eigen::Vector2d(0, 0)), std::invalid_argument);
}

TEST(IndividualOptimization, AFailedPhaseEndsTheSequenceNamingThePhase) {
  // One internal CVODES step per step: the first phase's initial rollout fails (this crashed).
  IntegratorOptions io;
  io.max_internal_steps = 1;
  auto integrator = MakeIntegrator("cvodes_bdf", io);
  HybridIlqr solver(*integrator);
  const IndividualSolution ind = SolveIndividually(MakeLinearSwitchingProblem(), solver);
  EXPECT_FALSE(ind.IsSolutionUsable());
  ASSERT_EQ(ind.summaries.size(), 1u);  // no later phase attempted
  EXPECT_EQ(ind.summaries[0].termination, IlqrTermination::kFailure);
  EXPECT_TRUE(
      testing::Contains(ind.summaries[0].message, "phase 0 (mode 1): initial rollout failed"));
  EXPECT_TRUE(testing::Contains(ind.message, "individual optimization stopped: phase 0 (mode 1)"));
  EXPECT_TRUE(ind.combined.trajectory.phases.empty());
  // The same with time optimization of each phase (it crashed the same way).
  TemporalOptimizer optimizer(*integrator);
  std::vector<TemporalSummary> phase_summaries;
  const IndividualSolution timed = SolveIndividuallyWithTimeOptimization(
      MakeLinearSwitchingProblem(), optimizer, &phase_summaries);
  EXPECT_FALSE(timed.IsSolutionUsable());
  EXPECT_EQ(timed.summaries.size(), 1u);
  EXPECT_EQ(phase_summaries.size(), 1u);
  EXPECT_TRUE(testing::Contains(timed.message, "phase 0 (mode 1): time optimization failed"));

  // A failure in a later phase: the earlier phases are kept, the failed one is the last.
  HybridProblem problem = testing::WithFaultyDynamics(MakeLinearSwitchingProblem(), 1,
                                                      testing::FaultyDynamics::Fault::kThrows);
  auto euler = MakeIntegrator("euler");
  HybridIlqr euler_solver(*euler);
  const IndividualSolution later = SolveIndividually(problem, euler_solver);
  EXPECT_FALSE(later.IsSolutionUsable());
  ASSERT_EQ(later.summaries.size(), 2u);
  EXPECT_TRUE(later.summaries[0].IsSolutionUsable());
  EXPECT_TRUE(testing::Contains(later.summaries[1].message, "phase 1 (mode 2): "));
  EXPECT_TRUE(testing::Contains(later.summaries[1].message, "model exploded"));
}

}  // namespace
}  // namespace multiphase
