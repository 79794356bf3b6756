#include "hybrid/cycle_design.h"

#include <algorithm>
#include <set>
#include <stdexcept>

namespace multiphase {
namespace {

bool CheckIndices(const char* what, const std::vector<int>& indices, std::string* error) {
  std::set<int> seen;
  for (const int i : indices) {
    if (i < 0 || !seen.insert(i).second) {
      *error = std::string(what) + " holds " + std::to_string(i) +
               (i < 0 ? ": expected a state index >= 0" : " twice");
      return false;
    }
  }
  return true;
}

void CheckStateIndices(const char* what, const std::vector<int>& indices, int states) {
  for (const int i : indices) {
    if (i >= states) {
      throw std::invalid_argument(std::string("CycleDesignOptions: ") + what + " holds " +
                                  std::to_string(i) + ": expected a state index in [0, " +
                                  std::to_string(states - 1) + "]");
    }
  }
}

Linearization Linearize(const HybridProblem& problem, const Trajectory& trajectory,
                        TrajectoryEvaluator* evaluator) {
  Linearization linearization;
  std::string error;
  if (!evaluator->Linearize(problem, trajectory, &linearization, &error)) {
    throw std::runtime_error("cycle linearization: " + error);
  }
  return linearization;
}

// The largest |L_is| per state s of the first phase over every phase and step, and the largest
// entry of all.
Vector MaxGainByState(const std::vector<std::vector<Matrix>>& gains, int states, double* max_gain) {
  Vector m = Vector::Zero(states);
  *max_gain = 0.0;
  for (const auto& phase : gains) {
    for (const Matrix& L : phase) {
      if (L.size() == 0) continue;
      *max_gain = std::max(*max_gain, L.cwiseAbs().maxCoeff());
      for (int s = 0; s < std::min<int>(states, L.cols()); ++s) {
        m[s] = std::max(m[s], L.col(s).cwiseAbs().maxCoeff());
      }
    }
  }
  return m;
}

}  // namespace

const char* ToString(CycleFeedback feedback) {
  switch (feedback) {
    case CycleFeedback::kOneCycle:
      return "one_cycle";
    case CycleFeedback::kPeriodic:
      return "periodic";
  }
  return "unknown";
}

bool CycleDesignOptions::IsValid(std::string* error) const {
  if (feedback != CycleFeedback::kOneCycle && feedback != CycleFeedback::kPeriodic) {
    *error = "feedback is unknown";
    return false;
  }
  if (!CheckIndices("ignored_states", ignored_states, error) ||
      !CheckIndices("free_states", free_states, error)) {
    return false;
  }
  if (closing_transition < -1) {
    *error = "closing_transition = " + std::to_string(closing_transition) +
             ": expected -1 (the one between the modes) or a transition index";
    return false;
  }
  if (!one_cycle_policy.IsValid(error)) {
    *error = "one_cycle_policy: " + *error;
    return false;
  }
  if (!periodic.IsValid(error)) {
    *error = "periodic: " + *error;
    return false;
  }
  return true;
}

double CycleMapRadius(const Matrix& cycle_map, const std::vector<int>& states) {
  if (cycle_map.rows() != cycle_map.cols() || cycle_map.size() == 0) {
    throw std::invalid_argument("cycle map: expected a non-empty square matrix, got " +
                                std::to_string(cycle_map.rows()) + " x " +
                                std::to_string(cycle_map.cols()));
  }
  if (states.empty()) return cycle_map.eigenvalues().cwiseAbs().maxCoeff();
  for (const int s : states) {
    if (s < 0 || s >= cycle_map.rows()) {
      throw std::invalid_argument("cycle map radius: state " + std::to_string(s) +
                                  " outside the map's [0, " + std::to_string(cycle_map.rows() - 1) +
                                  "]");
    }
  }
  const Matrix restricted = cycle_map(states, states);
  return restricted.eigenvalues().cwiseAbs().maxCoeff();
}

CycleController DesignCycleController(const NominalCycle& cycle, const CycleDesignOptions& options,
                                      TrajectoryEvaluator* evaluator) {
  if (!evaluator) throw std::invalid_argument("DesignCycleController: evaluator is null");
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument("CycleDesignOptions: " + error);
  const HybridProblem& problem = cycle.problem;
  const Trajectory& trajectory = cycle.trajectory;
  problem.Validate();
  const int states = problem.dynamics(0).state_size();
  CheckStateIndices("ignored_states", options.ignored_states, states);
  CheckStateIndices("free_states", options.free_states, states);
  const CycleEvents events = MakeCycleEvents(problem, trajectory, options.closing_transition);

  CycleController c;
  if (options.feedback == CycleFeedback::kOneCycle) {
    PolicyOptions policy = options.one_cycle_policy;
    policy.ignored_states = options.ignored_states;
    const Linearization own = Linearize(problem, trajectory, evaluator);
    c.policy = Policy(problem, trajectory, cycle.gains, policy);
    c.time_based_radius = CycleMapRadius(
        ClosedLoopCycleMap(problem, trajectory, own, events.TimeBased(), cycle.gains),
        options.free_states);
    c.event_based_radius = CycleMapRadius(
        ClosedLoopCycleMap(problem, trajectory, own, events, cycle.gains), options.free_states);
    c.max_gain_by_state = MaxGainByState(cycle.gains, states, &c.max_gain);  // the policy's own
  } else {
    HybridProblem design_problem = problem;
    if (options.running_cost) {
      for (Phase& phase : design_problem.phases) phase.running_cost = options.running_cost;
    }
    const Linearization linearization = Linearize(design_problem, trajectory, evaluator);
    PeriodicGainOptions periodic = options.periodic;
    periodic.policy.ignored_states = options.ignored_states;
    c.periodic = ComputePeriodicGains(design_problem, trajectory, linearization, events, periodic,
                                      &c.policy);
    const std::vector<std::vector<Matrix>> gains = c.policy.gains();  // a copy: taken once
    c.event_based_radius = CycleMapRadius(
        ClosedLoopCycleMap(problem, trajectory, linearization, events, gains), options.free_states);
    c.max_gain_by_state = MaxGainByState(gains, states, &c.max_gain);
  }
  return c;
}

}  // namespace multiphase
