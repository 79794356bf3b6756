#include "hybrid/problem.h"

#include <cmath>
#include <stdexcept>

#include "integrators/validation.h"

namespace multiphase {
namespace {

std::string PhaseLabel(const HybridProblem& problem, int j) {
  const std::string& name = problem.phases[j].name;
  return "phase " + std::to_string(j) + (name.empty() ? "" : " (" + name + ")");
}

void CheckBounds(const std::string& label, const Vector& lower, const Vector& upper, int m) {
  if (lower.size() > 0) CheckSize(label + " control_lower", lower.size(), m);
  if (upper.size() > 0) CheckSize(label + " control_upper", upper.size(), m);
  for (int i = 0; i < m; ++i) {
    const double lo = lower.size() ? lower[i] : -INFINITY;
    const double hi = upper.size() ? upper[i] : INFINITY;
    if (std::isnan(lo) || std::isnan(hi)) {
      throw std::invalid_argument(label + " control bound " + std::to_string(i) + " is NaN");
    }
    if (lo > hi) {
      throw std::invalid_argument(label + " control bound " + std::to_string(i) + ": lower " +
                                  FormatNumber(lo) + " is above upper " + FormatNumber(hi));
    }
    // lower = upper = +inf (or both -inf) admits no finite control.
    if (lo == INFINITY || hi == -INFINITY) {
      throw std::invalid_argument(label + " control bound " + std::to_string(i) + ": lower " +
                                  FormatNumber(lo) + ", upper " + FormatNumber(hi) +
                                  ": expected lower < +inf and upper > -inf");
    }
  }
}

}  // namespace

void HybridProblem::Validate() const {
  if (phases.empty()) throw std::invalid_argument("problem has no phases: expected at least 1");
  if (switches.size() != phases.size() - 1) {
    throw std::invalid_argument("problem has " + std::to_string(switches.size()) +
                                " switches for " + std::to_string(phases.size()) +
                                " phases: expected " + std::to_string(phases.size() - 1));
  }
  CheckFinite("initial_state", initial_state);
  CheckFinite("initial_time", initial_time);
  for (int j = 0; j < phase_count(); ++j) {
    const Phase& p = phases[j];
    const std::string label = PhaseLabel(*this, j);
    if (!p.dynamics) throw std::invalid_argument(label + " has no dynamics");
    const int n = p.dynamics->state_size(), m = p.dynamics->control_size();
    if (p.steps <= 0) {
      throw std::invalid_argument(label + " steps = " + std::to_string(p.steps) + ": must be > 0");
    }
    if (!(p.duration > 0.0) || !std::isfinite(p.duration)) {
      throw std::invalid_argument(label + " duration = " + FormatNumber(p.duration) +
                                  ": durations must be > 0");
    }
    CheckFinite(label + " time_cost_weight", p.time_cost_weight);
    if (p.running_cost) {
      CheckSize(label + " running cost state size", p.running_cost->state_size(), n);
      CheckSize(label + " running cost control size", p.running_cost->control_size(), m);
    }
    CheckBounds(label, p.control_lower, p.control_upper, m);
    if (p.nominal_control.size() > 0) {
      CheckSize(label + " nominal_control", p.nominal_control.size(), m);
      CheckFinite(label + " nominal_control", p.nominal_control);
    }
    // The state entering this phase.
    if (j == 0) {
      CheckSize("initial_state", initial_state.size(), n);
    } else {
      const int n_before = phases[j - 1].dynamics->state_size();
      const Switch& s = switches[j - 1];
      const std::string switch_label = "switch " + std::to_string(j - 1);
      if (s.jump) {
        CheckSize(switch_label + " jump input size", s.jump->input_size(), n_before);
        CheckSize(switch_label + " jump output size", s.jump->output_size(), n);
      } else {
        CheckSize(switch_label + " (identity jump) state size after", n, n_before);
      }
      if (s.via_cost) {
        CheckSize(switch_label + " via cost state size", s.via_cost->state_size(), n_before);
      }
    }
  }
  if (terminal_cost) {
    CheckSize("terminal cost state size", terminal_cost->state_size(),
              phases.back().dynamics->state_size());
  }
}

int HybridProblem::total_steps() const {
  int total = 0;
  for (const Phase& p : phases) total += p.steps;
  return total;
}

Vector HybridProblem::durations() const {
  Vector tau(phase_count());
  for (int j = 0; j < phase_count(); ++j) tau[j] = phases[j].duration;
  return tau;
}

void HybridProblem::set_durations(const Vector& durations) {
  CheckSize("durations", durations.size(), phase_count());
  for (int j = 0; j < phase_count(); ++j) {
    if (!(durations[j] > 0.0) || !std::isfinite(durations[j])) {
      throw std::invalid_argument(PhaseLabel(*this, j) + " duration = " +
                                  FormatNumber(durations[j]) + ": durations must be > 0");
    }
  }
  for (int j = 0; j < phase_count(); ++j) phases[j].duration = durations[j];
}

Vector HybridProblem::switch_times() const {
  Vector T(phase_count());
  double t = initial_time;
  for (int j = 0; j < phase_count(); ++j) {
    t += phases[j].duration;
    T[j] = t;
  }
  return T;
}

Vector ClampToBounds(const Phase& phase, const Vector& u) {
  Vector clamped = u;
  if (phase.control_lower.size()) clamped = clamped.cwiseMax(phase.control_lower);
  if (phase.control_upper.size()) clamped = clamped.cwiseMin(phase.control_upper);
  return clamped;
}

}  // namespace multiphase
