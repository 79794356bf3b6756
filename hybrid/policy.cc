#include "hybrid/policy.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

#include "integrators/validation.h"

namespace multiphase {

bool PolicyOptions::IsValid(std::string* error) const {
  if (indexing != PolicyIndexing::kTimeInPhase && indexing != PolicyIndexing::kTimeSinceEvent) {
    *error = "indexing is unknown";
    return false;
  }
  if (past_end != PastPhaseEnd::kHold && past_end != PastPhaseEnd::kExtrapolate) {
    *error = "past_end is unknown";
    return false;
  }
  if (!std::isfinite(feedback_scale)) {
    *error = "feedback_scale = " + FormatNumber(feedback_scale) + ": must be finite";
    return false;
  }
  for (const int i : ignored_states) {
    if (i < 0) {
      *error = "ignored_states holds " + std::to_string(i) + ": expected a state index >= 0";
      return false;
    }
  }
  return true;
}

Policy::Policy(const HybridProblem& problem, const Trajectory& reference,
               std::vector<std::vector<Matrix>> gains, const PolicyOptions& options) {
  problem.Validate();
  const int phases = problem.phase_count();
  CheckSize("policy reference phases", reference.phases.size(), phases);
  CheckSize("policy gains phases", gains.size(), phases);
  min_state_size_ = problem.dynamics(0).state_size();
  for (int j = 0; j < phases; ++j) {
    const Phase& phase = problem.phases[j];
    const PhaseTrajectory& pt = reference.phases[j];
    const int n = problem.dynamics(j).state_size(), m = problem.dynamics(j).control_size();
    const std::string label = "policy phase " + std::to_string(j);
    CheckSize(label + " controls", pt.u.size(), phase.steps);
    CheckSize(label + " states", pt.x.size(), phase.steps + 1);
    CheckSize(label + " gains", gains[j].size(), phase.steps);
    // Equal step counts are not enough: at other durations the same controls run on another
    // schedule (a time-optimized solution played on the input problem ends far off).
    if (pt.duration != 0.0 &&
        std::abs(pt.duration - phase.duration) > kDurationTolerance * phase.duration) {
      throw std::invalid_argument(
          label + ": the problem's duration " + FormatNumber(phase.duration) +
          " differs from the reference trajectory's " + FormatNumber(pt.duration) +
          " (build the policy from the problem that was solved, e.g. TemporalSolution::problem)");
    }
    for (int k = 0; k < phase.steps; ++k) {
      const std::string at = label + " step " + std::to_string(k);
      CheckSize(at + " control", pt.u[k].size(), m);
      CheckFinite(at + " control", pt.u[k]);
      CheckSize(at + " gain", gains[j][k], m, n);
      CheckFinite(at + " gain", gains[j][k]);
    }
    for (int k = 0; k <= phase.steps; ++k) {
      CheckSize(label + " state " + std::to_string(k), pt.x[k].size(), n);
      CheckFinite(label + " state " + std::to_string(k), pt.x[k]);
    }
    PhaseLaw law;
    law.mode = phase.mode;
    law.steps = phase.steps;
    law.duration = phase.duration;
    law.feedforward = pt.u;
    law.reference = pt.x;
    law.gains = std::move(gains[j]);
    law.control_lower = phase.control_lower;
    law.control_upper = phase.control_upper;
    law.final_flow.resize(n);  // preallocated output (dynamics.h)
    problem.dynamics(j).Evaluate(pt.x.back(), pt.u.back(), &law.final_flow, nullptr, nullptr);
    CheckDynamicsOutput(problem.dynamics(j), &law.final_flow, nullptr, nullptr);
    CheckFinite(label + " final flow", law.final_flow);
    phases_.push_back(std::move(law));
    min_state_size_ = std::min(min_state_size_, n);
  }
  set_options(options);
}

void Policy::set_options(const PolicyOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument("PolicyOptions: " + error);
  for (const int i : options.ignored_states) {
    if (i >= min_state_size_) {
      throw std::invalid_argument("PolicyOptions: ignored_states holds " + std::to_string(i) +
                                  ": expected a state index in [0, " +
                                  std::to_string(min_state_size_ - 1) + "]");
    }
  }
  options_ = options;
}

const Policy::PhaseLaw& Policy::Checked(int phase) const {
  if (phase < 0 || phase >= phase_count()) {
    throw std::invalid_argument("policy phase = " + std::to_string(phase) + ": expected in [0, " +
                                std::to_string(phase_count() - 1) + "]");
  }
  return phases_[phase];
}

int Policy::NextPhase(int phase) const {
  Checked(phase);
  if (phase + 1 < phase_count()) return phase + 1;
  return options_.cyclic ? 0 : -1;
}

Vector Policy::Feedback(const PhaseLaw& law, int k, Vector dx) const {
  for (const int i : options_.ignored_states) dx[i] = 0.0;
  Vector u = law.feedforward[k] + options_.feedback_scale * (law.gains[k] * dx);
  if (law.control_lower.size()) u = u.cwiseMax(law.control_lower);
  if (law.control_upper.size()) u = u.cwiseMin(law.control_upper);
  return u;
}

Vector Policy::ControlAtStep(int phase, int step, const Vector& x) const {
  const PhaseLaw& law = Checked(phase);
  if (step < 0 || step >= law.steps) {
    throw std::invalid_argument("policy phase " + std::to_string(phase) +
                                " step = " + std::to_string(step) + ": expected in [0, " +
                                std::to_string(law.steps - 1) + "]");
  }
  if (x.size() != law.reference[step].size()) {
    CheckSize("policy state x", x.size(), law.reference[step].size());
  }
  return Feedback(law, step, x - law.reference[step]);
}

Vector Policy::ControlAtTime(int phase, double time_in_phase, const Vector& x) const {
  const PhaseLaw& law = Checked(phase);
  if (!(time_in_phase >= 0.0) || !std::isfinite(time_in_phase)) {
    throw std::invalid_argument("policy time_in_phase = " + FormatNumber(time_in_phase) +
                                ": must be >= 0 and finite");
  }
  const int n = law.steps;
  if (x.size() != law.reference[0].size()) {
    CheckSize("policy state x", x.size(), law.reference[0].size());
  }
  // Samples fall on multiples of h_j: the offset keeps one from rounding into the step before.
  const double steps_in = std::floor(time_in_phase / (law.duration / n) + 1e-6);
  const int step = steps_in >= n ? n : static_cast<int>(steps_in);
  const int k = std::clamp(step, 0, n - 1);
  if (options_.past_end == PastPhaseEnd::kExtrapolate && step >= n) {
    return Feedback(law, k,
                    x - (law.reference[n] + law.final_flow * (time_in_phase - law.duration)));
  }
  return Feedback(law, k, x - law.reference[k]);
}

std::vector<std::vector<Matrix>> Policy::gains() const {
  std::vector<std::vector<Matrix>> all;
  for (const PhaseLaw& law : phases_) all.push_back(law.gains);
  return all;
}

}  // namespace multiphase
