// A cart pushed against a wall and back: phase 1 drives it to the wall, where it bounces
// (velocity reversed, restitution 0.8: a state jump), phase 2 brings it back to rest at the
// start. The impact instant and the return time are optimized together with the force.
#include <cstdio>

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
  const auto cart = std::make_shared<mp::AutoDiffDynamics<Cart, 2, 1>>(Cart{});
  const auto effort = std::make_shared<mp::QuadraticRunningCost>(
      mp::Matrix::Zero(2, 2), mp::Vector::Zero(2), mp::Matrix::Constant(1, 1, 0.01),
      mp::Vector::Zero(1));

  // The system: one mode (the cart), one transition (the bounce, back into the same mode).
  auto system = std::make_shared<mp::HybridSystem>();
  system->AddMode("cart", cart);
  mp::Transition bounce;
  bounce.name = "bounce";
  bounce.jump = std::make_shared<mp::AffineJump>(Eigen::Vector2d(1.0, -0.8).asDiagonal(),
                                                 mp::Vector::Zero(2));
  system->AddTransition(bounce);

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
  impact.transition = 0;
  impact.via_cost = std::make_shared<mp::QuadraticPointCost>(  // reach the wall at x = 1
      Eigen::Vector2d(1000.0, 0.0).asDiagonal(), Eigen::Vector2d(1.0, 0.0));
  problem.switches.push_back(impact);
  problem.terminal_cost = std::make_shared<mp::QuadraticPointCost>(
      1000.0 * mp::Matrix::Identity(2, 2), Eigen::Vector2d(0.0, 0.0));

  const auto integrator = mp::MakeIntegrator("cvodes_bdf");
  mp::TemporalOptimizer optimizer(*integrator);
  mp::TemporalSolution solution;
  const mp::TemporalSummary summary = optimizer.Solve(problem, nullptr, &solution);
  std::printf("%s\n", summary.BriefReport().c_str());
  const mp::Vector T = solution.problem.switch_times();
  const mp::Vector& x_wall = solution.solution.trajectory.phases[0].x.back();
  std::printf("impact at %.4f s (x = %.4f, v = %.4f), back at rest at %.4f s, J = %.6f\n", T[0],
              x_wall[0], x_wall[1], T[1], solution.solution.cost());
  return summary.IsSolutionUsable() && std::abs(x_wall[0] - 1.0) < 0.01 ? 0 : 1;
}
