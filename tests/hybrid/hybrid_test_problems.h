// Small hybrid problems shared by the hybrid and temporal tests.
#ifndef MULTIPHASE_TESTS_HYBRID_HYBRID_TEST_PROBLEMS_H_
#define MULTIPHASE_TESTS_HYBRID_HYBRID_TEST_PROBLEMS_H_

#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>

#include "hybrid/problem.h"
#include "models/test_models.h"

namespace multiphase {
namespace testing {

// A nonlinear jump: the velocity is damped by an angle-dependent factor.
struct PendulumImpact {
  template <typename T>
  void operator()(const T* x, T* y) const {
    using std::sin;
    y[0] = x[0];
    y[1] = (0.8 + 0.1 * sin(x[0])) * x[1];
  }
};

// Two pendulum phases with different damping, a nonlinear jump between them, a via point on
// the angle and a terminal target: a nonlinear problem with a nonlinear jump.
inline HybridProblem PendulumSwingProblem(int steps_per_phase = 100) {
  auto system = std::make_shared<HybridSystem>();
  Transition impact;
  impact.name = "impact";
  impact.jump = std::make_shared<AutoDiffJump<PendulumImpact, 2>>(PendulumImpact{});
  for (double damping : {0.1, 0.5}) {
    impact.to_mode =
        system->AddMode("damping " + std::to_string(damping),
                        std::make_shared<DampedPendulum>(DampedPendulumModel{9.81, damping, 1.0}));
  }
  system->AddTransition(impact);
  HybridProblem problem;
  problem.system = system;
  problem.initial_state = Eigen::Vector2d(0.0, 0.0);
  const auto effort =
      std::make_shared<QuadraticRunningCost>(0.01 * Matrix::Identity(2, 2), Vector::Zero(2),
                                             Matrix::Constant(1, 1, 0.05), Vector::Zero(1));
  for (int mode : {0, 1}) {
    Phase p;
    p.mode = mode;
    p.running_cost = effort;
    p.steps = steps_per_phase;
    p.duration = 1.0;
    problem.phases.push_back(p);
  }
  Switch s;
  s.via_cost = std::make_shared<QuadraticPointCost>(Eigen::Vector2d(100.0, 0.0).asDiagonal(),
                                                    Eigen::Vector2d(1.0, 0.0));
  problem.switches.push_back(s);
  problem.terminal_cost = std::make_shared<QuadraticPointCost>(
      Eigen::Vector2d(100.0, 10.0).asDiagonal(), Eigen::Vector2d(2.0, 0.0));
  return problem;
}

// Wraps a phase's dynamics and misbehaves as user code may: a wrong output size, a throw, or
// a NaN right-hand side as soon as the control leaves zero (so that the initial rollout and
// the linearization at u = 0 succeed, and every line-search trial fails).
class FaultyDynamics : public Dynamics {
 public:
  enum class Fault {
    kNone,
    kShortF,
    kLargeFx,
    kThrows,
    kNanAwayFromZeroControl,
    kNanBeyondUnitPosition,  // f is NaN where x[0] > 1 (a model with a singular region)
  };
  FaultyDynamics(std::shared_ptr<const Dynamics> inner, Fault fault)
      : inner_(std::move(inner)), fault_(fault) {}
  int state_size() const override { return inner_->state_size(); }
  int control_size() const override { return inner_->control_size(); }
  void Evaluate(const ConstVectorRef& x, const ConstVectorRef& u, Vector* f, Matrix* fx,
                Matrix* fu) const override {
    if (fault_ == Fault::kThrows) throw std::runtime_error("model exploded");
    inner_->Evaluate(x, u, f, fx, fu);
    if (fault_ == Fault::kShortF) f->resize(1);
    if (fault_ == Fault::kLargeFx && fx) fx->setZero(3, 3);
    if (fault_ == Fault::kNanAwayFromZeroControl && u.norm() > 0) f->setConstant(NAN);
    if (fault_ == Fault::kNanBeyondUnitPosition && x[0] > 1.0) f->setConstant(NAN);
  }

 private:
  std::shared_ptr<const Dynamics> inner_;
  Fault fault_;
};

// The problem with the dynamics of phase `phase`'s mode wrapped in FaultyDynamics (on a copy
// of the system, which becomes the problem's own).
inline HybridProblem WithFaultyDynamics(HybridProblem problem, int phase,
                                        FaultyDynamics::Fault fault) {
  auto system = std::make_shared<HybridSystem>(*problem.system);
  Mode& mode = system->modes[problem.phases[phase].mode];
  mode.dynamics = std::make_shared<FaultyDynamics>(mode.dynamics, fault);
  problem.system = system;
  return problem;
}

// The problem with switch `j`'s jump replaced (on a copy of the system): null is the identity.
inline HybridProblem WithJump(HybridProblem problem, int j, std::shared_ptr<const JumpMap> jump) {
  auto system = std::make_shared<HybridSystem>(*problem.system);
  system->transitions[problem.transition_index(j)].jump = std::move(jump);
  problem.system = system;
  return problem;
}

}  // namespace testing
}  // namespace multiphase

#endif  // MULTIPHASE_TESTS_HYBRID_HYBRID_TEST_PROBLEMS_H_
