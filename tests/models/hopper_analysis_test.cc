// The hopper's analyses: the paper's pushes, the measures of a run, its three feedback designs
// as cycle-design options, on the passive cycle (the open-loop map against the unforced one,
// periodic gains that stabilize it), and the study's batch of controller runs.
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

// The passive cycle (its nominal controls rolled out) with zero one-cycle gains.
NominalCycle PassiveCycle(TrajectoryEvaluator* evaluator) {
  HopperTaskParameters task;
  task.dt = 5e-3;
  NominalCycle c;
  c.problem = MakeHopperProblem({}, task);
  std::string error;
  EXPECT_TRUE(evaluator->Rollout(c.problem, NominalControls(c.problem), &c.trajectory, &error))
      << error;
  for (const Phase& phase : c.problem.phases)
    c.gains.emplace_back(phase.steps, Matrix::Zero(kControls, kStates));
  return c;
}

TEST(HopperAnalysis, CycleDesignsNameTheHoppersChoices) {
  HopperTaskParameters task;
  const CycleDesignOptions one = HopperCycleDesign(HopperFeedback::kOneCycle, task);
  EXPECT_EQ(one.feedback, CycleFeedback::kOneCycle);
  EXPECT_EQ(one.ignored_states, std::vector<int>{kX});
  EXPECT_EQ(one.free_states, (std::vector<int>{kY, kTh, kPhi, kXd, kYd, kThd, kPhid}));
  EXPECT_EQ(one.closing_transition, kHopperLiftoff);
  EXPECT_FALSE(one.running_cost);
  EXPECT_EQ(HopperCycleDesign(HopperFeedback::kPeriodic, task).feedback, CycleFeedback::kPeriodic);
  EXPECT_FALSE(HopperCycleDesign(HopperFeedback::kPeriodic, task).running_cost);
  EXPECT_TRUE(HopperCycleDesign(HopperFeedback::kPeriodicBryson, task).running_cost);
  EXPECT_TRUE(HopperCycleDesign(HopperFeedback::kOneCycle, task, true).ignored_states.empty());
  EXPECT_EQ(ToString(HopperFeedback::kPeriodicBryson), "periodic_bryson");
}

TEST(HopperAnalysis, DesignsGiveTheirPoliciesAndCycleMaps) {
  auto rk4 = MakeIntegrator("rk4");
  TrajectoryEvaluator evaluator(*rk4, 1);
  const NominalCycle cycle = PassiveCycle(&evaluator);
  HopperTaskParameters task;
  task.dt = 5e-3;
  const CycleController open =
      DesignCycleController(cycle, HopperCycleDesign(HopperFeedback::kOneCycle, task), &evaluator);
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
    const CycleController c =
        DesignCycleController(cycle, HopperCycleDesign(design, task, true), &evaluator);
    EXPECT_TRUE(c.periodic.converged) << ToString(design) << ": " << c.periodic.BriefReport();
    EXPECT_LT(c.event_based_radius, 1.0) << ToString(design);
    EXPECT_TRUE(std::isnan(c.time_based_radius));
    EXPECT_EQ(c.policy.options().past_end, PastPhaseEnd::kExtrapolate);
    EXPECT_TRUE(c.policy.options().ignored_states.empty());  // feed_back_x
    EXPECT_GT(c.max_gain, 0.0);
  }
}

TEST(HopperAnalysis, TheStudysRunsAreKeyedByDesignCaseScenarioAndScale) {
  auto rk4 = MakeIntegrator("rk4");
  TrajectoryEvaluator evaluator(*rk4, 1);
  const NominalCycle cycle = PassiveCycle(&evaluator);
  HopperTaskParameters task;
  task.dt = 5e-3;
  CycleControllers controllers;
  controllers["one_cycle"]["passive"] =
      DesignCycleController(cycle, HopperCycleDesign(HopperFeedback::kOneCycle, task), &evaluator);
  HopperRunOptions options;
  options.multicycle_time = 1.0;
  options.push_time = 1.2;  // past the first push
  options.gain_scan_cases = {"passive"};
  options.gain_scales = {0.0, 1.0, 2.0};  // 1: the base run, not repeated
  options.push_scales = {0.5};
  const Vector x0 = cycle.problem.initial_state;
  const PolicyBatch batch = MakeHopperRuns({}, controllers, x0, options);
  const std::vector<RunKey> keys = {{"one_cycle", "passive", kHopperMulticycle, 1.0},
                                    {"one_cycle", "passive", kHopperPush, 1.0},
                                    {"one_cycle", "passive", kHopperMulticycle, 0.0},
                                    {"one_cycle", "passive", kHopperMulticycle, 2.0},
                                    {"one_cycle", "passive", kHopperPush, 0.5}};
  EXPECT_EQ(batch.keys(), keys);
  const PolicyBatchResults runs = batch.Simulate(cycle.problem.system, 2);
  const SimulationResult& multicycle = runs.at(keys[0]);
  EXPECT_EQ(multicycle.termination, SimulationTermination::kTimeLimit) << multicycle.BriefReport();
  EXPECT_NEAR(multicycle.final_time, 1.0, 1e-12);
  EXPECT_GE(multicycle.completed_cycles, 2);  // about 0.49 s a cycle
  const SimulationResult& push = runs.at(keys[1]);
  EXPECT_NEAR(push.final_time, 1.2, 1e-12);
  // Zero gains: every gain scale is the same open loop.
  EXPECT_EQ(runs.at(keys[2]).final_state, runs.at(keys[3]).final_state);
  EXPECT_EQ(runs.at(keys[2]).final_state, multicycle.final_state);
  // The push changes the run; half the push changes it less.
  EXPECT_NE(runs.at(keys[4]).final_state, push.final_state);

  options.gain_scan_cases = {"other"};
  EXPECT_THROW(MakeHopperRuns({}, controllers, x0, options), std::invalid_argument);
  options.gain_scan_cases.clear();
  options.push_time = 0.0;
  EXPECT_THROW(MakeHopperRuns({}, controllers, x0, options), std::invalid_argument);
}

}  // namespace
}  // namespace multiphase
