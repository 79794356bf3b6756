// A hybrid optimal-control problem with time-based switching and a known mode sequence
// (the paper's Sec. II, (4), (5), (12)), on a HybridSystem (hybrid_system.h) that describes the
// modes and transitions once:
//   phase j (j = 0..K) runs mode m_j of the system for a duration tau_j, in n_j steps of
//   length h_j = tau_j / n_j, from T_j to T_{j+1} = T_j + tau_j;
//   at each switch j (between phases j and j+1) a transition of the system from m_j to
//   m_{j+1}: x(T+) = Delta_j(x(T-)) (its jump; its guard is not used: the switch happens at
//   its instant), and a via-point cost psi_j on the pre-jump state;
//   J = phi(x(T_f)) + sum_j psi_j(x(T_j-)) + sum_j integral of l_j(x, u) dt + sum_j w_j tau_j.
// The control is held constant over each step; each phase may bound it elementwise.
#ifndef MULTIPHASE_HYBRID_PROBLEM_H_
#define MULTIPHASE_HYBRID_PROBLEM_H_

#include <memory>
#include <string>
#include <vector>

#include "hybrid/hybrid_system.h"
#include "hybrid/jumps.h"
#include "hybrid/point_costs.h"
#include "integrators/dynamics.h"

namespace multiphase {

struct Phase {
  std::string name;                                 // For messages and result files.
  int mode = 0;                                     // Index into the system's modes.
  std::shared_ptr<const RunningCost> running_cost;  // Null: no running cost.
  int steps = 0;                                    // n_j > 0.
  double duration = 0.0;                            // tau_j > 0.
  double time_cost_weight = 0.0;                    // w_j >= 0: adds w_j tau_j to J.
  Vector control_lower, control_upper;              // Empty: unbounded. Entries may be -/+inf.
  Vector nominal_control;                           // First guess; empty: zero (clamped).

  double step_length() const { return duration / steps; }
};

struct Switch {
  // Index into the system's transitions, from phase j's mode to phase j + 1's; -1: the one
  // transition between those modes (HybridSystem::FindTransition).
  int transition = -1;
  std::shared_ptr<const PointCost> via_cost;  // Null: none.
};

struct HybridProblem {
  std::shared_ptr<const HybridSystem> system;  // Required.
  Vector initial_state;
  double initial_time = 0.0;
  std::vector<Phase> phases;
  std::vector<Switch> switches;  // switches[j] between phases j and j+1: phases.size() - 1.
  std::shared_ptr<const PointCost> terminal_cost;  // Null: none.

  // Throws std::invalid_argument naming what is wrong: no system or an invalid one
  // (HybridSystem::Validate), no phases, a mode index out of range, a number of switches other
  // than phases - 1, a switch whose transition does not lead from its phase's mode to the next
  // phase's, state or control sizes that do not chain (x0, costs, bounds, nominal controls),
  // steps <= 0, durations <= 0 or non-finite, a time_cost_weight < 0, a lower bound above its
  // upper bound, a NaN anywhere.
  void Validate() const;

  // The system's parts each phase and switch uses (indices are not checked: Validate first).
  const Mode& mode(int phase) const { return system->modes[phases[phase].mode]; }
  const Dynamics& dynamics(int phase) const { return *mode(phase).dynamics; }
  int transition_index(int switch_index) const;
  const Transition& transition(int switch_index) const {
    return system->transitions[transition_index(switch_index)];
  }
  // Switch j's jump; null: identity.
  const JumpMap* jump(int switch_index) const { return transition(switch_index).jump.get(); }

  int phase_count() const { return static_cast<int>(phases.size()); }
  int total_steps() const;
  Vector durations() const;
  // Sets every tau_j; throws std::invalid_argument on a size mismatch or a duration <= 0.
  void set_durations(const Vector& durations);
  // T_1, ..., T_K, T_f.
  Vector switch_times() const;
};

// Clamps u into a phase's bounds.
Vector ClampToBounds(const Phase& phase, const Vector& u);

}  // namespace multiphase

#endif  // MULTIPHASE_HYBRID_PROBLEM_H_
