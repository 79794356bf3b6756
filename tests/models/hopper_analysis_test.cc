// The hopper's analyses: the paper's pushes, the measures of a run, the lift-off cycle map's
// radius over the free states, the feedback designs on the passive cycle (the open-loop map
// against the unforced one, periodic gains that stabilize it) and the batch of controller runs.
#include "models/hopper_analysis.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "integrators/integrator_factory.h"
#include "tests/test_support.h"

namespace multiphase {
namespace {

using namespace hopper;

TEST(HopperAnalysis, PaperPushesAreTwoPulsesScaled) {
  const HopperParameters p;
  const Disturbance pushes = HopperPaperPushes(p, 0.5);
  EXPECT_EQ(pushes.breakpoints, (std::vector<double>{1.0, 1.05, 2.0, 2.05}));
  Vector x = Vector::Zero(kStates);
  x[kY] = 1.0;
  x[kR] = p.r0;
  // In flight the push accelerates the centre of mass by F / M.
  EXPECT_DOUBLE_EQ(pushes.term(kHopperFlight, 1.01, x)[kXd], 75.0 / p.total_mass());
  EXPECT_DOUBLE_EQ(pushes.term(kHopperFlight, 2.01, x)[kXd], -125.0 / p.total_mass());
  EXPECT_EQ(pushes.term(kHopperFlight, 1.5, x).norm(), 0.0);
  EXPECT_THROW(HopperPaperPushes(p, NAN), std::invalid_argument);
}

// Lift-offs at 1 s and 3 s, 2 m and 6 m along: 2 m/s; a touchdown between.
TEST(HopperAnalysis, RunMetricsCountTheEventsAndMeasureTheLiftoffs) {
  Vector x0 = Vector::Zero(kStates);
  SimulationResult run;
  run.final_time = 4.0;
  run.completed_cycles = 2;
  auto event = [&](double t, int transition, double x, double y) {
    SimulationEvent e;
    e.time = t;
    e.transition = transition;
    e.state_after = Vector::Zero(kStates);
    e.state_after[kX] = x;
    e.state_after[kY] = y;
    e.state_after[kR] = 0.3;  // r, rd and x are not deviations at a lift-off
    return e;
  };
  run.events = {event(1.0, kHopperLiftoff, 2.0, 0.1), event(2.0, kHopperTouchdown, 4.0, 9.0),
                event(3.0, kHopperLiftoff, 6.0, -0.25)};
  const HopperRunMetrics m = MeasureHopperRun(run, x0);
  EXPECT_EQ(m.hops, 2);
  EXPECT_EQ(m.touchdowns, 1);
  EXPECT_EQ(m.liftoff_deviations, (std::vector<double>{0.1, 0.25}));
  EXPECT_DOUBLE_EQ(m.mean_speed, 2.0);
  EXPECT_TRUE(std::isnan(HopperMeanSpeed(run, 0.0, 2.0)));  // one lift-off only
  EXPECT_THROW(MeasureHopperRun(run, Vector::Zero(3)), std::invalid_argument);
}

TEST(HopperAnalysis, LiftoffRadiusIgnoresTheStatesFixedAtLiftoff) {
  Matrix M = 0.5 * Matrix::Identity(kStates, kStates);
  M(kX, kX) = M(kR, kR) = M(kRd, kRd) = 7.0;  // x advances; r and rd are set by the lift-off
  M(kY, kTh) = 0.3;
  EXPECT_NEAR(HopperLiftoffRadius(M), 0.5, 1e-12);
  M(kThd, kThd) = -0.9;
  EXPECT_NEAR(HopperLiftoffRadius(M), 0.9, 1e-12);
  EXPECT_THROW(HopperLiftoffRadius(Matrix::Identity(7, 7)), std::invalid_argument);
}

// The passive cycle (its nominal controls rolled out) with zero one-cycle gains.
HopperCycle PassiveCycle(TrajectoryEvaluator* evaluator) {
  HopperTaskParameters task;
  task.dt = 5e-3;
  HopperCycle c;
  c.problem = MakeHopperProblem({}, task);
  std::string error;
  EXPECT_TRUE(evaluator->Rollout(c.problem, NominalControls(c.problem), &c.trajectory, &error))
      << error;
  for (const Phase& phase : c.problem.phases)
    c.gains.emplace_back(phase.steps, Matrix::Zero(kControls, kStates));
  return c;
}

TEST(HopperAnalysis, DesignsGiveTheirPoliciesAndCycleMaps) {
  auto rk4 = MakeIntegrator("rk4");
  TrajectoryEvaluator evaluator(*rk4, 1);
  const HopperCycle cycle = PassiveCycle(&evaluator);
  HopperTaskParameters task;
  task.dt = 5e-3;
  const HopperController open =
      DesignHopperController(HopperFeedback::kOneCycle, cycle, task, &evaluator);
  EXPECT_EQ(open.max_gain, 0.0);
  EXPECT_EQ(open.policy.options().indexing, PolicyIndexing::kTimeSinceEvent);
  EXPECT_EQ(open.policy.options().past_end, PastPhaseEnd::kHold);
  EXPECT_EQ(open.policy.options().ignored_states, std::vector<int>{kX});
  EXPECT_EQ(open.policy.NextPhase(1), 0);
  // Unforced, the passive gait is not asymptotically stable: a radius of at least 1 in the
  // event-based model, and a different one with the switches at their instants.
  EXPECT_GE(open.event_based_radius, 1.0 - 1e-6);
  EXPECT_GT(std::abs(open.time_based_radius - open.event_based_radius), 1e-3);

  for (const HopperFeedback design : {HopperFeedback::kPeriodic, HopperFeedback::kPeriodicBryson}) {
    const HopperController c = DesignHopperController(design, cycle, task, &evaluator, true);
    EXPECT_TRUE(c.periodic.converged) << ToString(design) << ": " << c.periodic.BriefReport();
    EXPECT_LT(c.event_based_radius, 1.0) << ToString(design);
    EXPECT_TRUE(std::isnan(c.time_based_radius));
    EXPECT_EQ(c.policy.options().past_end, PastPhaseEnd::kExtrapolate);
    EXPECT_TRUE(c.policy.options().ignored_states.empty());  // feed_back_x
    EXPECT_GT(c.max_gain, 0.0);
  }
  EXPECT_EQ(ToString(HopperFeedback::kPeriodicBryson), "periodic_bryson");
  EXPECT_THROW(DesignHopperController(HopperFeedback::kOneCycle, cycle, task, nullptr),
               std::invalid_argument);
}

TEST(HopperAnalysis, ControllerRunsAreFiledByDesignCaseAndScale) {
  auto rk4 = MakeIntegrator("rk4");
  TrajectoryEvaluator evaluator(*rk4, 1);
  const HopperCycle cycle = PassiveCycle(&evaluator);
  HopperTaskParameters task;
  task.dt = 5e-3;
  HopperControllers controllers;
  controllers[HopperFeedback::kOneCycle]["passive"] =
      DesignHopperController(HopperFeedback::kOneCycle, cycle, task, &evaluator);
  HopperRunOptions options;
  options.multicycle_time = 1.0;
  options.push_time = 1.2;  // past the first push
  options.gain_scan_cases = {"passive"};
  options.gain_scales = {0.0, 2.0};
  options.push_scales = {0.5};
  const Vector x0 = cycle.problem.initial_state;
  const HopperRuns runs = RunHopperControllers(cycle.problem.system, {}, controllers, x0, options);
  const SimulationResult& multicycle = runs.multicycle.at(HopperFeedback::kOneCycle).at("passive");
  EXPECT_EQ(multicycle.termination, SimulationTermination::kTimeLimit) << multicycle.BriefReport();
  EXPECT_NEAR(multicycle.final_time, 1.0, 1e-12);
  EXPECT_GE(multicycle.completed_cycles, 2);  // about 0.49 s a cycle
  const SimulationResult& push = runs.push.at(HopperFeedback::kOneCycle).at("passive");
  EXPECT_NEAR(push.final_time, 1.2, 1e-12);
  // Zero gains: every gain scale is the same open loop.
  EXPECT_EQ(runs.gain_scan.at("passive").at(0.0).final_state,
            runs.gain_scan.at("passive").at(2.0).final_state);
  EXPECT_EQ(runs.gain_scan.at("passive").at(0.0).final_state, multicycle.final_state);
  // The push changes the run; half the push changes it less.
  const SimulationResult& half = runs.push_scan.at(HopperFeedback::kOneCycle).at("passive").at(0.5);
  EXPECT_NE(half.final_state, push.final_state);

  options.gain_scan_cases = {"other"};
  EXPECT_THROW(RunHopperControllers(cycle.problem.system, {}, controllers, x0, options),
               std::invalid_argument);
  options.gain_scan_cases.clear();
  options.push_time = 0.0;
  EXPECT_THROW(RunHopperControllers(cycle.problem.system, {}, controllers, x0, options),
               std::invalid_argument);
}

}  // namespace
}  // namespace multiphase
