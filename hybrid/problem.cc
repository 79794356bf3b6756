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
  if (!system) throw std::invalid_argument("problem has no system");
  system->Validate();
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
    if (p.mode < 0 || p.mode >= system->mode_count()) {
      throw std::invalid_argument(label + " mode = " + std::to_string(p.mode) +
                                  ": expected in [0, " + std::to_string(system->mode_count() - 1) +
                                  "]");
    }
    const int n = dynamics(j).state_size(), m = dynamics(j).control_size();
    if (p.steps <= 0) {
      throw std::invalid_argument(label + " steps = " + std::to_string(p.steps) + ": must be > 0");
    }
    if (!(p.duration > 0.0) || !std::isfinite(p.duration)) {
      throw std::invalid_argument(label + " duration = " + FormatNumber(p.duration) +
                                  ": durations must be > 0");
    }
    // A negative weight rewards time: J is then unbounded below in the durations.
    if (!(p.time_cost_weight >= 0.0) || !std::isfinite(p.time_cost_weight)) {
      throw std::invalid_argument(label + " time_cost_weight = " +
                                  FormatNumber(p.time_cost_weight) + ": must be >= 0 and finite");
    }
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
      const int n_before = dynamics(j - 1).state_size();
      const Switch& s = switches[j - 1];
      const std::string switch_label = "switch " + std::to_string(j - 1);
      const int from = phases[j - 1].mode, to = p.mode;
      if (s.transition < 0) {
        system->FindTransition(from, to);  // throws if there is none or several
      } else if (s.transition >= system->transition_count()) {
        throw std::invalid_argument(switch_label + " transition = " + std::to_string(s.transition) +
                                    ": expected in [0, " +
                                    std::to_string(system->transition_count() - 1) + "]");
      } else {
        const Transition& tr = system->transitions[s.transition];
        if (tr.from_mode != from || tr.to_mode != to) {
          throw std::invalid_argument(switch_label + ": " + system->TransitionLabel(s.transition) +
                                      " leads from " + system->ModeLabel(tr.from_mode) + " to " +
                                      system->ModeLabel(tr.to_mode) + ": expected from " +
                                      system->ModeLabel(from) + " to " + system->ModeLabel(to));
        }
      }
      if (s.via_cost) {
        CheckSize(switch_label + " via cost state size", s.via_cost->state_size(), n_before);
      }
    }
  }
  if (terminal_cost) {
    CheckSize("terminal cost state size", terminal_cost->state_size(),
              dynamics(phase_count() - 1).state_size());
  }
}

int HybridProblem::transition_index(int switch_index) const {
  const int k = switches[switch_index].transition;
  return k >= 0 ? k
                : system->FindTransition(phases[switch_index].mode, phases[switch_index + 1].mode);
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
