// The cycle design on the bouncing mass (a cycle that is not the hopper's): each design's
// policy and radii are those of the pieces it is built from (MakeCycleEvents,
// ClosedLoopCycleMap, ComputePeriodicGains) to the bit; the options reach the policy and the
// design's costs; the radius over a subset of the states; bad input.
#include "hybrid/cycle_design.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "integrators/integrator_factory.h"
#include "tests/hybrid/bounce_problem.h"
#include "tests/test_support.h"

namespace multiphase {
namespace {

using testing::BounceProblem;

constexpr int kBounce = 1;  // the bounce transition closes the cycle

// The bounce in two phases, rolled out from its nominal controls, with constant gains.
NominalCycle BounceCycle(TrajectoryEvaluator* evaluator, const Matrix& gain) {
  NominalCycle c;
  c.problem = BounceProblem(2, 20);
  std::string error;
  EXPECT_TRUE(evaluator->Rollout(c.problem, NominalControls(c.problem), &c.trajectory, &error))
      << error;
  for (const Phase& phase : c.problem.phases) c.gains.emplace_back(phase.steps, gain);
  return c;
}

Linearization LinearizeCycle(const NominalCycle& c, TrajectoryEvaluator* evaluator) {
  Linearization l;
  std::string error;
  EXPECT_TRUE(evaluator->Linearize(c.problem, c.trajectory, &l, &error)) << error;
  return l;
}

CycleDesignOptions Design(CycleFeedback feedback) {
  CycleDesignOptions o;
  o.feedback = feedback;
  o.closing_transition = kBounce;
  return o;
}

TEST(DesignCycleController, OneCycleRunsTheCyclesOwnGainsAndMeasuresBothMaps) {
  auto rk4 = MakeIntegrator("rk4");
  TrajectoryEvaluator evaluator(*rk4, 1);
  const Matrix gain = (Matrix(1, 2) << -2.0, -0.5).finished();
  const NominalCycle cycle = BounceCycle(&evaluator, gain);
  const CycleController c =
      DesignCycleController(cycle, Design(CycleFeedback::kOneCycle), &evaluator);

  EXPECT_EQ(c.policy.gains(), cycle.gains);
  EXPECT_EQ(c.policy.options().indexing, PolicyIndexing::kTimeSinceEvent);
  EXPECT_EQ(c.policy.options().past_end, PastPhaseEnd::kHold);
  EXPECT_EQ(c.policy.NextPhase(1), 0);  // cyclic
  const Linearization l = LinearizeCycle(cycle, &evaluator);
  const CycleEvents events = MakeCycleEvents(cycle.problem, cycle.trajectory, kBounce);
  EXPECT_EQ(c.event_based_radius,
            CycleMapRadius(
                ClosedLoopCycleMap(cycle.problem, cycle.trajectory, l, events, cycle.gains), {}));
  EXPECT_EQ(c.time_based_radius,
            CycleMapRadius(ClosedLoopCycleMap(cycle.problem, cycle.trajectory, l,
                                              events.TimeBased(), cycle.gains),
                           {}));
  EXPECT_NE(c.time_based_radius, c.event_based_radius);
  EXPECT_EQ(c.max_gain, 2.0);
  EXPECT_EQ(c.max_gain_by_state, Eigen::Vector2d(2.0, 0.5));
  EXPECT_TRUE(c.periodic.message.empty());

  // Unforced, the bounce keeps any change of energy: radius 1.
  const NominalCycle open = BounceCycle(&evaluator, Matrix::Zero(1, 2));
  EXPECT_NEAR(
      DesignCycleController(open, Design(CycleFeedback::kOneCycle), &evaluator).event_based_radius,
      1.0, 1e-12);
}

TEST(DesignCycleController, PeriodicIsTheRecursionsLawWithTheDesignsOwnCosts) {
  auto rk4 = MakeIntegrator("rk4");
  TrajectoryEvaluator evaluator(*rk4, 1);
  const NominalCycle cycle = BounceCycle(&evaluator, Matrix::Zero(1, 2));
  CycleDesignOptions options = Design(CycleFeedback::kPeriodic);
  options.ignored_states = {0};
  const CycleController c = DesignCycleController(cycle, options, &evaluator);
  ASSERT_TRUE(c.periodic.converged) << c.periodic.BriefReport();

  const Linearization l = LinearizeCycle(cycle, &evaluator);
  const CycleEvents events = MakeCycleEvents(cycle.problem, cycle.trajectory, kBounce);
  PeriodicGainOptions periodic;
  periodic.policy.ignored_states = {0};
  Policy expected;
  ComputePeriodicGains(cycle.problem, cycle.trajectory, l, events, periodic, &expected);
  EXPECT_EQ(c.policy.gains(), expected.gains());
  EXPECT_EQ(c.policy.options().ignored_states, std::vector<int>{0});
  EXPECT_EQ(c.policy.options().past_end, PastPhaseEnd::kExtrapolate);
  EXPECT_LT(c.event_based_radius, 0.9);
  EXPECT_TRUE(std::isnan(c.time_based_radius));
  EXPECT_EQ(c.max_gain, c.max_gain_by_state.maxCoeff());

  // Controls 100 times dearer in the design's model: smaller gains, the same nominal cycle.
  options.running_cost = std::make_shared<QuadraticRunningCost>(
      Matrix::Zero(2, 2), Vector::Zero(2), Matrix::Constant(1, 1, 10.0), Vector::Zero(1));
  const CycleController dear = DesignCycleController(cycle, options, &evaluator);
  ASSERT_TRUE(dear.periodic.converged) << dear.periodic.BriefReport();
  EXPECT_LT(dear.max_gain, 0.5 * c.max_gain);
  EXPECT_EQ(dear.policy.feedforward(0), cycle.trajectory.phases[0].u);
}

TEST(CycleMapRadius, IsTakenOverTheGivenStates) {
  Matrix M = 0.5 * Matrix::Identity(4, 4);
  M(0, 0) = M(3, 3) = 7.0;  // e.g. a state that advances and one fixed by a reset
  M(1, 2) = 0.3;
  EXPECT_NEAR(CycleMapRadius(M, {1, 2}), 0.5, 1e-12);
  EXPECT_NEAR(CycleMapRadius(M, {}), 7.0, 1e-12);
  M(2, 2) = -0.9;
  EXPECT_NEAR(CycleMapRadius(M, {2, 1}), 0.9, 1e-12);
  EXPECT_THROW(CycleMapRadius(M, {1, 4}), std::invalid_argument);
  EXPECT_THROW(CycleMapRadius(Matrix::Zero(3, 4), {}), std::invalid_argument);
}

TEST(DesignCycleController, RejectsBadInput) {
  auto rk4 = MakeIntegrator("rk4");
  TrajectoryEvaluator evaluator(*rk4, 1);
  const NominalCycle cycle = BounceCycle(&evaluator, Matrix::Zero(1, 2));
  const CycleDesignOptions good = Design(CycleFeedback::kOneCycle);
  EXPECT_THROW(DesignCycleController(cycle, good, nullptr), std::invalid_argument);
  auto throws = [&](CycleDesignOptions o, const std::string& message) {
    try {
      DesignCycleController(cycle, o, &evaluator);
      ADD_FAILURE() << "no throw; expected " << message;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << e.what();
    }
  };
  CycleDesignOptions o = good;
  o.free_states = {1, 1};
  throws(o, "free_states holds 1 twice");
  o = good;
  o.ignored_states = {2};
  throws(o, "ignored_states holds 2: expected a state index in [0, 1]");
  o = good;
  o.closing_transition = -1;  // two transitions from flight to flight: which one is unclear
  EXPECT_THROW(DesignCycleController(cycle, o, &evaluator), std::invalid_argument);
  o.closing_transition = -2;
  throws(o, "closing_transition = -2");
  o = good;
  o.periodic.max_cycles = 0;
  throws(o, "periodic: ");
}

}  // namespace
}  // namespace multiphase
