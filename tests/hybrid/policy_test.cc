// Policy: the law u = u_ff + s L (x - x_ref) clamped into the bounds, its indexing by step and by
// time (steps on multiples of h, past a phase's end held or extrapolated along the final
// flow), cyclic phases, ignored states, bad input; an iLQR solution's policy replayed by a
// rollout reproduces the optimal trajectory.
#include "hybrid/policy.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "hybrid/ilqr.h"
#include "integrators/integrator_factory.h"
#include "models/linear_switching.h"
#include "tests/hybrid/hybrid_test_problems.h"
#include "tests/test_support.h"

namespace multiphase {
namespace {

// Two phases of the linear switching system's modes 1 and 2 (3 and 4 steps); u bounded in
// phase 1.
HybridProblem TwoPhases() {
  HybridProblem problem;
  problem.system = MakeLinearSwitchingSystem();
  problem.initial_state = Eigen::Vector2d(0.0, 0.0);
  for (int j = 0; j < 2; ++j) {
    Phase phase;
    phase.mode = j;
    phase.steps = 3 + j;
    phase.duration = 0.3 + 0.1 * j;  // h = 0.1 in both
    problem.phases.push_back(phase);
  }
  problem.phases[1].control_lower = Vector::Constant(1, -1.0);
  problem.phases[1].control_upper = Vector::Constant(1, 1.0);
  problem.switches.resize(1);
  return problem;
}

// x_ref,k = (k, 10 j), u_ff,k = 0.1 k + j, L_k = [1, 0.5 j].
Trajectory Reference(const HybridProblem& problem) {
  Trajectory t;
  for (int j = 0; j < problem.phase_count(); ++j) {
    PhaseTrajectory pt;
    for (int k = 0; k <= problem.phases[j].steps; ++k) pt.x.push_back(Eigen::Vector2d(k, 10.0 * j));
    for (int k = 0; k < problem.phases[j].steps; ++k) {
      pt.u.push_back(Vector::Constant(1, 0.1 * k + j));
    }
    t.phases.push_back(pt);
  }
  return t;
}

std::vector<std::vector<Matrix>> Gains(const HybridProblem& problem) {
  std::vector<std::vector<Matrix>> gains;
  for (int j = 0; j < problem.phase_count(); ++j) {
    gains.emplace_back(problem.phases[j].steps, (Matrix(1, 2) << 1.0, 0.5 * j).finished());
  }
  return gains;
}

TEST(Policy, ControlAtAStepIsTheClampedAffineLaw) {
  const HybridProblem problem = TwoPhases();
  const Policy policy(problem, Reference(problem), Gains(problem));
  EXPECT_EQ(policy.phase_count(), 2);
  EXPECT_EQ(policy.mode(1), 1);
  EXPECT_EQ(policy.steps(1), 4);
  EXPECT_DOUBLE_EQ(policy.step_length(1), problem.phases[1].step_length());
  // Phase 0, step 2: 0.2 + 1 * (2.5 - 2) = 0.7.
  EXPECT_DOUBLE_EQ(policy.ControlAtStep(0, 2, Eigen::Vector2d(2.5, 7.0))[0], 0.7);
  // Phase 1, step 1: 1.1 + (1.25 - 1) + 0.5 (10.5 - 10) = 1.6, clamped to 1.
  EXPECT_DOUBLE_EQ(policy.ControlAtStep(1, 1, Eigen::Vector2d(1.25, 10.5))[0], 1.0);
  EXPECT_DOUBLE_EQ(policy.ControlAtStep(1, 1, Eigen::Vector2d(-1.0, 10.0))[0], -0.9);

  PolicyOptions options;
  options.feedback_scale = 0.0;  // the feedforward alone
  Policy open_loop = policy;
  open_loop.set_options(options);
  EXPECT_DOUBLE_EQ(open_loop.ControlAtStep(0, 2, Eigen::Vector2d(2.5, 7.0))[0], 0.2);
  options.feedback_scale = 2.0;
  options.ignored_states = {0};  // only the second state is fed back
  open_loop.set_options(options);
  EXPECT_DOUBLE_EQ(open_loop.ControlAtStep(1, 1, Eigen::Vector2d(5.0, 10.25))[0], 1.0);  // clamped
  EXPECT_DOUBLE_EQ(open_loop.ControlAtStep(1, 1, Eigen::Vector2d(5.0, 9.75))[0],
                   0.85);  // 1.1 - 0.25
}

TEST(Policy, TimeIndexingFindsTheStepAndExtendsThePhase) {
  const HybridProblem problem = TwoPhases();
  Policy policy(problem, Reference(problem), Gains(problem));
  const Vector x = Eigen::Vector2d(0.0, 0.0);
  // Samples on multiples of h = 0.1 belong to the step they start, despite rounding (0.3 / 3
  // * 2 is 0.2 only to rounding).
  for (int k = 0; k < 3; ++k) {
    EXPECT_DOUBLE_EQ(policy.ControlAtTime(0, k * (0.3 / 3), x)[0], policy.ControlAtStep(0, k, x)[0])
        << k;
  }
  EXPECT_DOUBLE_EQ(policy.ControlAtTime(0, 0.25, x)[0], policy.ControlAtStep(0, 2, x)[0]);
  // Past the end, held: the last step's law and reference.
  EXPECT_DOUBLE_EQ(policy.ControlAtTime(0, 0.7, x)[0], policy.ControlAtStep(0, 2, x)[0]);
  // Extrapolated: the reference x_ref,3 + f(x_ref,3, u_ff,2) (t - tau), with mode 1's
  // oscillator f = (x2, -x1 + u) = (0, -3 + 0.2) at x_ref,3 = (3, 0).
  PolicyOptions options;
  options.past_end = PastPhaseEnd::kExtrapolate;
  policy.set_options(options);
  const double late = 0.2;
  const Vector reference = Eigen::Vector2d(3.0, 0.0 + (-3.0 + 0.2) * late);
  EXPECT_NEAR(policy.ControlAtTime(0, 0.3 + late, x)[0], 0.2 + (x - reference)[0], 1e-15);
  // Before the end extrapolation changes nothing.
  EXPECT_DOUBLE_EQ(policy.ControlAtTime(0, 0.25, x)[0], policy.ControlAtStep(0, 2, x)[0]);
}

TEST(Policy, NextPhaseIsCyclicOnlyWhenAsked) {
  const HybridProblem problem = TwoPhases();
  Policy policy(problem, Reference(problem), Gains(problem));
  EXPECT_EQ(policy.NextPhase(0), 1);
  EXPECT_EQ(policy.NextPhase(1), -1);
  PolicyOptions options;
  options.cyclic = true;
  policy.set_options(options);
  EXPECT_EQ(policy.NextPhase(1), 0);
  EXPECT_THROW(policy.NextPhase(2), std::invalid_argument);
}

TEST(Policy, RejectsBadInput) {
  const HybridProblem problem = TwoPhases();
  const Trajectory reference = Reference(problem);
  const auto gains = Gains(problem);
  Trajectory short_reference = reference;
  short_reference.phases[1].x.pop_back();
  EXPECT_THROW(Policy(problem, short_reference, gains), std::invalid_argument);
  auto wrong_gains = gains;
  wrong_gains[0][1] = Matrix::Zero(2, 2);
  EXPECT_THROW(Policy(problem, reference, wrong_gains), std::invalid_argument);
  wrong_gains = gains;
  wrong_gains[1][0](0, 0) = NAN;
  EXPECT_THROW(Policy(problem, reference, wrong_gains), std::invalid_argument);
  EXPECT_THROW(Policy(problem, reference, {gains[0]}), std::invalid_argument);

  const Policy policy(problem, reference, gains);
  const Vector x = Eigen::Vector2d(0.0, 0.0);
  EXPECT_THROW(policy.ControlAtStep(2, 0, x), std::invalid_argument);
  EXPECT_THROW(policy.ControlAtStep(0, 3, x), std::invalid_argument);
  EXPECT_THROW(policy.ControlAtStep(0, -1, x), std::invalid_argument);
  EXPECT_THROW(policy.ControlAtTime(0, -0.1, x), std::invalid_argument);
  EXPECT_THROW(policy.ControlAtTime(0, NAN, x), std::invalid_argument);
  EXPECT_THROW(policy.ControlAtStep(0, 0, Vector::Zero(3)), std::invalid_argument);

  PolicyOptions options;
  options.ignored_states = {2};
  try {
    Policy(problem, reference, gains, options);
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(),
                 "PolicyOptions: ignored_states holds 2: expected a state index in [0, 1]");
  }
  options.ignored_states = {-1};
  std::string error;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_TRUE(testing::Contains(error, "ignored_states holds -1"));
  options = {};
  options.feedback_scale = INFINITY;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_TRUE(testing::Contains(error, "feedback_scale = inf: must be finite"));
}

// From the problem's own initial state the policy's feedback term is zero at every step: its
// rollout is the optimal trajectory, to the bit.
TEST(Policy, AnIlqrSolutionsPolicyReplaysItsTrajectory) {
  const HybridProblem problem = testing::PendulumSwingProblem(40);
  auto rk4 = MakeIntegrator("rk4");
  HybridIlqr solver(*rk4);
  IlqrSolution solution;
  ASSERT_TRUE(solver.Solve(problem, nullptr, &solution).IsSolutionUsable());
  const Policy policy = solution.MakePolicy(problem);
  TrajectoryEvaluator evaluator(*rk4, 1);
  Trajectory replay;
  std::string error;
  ASSERT_TRUE(evaluator.Rollout(problem, policy, &replay, &error)) << error;
  EXPECT_EQ(replay.cost.total(), solution.cost());
  for (int j = 0; j < problem.phase_count(); ++j) {
    EXPECT_EQ(replay.phases[j].u, solution.trajectory.phases[j].u) << "phase " << j;
    EXPECT_EQ(replay.phases[j].x, solution.trajectory.phases[j].x) << "phase " << j;
  }
  // A policy with other step counts does not fit the problem.
  HybridProblem other = problem;
  other.phases[1].steps = 41;
  EXPECT_THROW(evaluator.Rollout(other, policy, &replay, &error), std::invalid_argument);
}

// A solution carries the problem it solves: its policy needs no problem, and is the same.
TEST(Policy, ASolutionKeepsItsProblem) {
  const HybridProblem problem = testing::PendulumSwingProblem(40);
  auto rk4 = MakeIntegrator("rk4");
  HybridIlqr solver(*rk4);
  IlqrSolution solution;
  ASSERT_TRUE(solver.Solve(problem, nullptr, &solution).IsSolutionUsable());
  ASSERT_TRUE(solution.problem);
  EXPECT_EQ(solution.problem->durations(), problem.durations());
  EXPECT_EQ(solution.problem->initial_state, problem.initial_state);
  const Policy own = solution.MakePolicy(), given = solution.MakePolicy(problem);
  for (int j = 0; j < problem.phase_count(); ++j) {
    EXPECT_EQ(own.duration(j), given.duration(j));
    EXPECT_EQ(own.feedforward(j), given.feedforward(j));
    EXPECT_EQ(own.gains()[j], given.gains()[j]);
  }
  IlqrSolution by_hand;
  by_hand.trajectory = solution.trajectory;
  by_hand.gains = solution.gains;
  try {
    by_hand.MakePolicy();
    ADD_FAILURE() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_TRUE(testing::Contains(e.what(), "the solution has no problem"));
  }
}

// The same step counts at other durations (the input problem of a time optimization instead
// of the solved one) would play the controls on another schedule: the policy is refused,
// naming the phase and both durations.
TEST(Policy, AProblemWithOtherDurationsThanTheSolutionsIsRefused) {
  const HybridProblem problem = testing::PendulumSwingProblem(40);
  auto rk4 = MakeIntegrator("rk4");
  HybridIlqr solver(*rk4);
  IlqrSolution solution;
  ASSERT_TRUE(solver.Solve(problem, nullptr, &solution).IsSolutionUsable());
  EXPECT_EQ(solution.trajectory.phases[1].duration, 1.0);
  HybridProblem other = problem;
  other.phases[1].duration = 1.25;
  try {
    solution.MakePolicy(other);
    FAIL() << "a policy at other durations was built";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(),
                 "policy phase 1: the problem's duration 1.25 differs from the reference "
                 "trajectory's 1 (build the policy from the problem that was solved, e.g. "
                 "TemporalSolution::problem)");
  }
  EXPECT_THROW(Policy(other, solution.trajectory, solution.gains), std::invalid_argument);
  EXPECT_NO_THROW(solution.MakePolicy(problem));
}

}  // namespace
}  // namespace multiphase
