// The README's cart hitting a spring wall (k = 1000 N/m): one functor for the extension module
// (cart_model.cc) and the C++ program (cart_wall_timing.cc), and the three-phase problem the
// C++ program solves, the same as cart_wall.py builds from Python.
#ifndef CART_WALL_H_
#define CART_WALL_H_

#include <memory>

#include "hybrid/guard.h"
#include "hybrid/hybrid_system.h"
#include "hybrid/point_costs.h"
#include "hybrid/problem.h"
#include "integrators/autodiff.h"

// A unit mass pushed by u: x0' = x1, x1' = u - stiffness (x0 - wall); stiffness 0 off the wall.
struct CartOnSpringWall {
  double stiffness = 0.0;  // N/m
  double wall = 1.0;       // m

  template <typename T>
  void operator()(const T* x, const T* u, T* xdot) const {
    xdot[0] = x[1];
    xdot[1] = u[0] - stiffness * (x[0] - wall);
  }
};
using CartOnSpringWallDynamics = multiphase::AutoDiffDynamics<CartOnSpringWall, 2, 1>;

// From rest at 0 to the wall, 0.1 s against it, back to rest at 0: every number here is also in
// cart_wall.py's make_problem.
inline multiphase::HybridProblem MakeCartWallProblem(double stiffness = 1000.0) {
  namespace mp = multiphase;
  auto system = std::make_shared<mp::HybridSystem>();
  system->AddMode("free", std::make_shared<CartOnSpringWallDynamics>(CartOnSpringWall{0.0, 1.0}));
  system->AddMode("wall",
                  std::make_shared<CartOnSpringWallDynamics>(CartOnSpringWall{stiffness, 1.0}));
  for (int from = 0; from < 2; ++from) {
    mp::Transition t;
    t.from_mode = from;
    t.to_mode = 1 - from;
    t.guard = std::make_shared<mp::AffineGuard>(Eigen::Vector2d(1, 0), -1.0);  // x - wall
    t.direction = from == 0 ? mp::CrossingDirection::kRising : mp::CrossingDirection::kFalling;
    system->AddTransition(t);
  }
  mp::HybridProblem problem;
  problem.system = system;
  problem.initial_state = Eigen::Vector2d(0.0, 0.0);
  const auto effort = std::make_shared<mp::QuadraticRunningCost>(
      mp::Matrix::Zero(2, 2), mp::Vector::Zero(2), 0.01 * mp::Matrix::Identity(1, 1),
      mp::Vector::Zero(1));
  const int modes[3] = {0, 1, 0}, steps[3] = {60, 20, 70};
  const double durations[3] = {0.6, 0.1, 0.7};
  for (int j = 0; j < 3; ++j) {
    mp::Phase phase;
    phase.mode = modes[j];
    phase.running_cost = effort;
    phase.steps = steps[j];
    phase.duration = durations[j];
    phase.time_cost_weight = 0.1;
    phase.control_lower = mp::Vector::Constant(1, -20.0);
    phase.control_upper = mp::Vector::Constant(1, 20.0);
    problem.phases.push_back(phase);
  }
  for (int k = 0; k < 2; ++k) {
    mp::Switch s;
    s.transition = k;
    s.via_cost = std::make_shared<mp::QuadraticPointCost>(Eigen::Vector2d(1e3, 0.0).asDiagonal(),
                                                          Eigen::Vector2d(1.0, 0.0));
    problem.switches.push_back(s);
  }
  problem.terminal_cost = std::make_shared<mp::QuadraticPointCost>(1e3 * mp::Matrix::Identity(2, 2),
                                                                   mp::Vector::Zero(2));
  return problem;
}

#endif  // CART_WALL_H_
