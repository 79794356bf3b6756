// HybridSystem: its validation messages, the transition graph queries and the labels; and one
// system (a cart bouncing off a wall) used both by the time optimization and, with the
// optimizer's policy, by the event simulator.
#include "hybrid/hybrid_system.h"

#include <gtest/gtest.h>

#include <memory>
#include <stdexcept>
#include <string>

#include "hybrid/event_simulator.h"
#include "integrators/integrator_factory.h"
#include "models/test_models.h"
#include "temporal/temporal_optimizer.h"

namespace multiphase {
namespace {

// A damped pendulum (2 states) that stops into a 1-state decay.
struct Decay {  // z' = -z + u
  template <typename T>
  void operator()(const T* x, const T* u, T* xdot) const {
    xdot[0] = -x[0] + u[0];
  }
};

HybridSystem TwoModes() {
  HybridSystem system;
  system.AddMode("swing", std::make_shared<DampedPendulum>(DampedPendulumModel{9.81, 0.1, 1.0}));
  system.AddMode("rest", std::make_shared<AutoDiffDynamics<Decay, 1, 1>>(Decay{}));
  Transition stop;
  stop.name = "stop";
  stop.from_mode = 0;
  stop.to_mode = 1;
  stop.guard = std::make_shared<AffineGuard>(Eigen::Vector2d(1.0, 0.0), 0.0);
  stop.jump = std::make_shared<AffineJump>(Eigen::RowVector2d(0.0, 1.0), Vector::Zero(1));
  system.AddTransition(stop);
  return system;
}

void ExpectInvalid(const HybridSystem& system, const std::string& message) {
  try {
    system.Validate();
    ADD_FAILURE() << "expected std::invalid_argument: " << message;
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), message);
  }
}

TEST(HybridSystem, AddReturnsIndicesAndTheGraphIsQueried) {
  HybridSystem system = TwoModes();
  EXPECT_NO_THROW(system.Validate());
  EXPECT_EQ(system.mode_count(), 2);
  Transition back;
  back.from_mode = 1;
  back.to_mode = 0;
  back.jump = std::make_shared<AffineJump>(Eigen::Vector2d(1.0, 0.0), Vector::Zero(2));
  EXPECT_EQ(system.AddTransition(back), 1);
  EXPECT_NO_THROW(system.Validate());  // no guard: allowed (a switch at an instant)
  EXPECT_EQ(system.TransitionsFrom(0), std::vector<int>{0});
  EXPECT_EQ(system.TransitionsFrom(1), std::vector<int>{1});
  EXPECT_EQ(system.FindTransition(1, 0), 1);
  EXPECT_EQ(system.ModeLabel(1), "mode 1 (rest)");
  EXPECT_EQ(system.TransitionLabel(0), "transition 0 (stop)");
  EXPECT_EQ(system.TransitionLabel(1), "transition 1");
  EXPECT_EQ(system.ModeLabel(7), "mode 7");  // labels do not check the index
}

TEST(HybridSystem, FindTransitionThrowsOnNoneAndOnSeveral) {
  HybridSystem system = TwoModes();
  try {
    system.FindTransition(1, 0);
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(),
                 "hybrid system has no transition from mode 1 (rest) to mode 0 (swing): "
                 "expected one");
  }
  system.AddTransition(system.transitions[0]);
  EXPECT_THROW(system.FindTransition(0, 1), std::invalid_argument);
}

TEST(HybridSystem, RejectsEachKindOfBadInput) {
  ExpectInvalid(HybridSystem{}, "hybrid system has no modes: expected at least 1");
  HybridSystem s = TwoModes();
  s.modes[1].dynamics = nullptr;
  ExpectInvalid(s, "mode 1 (rest) has no dynamics");
  s = TwoModes();
  s.transitions[0].to_mode = 2;
  ExpectInvalid(s, "transition 0 (stop) to_mode = 2: expected in [0, 1]");
  s = TwoModes();
  s.transitions[0].from_mode = -1;
  ExpectInvalid(s, "transition 0 (stop) from_mode = -1: expected in [0, 1]");
  s = TwoModes();
  s.transitions[0].guard = std::make_shared<AffineGuard>(Vector::Ones(3), 0.0);
  ExpectInvalid(s, "transition 0 (stop) guard state size has size 3: expected 2");
  s = TwoModes();
  s.transitions[0].jump = std::make_shared<AffineJump>(AffineJump::Identity(2));
  ExpectInvalid(s, "transition 0 (stop) jump output size has size 2: expected 1");
  s = TwoModes();
  s.transitions[0].jump = nullptr;
  ExpectInvalid(s, "transition 0 (stop) (identity jump) state size after has size 1: expected 2");
}

// x = [position, velocity], u = [force], light friction.
struct Cart {
  template <typename T>
  void operator()(const T* x, const T* u, T* xdot) const {
    xdot[0] = x[1];
    xdot[1] = u[0] - 0.1 * x[1];
  }
};

// The system is built once. The problem (to the wall at x = 1, bounce with restitution 0.8,
// back to rest at 0) refers to its mode and transition; the optimizer switches at instants,
// the simulator when the guard x - 1 rises through 0, and both jump by the same map.
TEST(HybridSystem, OneSystemServesTheOptimizerAndTheEventSimulator) {
  auto system = std::make_shared<HybridSystem>();
  system->AddMode("cart", std::make_shared<AutoDiffDynamics<Cart, 2, 1>>(Cart{}));
  Transition bounce;
  bounce.name = "bounce";
  bounce.guard = std::make_shared<AffineGuard>(Eigen::Vector2d(1.0, 0.0), -1.0);
  bounce.direction = CrossingDirection::kRising;
  bounce.jump =
      std::make_shared<AffineJump>(Eigen::Vector2d(1.0, -0.8).asDiagonal(), Vector::Zero(2));
  system->AddTransition(bounce);

  HybridProblem problem;
  problem.system = system;
  problem.initial_state = Eigen::Vector2d(0.0, 0.0);
  for (int j = 0; j < 2; ++j) {
    Phase phase;
    phase.running_cost = std::make_shared<QuadraticRunningCost>(
        Matrix::Zero(2, 2), Vector::Zero(2), Matrix::Constant(1, 1, 0.01), Vector::Zero(1));
    phase.steps = 50;
    phase.duration = 1.0;
    phase.time_cost_weight = 0.5;
    phase.control_lower = Vector::Constant(1, -5.0);
    phase.control_upper = Vector::Constant(1, 5.0);
    problem.phases.push_back(phase);
  }
  Switch impact;
  impact.via_cost = std::make_shared<QuadraticPointCost>(Eigen::Vector2d(1000.0, 0.0).asDiagonal(),
                                                         Eigen::Vector2d(1.0, 0.0));
  problem.switches.push_back(impact);
  problem.terminal_cost =
      std::make_shared<QuadraticPointCost>(1000.0 * Matrix::Identity(2, 2), Vector::Zero(2));

  auto rk4 = MakeIntegrator("rk4");
  TemporalOptimizer optimizer(*rk4);
  TemporalSolution solution;
  const TemporalSummary summary = optimizer.Solve(problem, nullptr, &solution);
  ASSERT_EQ(summary.termination, TemporalTermination::kConvergence) << summary.BriefReport();
  const Vector T = solution.problem.switch_times();
  const Trajectory& optimal = solution.solution.trajectory;
  ASSERT_NEAR(optimal.phases[0].x.back()[0], 1.0, 1e-3);  // at the wall at T_1

  PolicyOptions by_events;
  by_events.indexing = PolicyIndexing::kTimeSinceEvent;
  const Policy policy = solution.solution.MakePolicy(solution.problem, by_events);
  EventSimulatorOptions options;
  options.max_time = T[1];
  const EventSimulator simulator(system, options);

  // From the optimized start: the bounce fires where and when the optimizer put the switch,
  // and the run ends where the optimized one does (RK4's step error only).
  const SimulationResult nominal = simulator.Simulate(problem.initial_state, policy);
  ASSERT_EQ(nominal.termination, SimulationTermination::kTimeLimit) << nominal.BriefReport();
  ASSERT_EQ(nominal.events.size(), 1u);
  EXPECT_NEAR(nominal.events[0].time, T[0], 5e-4);
  EXPECT_NEAR(nominal.events[0].state_before[1], optimal.phases[0].x.back()[1], 2e-3);
  EXPECT_LT((nominal.final_state - optimal.final_state()).norm(), 2e-3)
      << nominal.final_state.transpose() << " against " << optimal.final_state().transpose();

  // From a start 5 cm off, the policy's feedback still brings the cart back to rest; its
  // feedforward alone does not.
  const Vector off = Eigen::Vector2d(-0.05, 0.0);
  const SimulationResult closed = simulator.Simulate(off, policy);
  PolicyOptions open_loop = by_events;
  open_loop.feedback_scale = 0.0;
  Policy feedforward = policy;
  feedforward.set_options(open_loop);
  const SimulationResult open = simulator.Simulate(off, feedforward);
  ASSERT_EQ(closed.events.size(), 1u);
  EXPECT_LT(closed.final_state.norm(), 3e-3) << closed.final_state.transpose();
  EXPECT_GT(open.final_state.norm(), 0.05) << open.final_state.transpose();
}

}  // namespace
}  // namespace multiphase
