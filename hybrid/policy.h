// One feedback policy type for every consumer:
//   u = u_ff,k + s L_k (x - x_ref,k), clamped into the phase's control bounds,
// with per phase j of a HybridProblem its mode, its n_j steps of length h_j = tau_j / n_j, the
// feedforward u_ff,k (the nominal controls), the reference states x_ref,k (k = 0..n_j) and the
// gains L_k; s is a feedback scale (1: the designed law). IlqrSolution::MakePolicy gives the
// iLQR's locally optimal law, ComputePeriodicGains the periodic event-based one;
// TrajectoryEvaluator::Rollout runs a policy with time-based switching, EventSimulator::Simulate
// on event-based dynamics.
//
// Indexing. At time t into phase j the step is k = floor(t / h_j) (a sample that falls on a
// multiple of h_j belongs to the step it starts). What "time into the phase" means:
//   - kTimeInPhase: the nominal schedule, phase j over [T_j, T_j+1) counted from the run's
//     start, whatever the events do (the optimizer's time-based switching);
//   - kTimeSinceEvent: phase j + 1 starts at the event that ends phase j, and its time counts
//     from that event (the paper's multi-cycle hopper: the steps since the last lift-off in
//     flight, since the last touchdown in stance).
// Past a phase's end (a late event, or a run longer than a non-cyclic policy) the last step's
// feedforward and gain act, on a reference either held at x_ref,n-1 (kHold) or extrapolated
// along the nominal final flow, x_ref,n + f(x_ref,n, u_ff,n-1) (t - tau_j) (kExtrapolate: a late
// event then keeps the nominal control to first order, which the periodic gains' event model
// assumes, periodic_gains.h). A cyclic policy starts its first phase again after its last (a
// gait).
#ifndef MULTIPHASE_HYBRID_POLICY_H_
#define MULTIPHASE_HYBRID_POLICY_H_

#include <string>
#include <vector>

#include "hybrid/problem.h"
#include "hybrid/trajectory.h"

namespace multiphase {

// What "time into a phase" means (the header's "Indexing").
enum class PolicyIndexing {
  kTimeInPhase,     // the nominal schedule from the run's start (time-based switching)
  kTimeSinceEvent,  // the time since the event that started the phase (event-based dynamics)
};
// The reference past a phase's end (a late event, or a run longer than a non-cyclic policy).
enum class PastPhaseEnd {
  kHold,         // held at x_ref,n-1
  kExtrapolate,  // extrapolated along the nominal final flow (what the periodic gains assume)
};

struct PolicyOptions {
  // How the step k of the phase a run is in is found: by the nominal schedule
  // (kTimeInPhase, what the optimizer assumed) or by the time since the phase's event.
  PolicyIndexing indexing = PolicyIndexing::kTimeInPhase;
  // What the reference does past a phase's end: held or extrapolated (PastPhaseEnd).
  PastPhaseEnd past_end = PastPhaseEnd::kHold;
  // After the last phase the first one again; false: the last phase runs on.
  bool cyclic = false;
  // s: multiplies the feedback term (1: the designed law; 0: the feedforward open loop);
  // finite.
  double feedback_scale = 1.0;
  // States left out of the feedback: their entries of x - x_ref are set to 0 (e.g. a position
  // that advances every cycle and that no cost or dynamics depends on). Each in [0, n).
  std::vector<int> ignored_states;

  bool IsValid(std::string* error) const;
};

class Policy {
 public:
  // An empty policy (no phases), to be assigned.
  Policy() = default;
  // The policy of `reference` (a trajectory of `problem`: n_j + 1 states and n_j controls per
  // phase) with gains[j][k] (m_j x n_j). Throws std::invalid_argument on an invalid problem,
  // sizes that do not match it, a phase whose duration differs from the one the reference was
  // rolled out with (PhaseTrajectory::duration, when recorded) by more than
  // kDurationTolerance relative, non-finite entries, invalid options or an ignored state out
  // of range.
  Policy(const HybridProblem& problem, const Trajectory& reference,
         std::vector<std::vector<Matrix>> gains, const PolicyOptions& options = {});
  static constexpr double kDurationTolerance = 1e-12;

  // u at step `step` (in [0, n_j)) of phase `phase`, as in a time-based rollout.
  Vector ControlAtStep(int phase, int step, const Vector& x) const;
  // u at time `time_in_phase` (>= 0) into phase `phase` (the indexing above).
  Vector ControlAtTime(int phase, double time_in_phase, const Vector& x) const;

  int phase_count() const { return static_cast<int>(phases_.size()); }
  int mode(int phase) const { return Checked(phase).mode; }
  int steps(int phase) const { return Checked(phase).steps; }
  double duration(int phase) const { return Checked(phase).duration; }
  // h_j = tau_j / n_j, computed as Phase::step_length.
  double step_length(int phase) const { return duration(phase) / steps(phase); }
  // The phase after `phase`: phase + 1; after the last, 0 if cyclic, otherwise -1 (none).
  int NextPhase(int phase) const;

  const PolicyOptions& options() const { return options_; }
  // Throws std::invalid_argument as the constructor on invalid options.
  void set_options(const PolicyOptions& options);
  // The parts, per phase per step.
  const std::vector<Vector>& feedforward(int phase) const { return Checked(phase).feedforward; }
  const std::vector<Vector>& reference(int phase) const { return Checked(phase).reference; }
  const std::vector<Matrix>& gains(int phase) const { return Checked(phase).gains; }
  std::vector<std::vector<Matrix>> gains() const;

 private:
  struct PhaseLaw {
    int mode = 0;
    int steps = 0;
    double duration = 0.0;
    std::vector<Vector> feedforward;  // n_j
    std::vector<Vector> reference;    // n_j + 1
    std::vector<Matrix> gains;        // n_j
    Vector control_lower, control_upper;
    Vector final_flow;  // f(x_ref,n, u_ff,n-1): the reference's extrapolation (kExtrapolate)
  };
  const PhaseLaw& Checked(int phase) const;
  // u_ff,k + s L_k dx with the ignored states of dx zeroed, clamped into the bounds.
  Vector Feedback(const PhaseLaw& law, int k, Vector dx) const;

  std::vector<PhaseLaw> phases_;
  int min_state_size_ = 0;  // over the phases: the range of the ignored states
  PolicyOptions options_;
};

}  // namespace multiphase

#endif  // MULTIPHASE_HYBRID_POLICY_H_
