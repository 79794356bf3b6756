#include "hybrid/hybrid_system.h"

#include <stdexcept>
#include <utility>

#include "integrators/validation.h"

namespace multiphase {

int HybridSystem::AddMode(std::string name, std::shared_ptr<const Dynamics> dynamics) {
  modes.push_back({std::move(name), std::move(dynamics)});
  return mode_count() - 1;
}

int HybridSystem::AddTransition(Transition transition) {
  transitions.push_back(std::move(transition));
  return transition_count() - 1;
}

void HybridSystem::Validate() const {
  if (modes.empty()) throw std::invalid_argument("hybrid system has no modes: expected at least 1");
  for (int i = 0; i < mode_count(); ++i) {
    if (!modes[i].dynamics) throw std::invalid_argument(ModeLabel(i) + " has no dynamics");
  }
  for (int k = 0; k < transition_count(); ++k) {
    const Transition& tr = transitions[k];
    const std::string label = TransitionLabel(k);
    for (const auto& [what, index] : {std::pair<const char*, int>{"from_mode", tr.from_mode},
                                      std::pair<const char*, int>{"to_mode", tr.to_mode}}) {
      if (index < 0 || index >= mode_count()) {
        throw std::invalid_argument(label + " " + what + " = " + std::to_string(index) +
                                    ": expected in [0, " + std::to_string(mode_count() - 1) + "]");
      }
    }
    const int n_from = modes[tr.from_mode].dynamics->state_size();
    const int n_to = modes[tr.to_mode].dynamics->state_size();
    if (tr.guard) CheckSize(label + " guard state size", tr.guard->state_size(), n_from);
    if (tr.jump) {
      CheckSize(label + " jump input size", tr.jump->input_size(), n_from);
      CheckSize(label + " jump output size", tr.jump->output_size(), n_to);
    } else {
      CheckSize(label + " (identity jump) state size after", n_to, n_from);
    }
  }
}

std::vector<int> HybridSystem::TransitionsFrom(int mode) const {
  std::vector<int> out;
  for (int k = 0; k < transition_count(); ++k)
    if (transitions[k].from_mode == mode) out.push_back(k);
  return out;
}

int HybridSystem::FindTransition(int from, int to) const {
  int found = -1;
  for (int k = 0; k < transition_count(); ++k) {
    if (transitions[k].from_mode != from || transitions[k].to_mode != to) continue;
    if (found >= 0) {
      throw std::invalid_argument("hybrid system has several transitions from " + ModeLabel(from) +
                                  " to " + ModeLabel(to) + " (" + std::to_string(found) + " and " +
                                  std::to_string(k) + "): expected one");
    }
    found = k;
  }
  if (found < 0) {
    throw std::invalid_argument("hybrid system has no transition from " + ModeLabel(from) + " to " +
                                ModeLabel(to) + ": expected one");
  }
  return found;
}

std::string HybridSystem::ModeLabel(int mode) const {
  const bool named = mode >= 0 && mode < mode_count() && !modes[mode].name.empty();
  return "mode " + std::to_string(mode) + (named ? " (" + modes[mode].name + ")" : "");
}

std::string HybridSystem::TransitionLabel(int transition) const {
  const bool named =
      transition >= 0 && transition < transition_count() && !transitions[transition].name.empty();
  return "transition " + std::to_string(transition) +
         (named ? " (" + transitions[transition].name + ")" : "");
}

}  // namespace multiphase
