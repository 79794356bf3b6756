#include "models/brachiation.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "integrators/validation.h"

namespace multiphase {
namespace {

void CheckNonNegative(const std::string& what, double value) {
  if (!(value >= 0.0) || !std::isfinite(value)) {
    throw std::invalid_argument(what + " = " + FormatNumber(value) + ": must be >= 0 and finite");
  }
}

}  // namespace

void BrachiationLinkParameters::Validate(const std::string& what) const {
  CheckPositive(what + ".m1", m1);
  CheckPositive(what + ".m2", m2);
  CheckPositive(what + ".l1", l1);
  CheckPositive(what + ".l2", l2);
  CheckNonNegative(what + ".lc1", lc1);
  CheckNonNegative(what + ".lc2", lc2);
  CheckPositive(what + ".I1", I1);
  CheckPositive(what + ".I2", I2);
}

void MaccepaParameters::Validate(const std::string& what) const {
  CheckNonNegative(what + ".kappa", kappa);
  CheckPositive(what + ".B", B);
  CheckPositive(what + ".C", C);
  if (!(C > B)) {
    throw std::invalid_argument(what + ".C = " + FormatNumber(C) + ": must be > B = " +
                                FormatNumber(B) + " (else gamma = 0 at qm1 = q2)");
  }
  CheckNonNegative(what + ".r_d", r_d);
  CheckNonNegative(what + ".l0", l0);
  // A little slack for l0 = C - B written as a rounded number.
  if (l0 > (C - B) * (1.0 + 1e-12)) {
    throw std::invalid_argument(what + ".l0 = " + FormatNumber(l0) +
                                ": must be <= C - B = " + FormatNumber(C - B) +
                                " (the model has no slack spring: F must stay >= 0)");
  }
}

const BrachiationLinkParameters& BrachiationParameters::links(int mode) const {
  if (mode == 1) return mode1;
  if (mode == 2) return mode2;
  throw std::invalid_argument("brachiation mode = " + std::to_string(mode) + ": expected 1 or 2");
}

void BrachiationParameters::Validate() const {
  const std::string name = "BrachiationParameters";
  mode1.Validate(name + ".mode1");
  mode2.Validate(name + ".mode2");
  for (int i = 0; i < 2; ++i) {
    const std::string index = "[" + std::to_string(i) + "]";
    CheckNonNegative(name + ".damping" + index, damping[i]);
    CheckPositive(name + ".servo_bandwidth" + index, servo_bandwidth[i]);
    CheckFinite(name + ".command_lower" + index, command_lower[i]);
    CheckFinite(name + ".command_upper" + index, command_upper[i]);
    if (command_lower[i] > command_upper[i]) {
      throw std::invalid_argument(name + ".command_lower" + index + " = " +
                                  FormatNumber(command_lower[i]) + ": must be <= command_upper" +
                                  index + " = " + FormatNumber(command_upper[i]));
    }
  }
  CheckNonNegative(name + ".gravity", gravity);
  maccepa.Validate(name + ".maccepa");
}

void BrachiationTaskParameters::Validate() const {
  const std::string name = "BrachiationTaskParameters";
  if (bar_distances.empty()) {
    throw std::invalid_argument(name + ".bar_distances is empty: expected one per phase");
  }
  CheckSize(name + ".durations", static_cast<Eigen::Index>(durations.size()),
            static_cast<Eigen::Index>(bar_distances.size()));
  for (size_t j = 0; j < bar_distances.size(); ++j) {
    const std::string index = "[" + std::to_string(j) + "]";
    CheckPositive(name + ".bar_distances" + index, bar_distances[j]);
    CheckPositive(name + ".durations" + index, durations[j]);
  }
  CheckPositive(name + ".step", step);
  for (int i = 0; i < 2; ++i) CheckNonNegative(name + ".R1[" + std::to_string(i) + "]", R1[i]);
  CheckNonNegative(name + ".R2", R2);
  for (int i = 0; i < 4; ++i) {
    const std::string index = "[" + std::to_string(i) + "]";
    CheckNonNegative(name + ".via_weights" + index, via_weights[i]);
    CheckNonNegative(name + ".terminal_weights" + index, terminal_weights[i]);
  }
  CheckFinite(name + ".time_weight", time_weight);
  CheckSize(name + ".initial_state", initial_state.size(), 8);
  CheckFinite(name + ".initial_state", initial_state);
}

BrachiationModel::BrachiationModel(const BrachiationParameters& parameters, int mode)
    : parameters_(parameters), links_(parameters.links(mode)), mode_(mode) {
  parameters_.Validate();
}

std::shared_ptr<const BrachiationDynamics> MakeBrachiationDynamics(
    const BrachiationParameters& parameters, int mode) {
  return std::make_shared<const BrachiationDynamics>(BrachiationModel(parameters, mode));
}

Matrix BrachiationJumpMatrix() {
  Matrix Gamma = Matrix::Zero(8, 8);
  Gamma(0, 0) = 1.0;  // Gamma_1 = [[1, 1], [0, -1]] on q
  Gamma(0, 1) = 1.0;
  Gamma(1, 1) = -1.0;
  // Gamma_2 = 0 on qd: the grasp stops the links.
  Gamma(4, 4) = -1.0;  // Gamma_3 = diag(-1, 1) on qm
  Gamma(5, 5) = 1.0;
  Gamma(6, 6) = -1.0;  // Gamma_4 = diag(-1, 1) on qm_d
  Gamma(7, 7) = 1.0;
  return Gamma;
}

Vector BrachiationJumpOffset() {
  Vector gamma = Vector::Zero(8);
  gamma[0] = -M_PI;
  return gamma;
}

std::shared_ptr<const AffineJump> MakeBrachiationGraspJump() {
  return std::make_shared<const AffineJump>(BrachiationJumpMatrix(), BrachiationJumpOffset());
}

std::shared_ptr<const BrachiationEffortCost> MakeBrachiationEffortCost(
    const BrachiationParameters& parameters, const BrachiationTaskParameters& task) {
  parameters.Validate();
  task.Validate();
  return std::make_shared<const BrachiationEffortCost>(
      BrachiationEffortResidual{parameters.maccepa},
      BrachiationEffortCost::Weights(task.R1[0], task.R1[1], task.R2));
}

std::shared_ptr<const GripperTargetCost> MakeGripperTargetCost(
    const BrachiationLinkParameters& links, double distance, const Eigen::Vector4d& weights) {
  links.Validate("gripper target cost links");
  CheckFinite("gripper target distance", distance);
  return std::make_shared<const GripperTargetCost>(GripperTargetResidual{links, distance}, weights);
}

std::shared_ptr<const HybridSystem> MakeBrachiationSystem(const BrachiationParameters& parameters) {
  parameters.Validate();
  auto system = std::make_shared<HybridSystem>();
  system->AddMode("mode 1", MakeBrachiationDynamics(parameters, 1));
  system->AddMode("mode 2", MakeBrachiationDynamics(parameters, 2));
  const auto jump = MakeBrachiationGraspJump();
  for (const int from : {0, 1}) {
    Transition grasp;
    grasp.name = "grasp in mode " + std::to_string(from + 1);
    grasp.from_mode = from;
    grasp.to_mode = 1 - from;
    grasp.jump = jump;
    system->AddTransition(grasp);
  }
  system->Validate();
  return system;
}

HybridProblem MakeBrachiationProblem(const BrachiationParameters& parameters,
                                     const BrachiationTaskParameters& task) {
  parameters.Validate();
  task.Validate();
  const int phases = static_cast<int>(task.bar_distances.size());
  const auto running_cost = MakeBrachiationEffortCost(parameters, task);
  const Vector lower = parameters.command_lower, upper = parameters.command_upper;

  HybridProblem problem;
  problem.system = MakeBrachiationSystem(parameters);
  problem.initial_state = task.initial_state;
  problem.initial_time = 0.0;
  for (int j = 0; j < phases; ++j) {
    const int mode = j % 2 == 0 ? 1 : 2;
    Phase phase;
    phase.name = j == 0 ? "swing-up" : "swing " + std::to_string(j + 1);
    phase.mode = mode - 1;
    phase.running_cost = running_cost;
    phase.duration = task.durations[j];
    phase.steps = std::max(1, static_cast<int>(std::lround(task.durations[j] / task.step)));
    // The paper's w_T T_1 with T_0 = 0: the swing-up's duration.
    phase.time_cost_weight = j == 0 ? task.time_weight : 0.0;
    phase.control_lower = lower;
    phase.control_upper = upper;
    phase.nominal_control = Vector::Zero(2).cwiseMax(lower).cwiseMin(upper);
    problem.phases.push_back(phase);

    const auto target =
        MakeGripperTargetCost(parameters.links(mode), task.bar_distances[j],
                              j + 1 < phases ? task.via_weights : task.terminal_weights);
    if (j + 1 < phases) {
      problem.switches.push_back(Switch{mode - 1, target});  // via cost on the pre-grasp state
    } else {
      problem.terminal_cost = target;
    }
  }
  problem.Validate();
  return problem;
}

std::vector<double> BrachiationBarErrors(const BrachiationParameters& parameters,
                                         const BrachiationTaskParameters& task,
                                         const Trajectory& trajectory) {
  const size_t phases = trajectory.phases.size();
  if (phases > task.bar_distances.size()) {
    throw std::invalid_argument("BrachiationBarErrors: the trajectory has " +
                                std::to_string(phases) + " phases, the task " +
                                std::to_string(task.bar_distances.size()) + " bars");
  }
  std::vector<double> errors;
  errors.reserve(phases);
  for (size_t j = 0; j < phases; ++j) {
    double r[2];
    GripperPosition(parameters.links(j % 2 == 0 ? 1 : 2), trajectory.phases[j].x.back().data(), r);
    errors.push_back(std::hypot(r[0] - task.bar_distances[j], r[1]));
  }
  return errors;
}

std::vector<Vector> BrachiationGuessControls(const Phase& phase, int index, const Vector& start,
                                             const BrachiationFirstGuess& guess) {
  CheckSize("brachiation guess start state", start.size(), 8);
  std::vector<Vector> u(phase.steps);
  const double h = phase.step_length();
  for (int k = 0; k < phase.steps; ++k) {
    const double t = k * h;
    Vector v(2);
    if (index == 0) {
      v << guess.pump_amplitude * std::sin(guess.pump_frequency * t), guess.pump_pretension;
    } else {
      v << start[4] * std::cos(M_PI * t / phase.duration), start[5];
    }
    u[k] = ClampToBounds(phase, v);
  }
  return u;
}

BrachiationSolverSettings::BrachiationSolverSettings() {
  ilqr.max_iterations = 300;
  ilqr.step_size_factor = 0.3;
  ilqr.min_step_size = 0.09;
  ilqr.regularization_factor = 2.0;
  ilqr.min_regularization = 1e-3;
  ilqr.function_tolerance = 3e-6;
  ilqr.expected_reduction_tolerance = 1e-9;
  temporal.method = TemporalMethod::kGradientDescent;
  temporal.max_iterations = 40;
  temporal.gradient_tolerance = 1e-2;
  temporal.function_tolerance = 1e-6;
  temporal.learning_rate = 5e-3;
}

TemporalOptions BrachiationSolverSettings::TimeOptimization(int phase_count) const {
  TemporalOptions o = temporal;
  o.inner = ilqr;
  if (o.method == TemporalMethod::kLbfgs)
    o.lower_durations = Vector::Constant(phase_count, min_duration);
  return o;
}

}  // namespace multiphase
