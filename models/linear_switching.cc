#include "models/linear_switching.h"

#include <cmath>

namespace multiphase {

Vector LinearOscillatorFlow(double stiffness, const Vector& x0, double u, double t) {
  CheckPositive("stiffness", stiffness);
  CheckSize("x0", x0.size(), 2);
  const double w = std::sqrt(stiffness);
  const double offset = u / stiffness;  // the equilibrium under constant u
  const double c = std::cos(w * t), s = std::sin(w * t);
  Vector x(2);
  x[0] = offset + (x0[0] - offset) * c + x0[1] / w * s;
  x[1] = -(x0[0] - offset) * w * s + x0[1] * c;
  return x;
}

void LinearSwitchingParameters::Validate() const {
  for (int i = 0; i < 3; ++i) CheckPositive("stiffness[" + std::to_string(i) + "]", stiffness[i]);
  for (int i = 0; i < 3; ++i) CheckPositive("durations[" + std::to_string(i) + "]", durations[i]);
  CheckPositive("step", step);
  CheckSize("initial_state", initial_state.size(), 2);
  CheckSize("final_target", final_target.size(), 2);
  CheckFinite("initial_state", initial_state);
  CheckFinite("final_target", final_target);
  CheckPositive("control_weight", control_weight);
  for (double w : {via_weight, final_weight}) {
    CheckFinite("weight", w);
    if (w < 0) throw std::invalid_argument("weight = " + FormatNumber(w) + ": must be >= 0");
  }
}

std::shared_ptr<const HybridSystem> MakeLinearSwitchingSystem(const LinearSwitchingParameters& p) {
  p.Validate();
  auto system = std::make_shared<HybridSystem>();
  for (int j = 0; j < 3; ++j) {
    system->AddMode("mode " + std::to_string(j + 1),
                    std::make_shared<LinearOscillator>(LinearOscillatorModel{p.stiffness[j]}));
  }
  const Matrix Gamma = Eigen::Vector2d(p.jump_diagonal[0], p.jump_diagonal[1]).asDiagonal();
  const auto jump = std::make_shared<AffineJump>(Gamma, Vector::Zero(2));
  for (int j = 0; j < 2; ++j) {
    Transition t;
    t.name = "switch " + std::to_string(j + 1);
    t.from_mode = j;
    t.to_mode = j + 1;
    t.jump = jump;
    system->AddTransition(t);
  }
  system->Validate();
  return system;
}

HybridProblem MakeLinearSwitchingProblem(const LinearSwitchingParameters& p) {
  p.Validate();
  HybridProblem problem;
  problem.system = MakeLinearSwitchingSystem(p);
  problem.initial_state = p.initial_state;
  const auto effort = std::make_shared<QuadraticRunningCost>(
      Matrix::Zero(2, 2), Vector::Zero(2), Matrix::Constant(1, 1, p.control_weight),
      Vector::Zero(1));
  for (int j = 0; j < 3; ++j) {
    Phase phase;
    phase.name = "mode " + std::to_string(j + 1);
    phase.mode = j;
    phase.running_cost = effort;
    phase.duration = p.durations[j];
    phase.steps = std::max(1, static_cast<int>(std::lround(p.durations[j] / p.step)));
    problem.phases.push_back(phase);
  }
  const Matrix via_Q = Eigen::Vector2d(p.via_weight, 0.0).asDiagonal();  // velocity free
  for (int j = 0; j < 2; ++j) {
    Switch s;
    s.transition = j;
    s.via_cost = std::make_shared<QuadraticPointCost>(via_Q, Eigen::Vector2d(p.via_targets[j], 0));
    problem.switches.push_back(s);
  }
  problem.terminal_cost =
      std::make_shared<QuadraticPointCost>(p.final_weight * Matrix::Identity(2, 2), p.final_target);
  problem.Validate();
  return problem;
}

LinearSwitchingSolverSettings::LinearSwitchingSolverSettings() {
  descent.method = TemporalMethod::kGradientDescent;
  descent.learning_rate = 3e-3;
  descent.function_tolerance = 1e-6;
  descent.max_iterations = 3000;
  lbfgs.method = TemporalMethod::kLbfgs;
}

TemporalOptions LinearSwitchingSolverSettings::TimeOptimization(TemporalMethod method) const {
  TemporalOptions o = method == TemporalMethod::kGradientDescent ? descent : lbfgs;
  o.inner = ilqr;
  return o;
}

}  // namespace multiphase
