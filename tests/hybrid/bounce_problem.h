// A point mass bouncing on the ground, the tests' smallest cycle on event-based dynamics: one
// flight mode split into equal phases by identity switches, closed by the landing guard y = 0
// and the bounce v -> -v (periodic_gains_test, cycle_design_test).
#ifndef MULTIPHASE_TESTS_HYBRID_BOUNCE_PROBLEM_H_
#define MULTIPHASE_TESTS_HYBRID_BOUNCE_PROBLEM_H_

#include <memory>

#include "hybrid/guard.h"
#include "hybrid/hybrid_system.h"
#include "hybrid/jumps.h"
#include "hybrid/point_costs.h"
#include "hybrid/problem.h"

namespace multiphase {
namespace testing {

// A point mass in vertical flight, x = (y, v), xdot = (v, u - gravity).
class VerticalFlight : public Dynamics {
 public:
  explicit VerticalFlight(double gravity) : gravity_(gravity) {}
  int state_size() const override { return 2; }
  int control_size() const override { return 1; }
  void Evaluate(const ConstVectorRef& x, const ConstVectorRef& u, Vector* f, Matrix* fx,
                Matrix* fu) const override {
    *f = Eigen::Vector2d(x[1], u[0] - gravity_);
    if (fx) *fx = (Matrix(2, 2) << 0, 1, 0, 0).finished();
    if (fu) *fu = Eigen::Vector2d(0, 1);
  }

 private:
  double gravity_;
};

inline constexpr double kGravity = 9.81;
inline constexpr double kLaunchSpeed = 2.0;

// One bounce: launched from y = 0 at kLaunchSpeed, unforced, landing after 2 v0 / g; a
// terminal cost on the landing speed and a control cost. `phases` splits the flight into
// that many equal phases joined by identity switches.
inline HybridProblem BounceProblem(int phases, int steps_per_phase, double gravity = kGravity) {
  auto system = std::make_shared<HybridSystem>();
  system->AddMode("flight", std::make_shared<VerticalFlight>(gravity));
  system->AddTransition(Transition{});  // 0: the identity from flight into flight, at an instant
  Transition bounce;                    // 1: landing on y = 0, v -> -v
  bounce.guard = std::make_shared<AffineGuard>(Eigen::Vector2d(1.0, 0.0), 0.0);
  bounce.direction = CrossingDirection::kFalling;
  bounce.jump =
      std::make_shared<AffineJump>(Eigen::Vector2d(1.0, -1.0).asDiagonal(), Vector::Zero(2));
  system->AddTransition(bounce);
  HybridProblem problem;
  problem.system = system;
  problem.initial_state = Eigen::Vector2d(0.0, kLaunchSpeed);
  const double flight = 2.0 * kLaunchSpeed / kGravity;
  for (int j = 0; j < phases; ++j) {
    Phase p;
    p.running_cost = std::make_shared<QuadraticRunningCost>(
        Matrix::Zero(2, 2), Vector::Zero(2), Matrix::Constant(1, 1, 0.1), Vector::Zero(1));
    p.steps = steps_per_phase;
    p.duration = flight / phases;
    problem.phases.push_back(p);
  }
  problem.switches.resize(phases - 1);
  for (Switch& s : problem.switches) s.transition = 0;
  problem.terminal_cost = std::make_shared<QuadraticPointCost>(
      Eigen::Vector2d(0.0, 1.0).asDiagonal(), Eigen::Vector2d(0.0, -kLaunchSpeed));
  return problem;
}

}  // namespace testing
}  // namespace multiphase

#endif  // MULTIPHASE_TESTS_HYBRID_BOUNCE_PROBLEM_H_
