#include "models/servo_joint.h"

#include <stdexcept>
#include <string>

namespace multiphase {

void ServoJointParameters::Validate() const {
  CheckPositive("servo_bandwidth", servo_bandwidth);
  for (int j = 0; j < 2; ++j) CheckPositive("stiffness[" + std::to_string(j) + "]", stiffness[j]);
  CheckPositive("phase_duration", phase_duration);
  CheckPositive("control_weight", control_weight);
  for (const auto& [name, value] : {std::pair<const char*, double>{"damping", damping},
                                    {"velocity_weight", velocity_weight},
                                    {"energy_weight", energy_weight},
                                    {"via_weight", via_weight},
                                    {"final_weight", final_weight}}) {
    CheckFinite(name, value);
    if (value < 0) {
      throw std::invalid_argument(std::string(name) + " = " + FormatNumber(value) +
                                  ": must be >= 0");
    }
  }
  CheckFinite("via_target", via_target);
  CheckFinite("final_target", final_target);
  if (steps_per_phase < 1) {
    throw std::invalid_argument("steps_per_phase = " + std::to_string(steps_per_phase) +
                                ": must be >= 1");
  }
}

HybridProblem MakeServoJointProblem(const ServoJointParameters& p) {
  p.Validate();
  auto system = std::make_shared<HybridSystem>();
  for (int j = 0; j < 2; ++j) {
    system->AddMode("k = " + FormatNumber(p.stiffness[j]),
                    std::make_shared<ServoJoint>(
                        ServoJointModel{p.servo_bandwidth, p.stiffness[j], p.damping}));
  }
  Transition stiffen;
  stiffen.name = "stiffen";
  stiffen.from_mode = 0;
  stiffen.to_mode = 1;
  system->AddTransition(stiffen);
  system->Validate();

  HybridProblem problem;
  problem.system = system;
  problem.initial_state = Vector::Zero(3);
  for (int j = 0; j < 2; ++j) {
    // w_e k (m - q)^2 + w_v v^2 on (m, q, v).
    Matrix Q = Matrix::Zero(3, 3);
    Q.topLeftCorner(2, 2) << 1, -1, -1, 1;
    Q *= p.energy_weight * p.stiffness[j];
    Q(2, 2) = p.velocity_weight;
    Phase phase;
    phase.name = "k = " + FormatNumber(p.stiffness[j]);
    phase.mode = j;
    phase.running_cost = std::make_shared<QuadraticRunningCost>(
        Q, Vector::Zero(3), Matrix::Constant(1, 1, p.control_weight), Vector::Zero(1));
    phase.steps = p.steps_per_phase;
    phase.duration = p.phase_duration;
    problem.phases.push_back(phase);
  }
  Switch s;
  s.transition = 0;
  s.via_cost = std::make_shared<QuadraticPointCost>(
      Eigen::Vector3d(0, p.via_weight, 0).asDiagonal(), Eigen::Vector3d(0, p.via_target, 0));
  problem.switches.push_back(s);
  problem.terminal_cost = std::make_shared<QuadraticPointCost>(
      Eigen::Vector3d(0, p.final_weight, p.final_weight).asDiagonal(),
      Eigen::Vector3d(0, p.final_target, 0));
  problem.Validate();
  return problem;
}

}  // namespace multiphase
