// A hybrid system, described once: its modes (each a flow xdot = f_i(x, u)) and its
// transitions (from mode i to mode j: a guard g(x) whose zero crossing triggers it, and a jump
// x+ = Delta(x-)), i.e. which mode follows which.
//
// The same object serves the optimizer and the simulator:
//   - a HybridProblem (problem.h) names a sequence of modes by index (its phases) and the
//     transition at each switch, and adds what optimizing needs: durations, steps and costs;
//     the optimizer switches at instants, so it uses the jumps and never the guards;
//   - the EventSimulator (event_simulator.h) switches when the guards cross zero;
//   - MakeCycleEvents (periodic_gains.h) takes the guards' gradients and the jumps'
//     Jacobians at a nominal cycle.
// Modes are time-invariant: f does not depend on t (the duration gradient dJ/dtau and the
// event projections rely on it); a force that varies in time enters the simulator as a
// Disturbance.
#ifndef MULTIPHASE_HYBRID_HYBRID_SYSTEM_H_
#define MULTIPHASE_HYBRID_HYBRID_SYSTEM_H_

#include <memory>
#include <string>
#include <vector>

#include "hybrid/guard.h"
#include "hybrid/jumps.h"
#include "integrators/dynamics.h"

namespace multiphase {

struct Mode {
  std::string name;                          // For messages and result files.
  std::shared_ptr<const Dynamics> dynamics;  // Required.
};

struct Transition {
  std::string name;   // For messages ("touchdown", "lift-off").
  int from_mode = 0;  // Index into the system's modes.
  int to_mode = 0;    // Index into the system's modes; may equal from_mode.
  // g(x) on from_mode's state. Null: a switch that happens at an instant only (a HybridProblem
  // may use it; the EventSimulator needs a guard on every transition).
  std::shared_ptr<const Guard> guard;
  CrossingDirection direction = CrossingDirection::kEither;
  // x+ = Delta(x-) from from_mode's state to to_mode's; null: identity (sizes must agree).
  std::shared_ptr<const JumpMap> jump;
  // Whether firing this transition completes a cycle (a hop at lift-off); counted by the
  // event simulator.
  bool completes_cycle = false;
};

struct HybridSystem {
  std::vector<Mode> modes;
  std::vector<Transition> transitions;

  // Appends a mode or a transition and returns its index.
  int AddMode(std::string name, std::shared_ptr<const Dynamics> dynamics);
  int AddTransition(Transition transition);

  // Throws std::invalid_argument naming what is wrong: no modes, a mode without dynamics, a
  // transition whose mode index is out of range, whose guard's state size is not from_mode's,
  // or whose jump (or, without one, the identity) does not map from_mode's state onto
  // to_mode's.
  void Validate() const;

  int mode_count() const { return static_cast<int>(modes.size()); }
  int transition_count() const { return static_cast<int>(transitions.size()); }
  // The transitions out of `mode`, in index order.
  std::vector<int> TransitionsFrom(int mode) const;
  // The one transition from `from` to `to`; throws std::invalid_argument if there is none or
  // more than one.
  int FindTransition(int from, int to) const;
  // "mode 1 (stance)", "transition 0 (touchdown)": for messages; indices are not checked.
  std::string ModeLabel(int mode) const;
  std::string TransitionLabel(int transition) const;
};

}  // namespace multiphase

#endif  // MULTIPHASE_HYBRID_HYBRID_SYSTEM_H_
