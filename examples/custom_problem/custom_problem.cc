// A cart pushed against a wall and back: phase 1 drives it to the wall at x = 1, where it
// bounces (velocity reversed, restitution 0.8: a state jump), phase 2 brings it back to rest at
// the start. The system is described once, as a HybridSystem; the optimizer uses it with the
// impact at an instant (the impact instant and the return time are optimized with the force),
// then the event simulator runs the optimizer's feedback policy on the same system, where the
// bounce happens when the cart reaches the wall (the guard x - 1 rises through 0).
#include <cmath>
#include <cstdio>

#include "hybrid/event_simulator.h"
#include "hybrid/ilqr.h"
#include "integrators/integrator_factory.h"
#include "temporal/temporal_optimizer.h"

namespace mp = multiphase;

// x = [position, velocity], u = [force]; light viscous friction.
struct Cart {
  template <typename T>
  void operator()(const T* x, const T* u, T* xdot) const {
    xdot[0] = x[1];
    xdot[1] = u[0] - 0.1 * x[1];
  }
};

int main() {
  // The system, once: one mode (the cart) and one transition back into it (the bounce).
  auto system = std::make_shared<mp::HybridSystem>();
  system->AddMode("cart", std::make_shared<mp::AutoDiffDynamics<Cart, 2, 1>>(Cart{}));
  mp::Transition bounce;
  bounce.name = "bounce";
  bounce.guard = std::make_shared<mp::AffineGuard>(Eigen::Vector2d(1.0, 0.0), -1.0);  // x - 1
  bounce.direction = mp::CrossingDirection::kRising;
  bounce.jump = std::make_shared<mp::AffineJump>(Eigen::Vector2d(1.0, -0.8).asDiagonal(),
                                                 mp::Vector::Zero(2));
  const int bounce_index = system->AddTransition(bounce);

  // The problem on it: two phases of the cart's mode, the bounce between them, and the costs.
  const auto effort = std::make_shared<mp::QuadraticRunningCost>(
      mp::Matrix::Zero(2, 2), mp::Vector::Zero(2), mp::Matrix::Constant(1, 1, 0.01),
      mp::Vector::Zero(1));
  mp::HybridProblem problem;
  problem.system = system;
  problem.initial_state = Eigen::Vector2d(0.0, 0.0);
  for (const char* name : {"to the wall", "back"}) {
    mp::Phase phase;
    phase.name = name;
    phase.mode = 0;
    phase.running_cost = effort;
    phase.steps = 100;
    phase.duration = 1.0;
    phase.time_cost_weight = 0.5;  // a time cost makes the best durations finite
    phase.control_lower = mp::Vector::Constant(1, -5.0);
    phase.control_upper = mp::Vector::Constant(1, 5.0);
    problem.phases.push_back(phase);
  }
  mp::Switch impact;
  impact.transition = bounce_index;
  impact.via_cost = std::make_shared<mp::QuadraticPointCost>(  // reach the wall at x = 1
      Eigen::Vector2d(1000.0, 0.0).asDiagonal(), Eigen::Vector2d(1.0, 0.0));
  problem.switches.push_back(impact);
  problem.terminal_cost = std::make_shared<mp::QuadraticPointCost>(
      1000.0 * mp::Matrix::Identity(2, 2), Eigen::Vector2d(0.0, 0.0));

  // Optimize the force and the two durations.
  const auto integrator = mp::MakeIntegrator("cvodes_bdf");
  mp::TemporalOptimizer optimizer(*integrator);
  mp::TemporalSolution solution;
  const mp::TemporalSummary summary = optimizer.Solve(problem, nullptr, &solution);
  std::printf("%s\n", summary.BriefReport().c_str());
  if (!summary.IsSolutionUsable()) return 1;
  const mp::Vector T = solution.problem.switch_times();
  const mp::Vector& x_wall = solution.solution.trajectory.phases[0].x.back();
  std::printf("impact at %.4f s (x = %.4f, v = %.4f), back at rest at %.4f s, J = %.6f\n", T[0],
              x_wall[0], x_wall[1], T[1], solution.solution.cost());

  // Replay the optimizer's policy on the same system with event-based switching, from a start
  // 5 cm off: the second phase starts when the cart actually hits the wall.
  mp::PolicyOptions indexing;
  indexing.indexing = mp::PolicyIndexing::kTimeSinceEvent;
  const mp::Policy policy = solution.MakePolicy(indexing);  // of the problem solved
  mp::EventSimulatorOptions options;
  options.max_time = T[1];  // the nominal movement (past its end the last control is held)
  const mp::EventSimulator simulator(system, options);
  const mp::SimulationResult run = simulator.Simulate(Eigen::Vector2d(-0.05, 0.0), policy);
  std::printf("%s\n", run.BriefReport().c_str());
  if (run.events.size() != 1) return 1;
  std::printf("event-based: impact at %.4f s (v = %.4f), at %.4f s x = %.4f, v = %.4f\n",
              run.events[0].time, run.events[0].state_before[1], run.final_time, run.final_state[0],
              run.final_state[1]);
  return std::abs(x_wall[0] - 1.0) < 0.01 && std::abs(run.events[0].time - T[0]) < 0.05 &&
                 run.final_state.norm() < 0.05
             ? 0
             : 1;
}
