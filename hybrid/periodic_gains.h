// Feedback gains for a cycle that is repeated, run on event-based dynamics.
//
// The iLQR's gains are those of one cycle with time-based switching: a finite horizon ending
// in the terminal cost, with every switch at a fixed instant. A gait runs the cycle over and
// over, and its switches happen when guards cross zero. Two things change:
//   - Events. A phase ending when its guard g crosses zero, with the next phase's clock
//     started at the event (the re-indexing of the event simulator's laws), maps a deviation
//     dx at the nominal switch instant to the deviation at the event, P dx, with
//       P = I - f- g_x' / (g_x' f-)   (f- the flow just before the switch):
//     the part of dx along the flow only shifts the event in time, which the restarted clock
//     absorbs (the saltation matrix of a hybrid system seen in event time). This holds when a
//     law run past its phase's end (a late event) keeps the nominal control to first order:
//     e.g. u_opt,n-1 + L_n-1 (x - x_ref) with x_ref = x_opt,n + f- (t - T) extrapolated along
//     the nominal flow. Holding the last x_opt,n-1 as the reference instead feeds back the
//     nominal motion itself, an O(1) control over the O(dx) delay: a first-order change.
//   - Repetition. The cost-to-go at the cycle's end is the next cycle's, not the terminal cost
//     alone. The gains here are those of the cycle's quadratic model repeated indefinitely,
//     every cycle paying the same running, via-point and terminal costs: the periodic Riccati
//     recursion, iterated backwards cycle after cycle until the cost-to-go Hessian at the
//     cycle's start stops changing (it converges when the repeated, projected linear cycle is
//     stabilizable with a finite cost).
// The costs are the problem's own (their Gauss-Newton Hessians, as in the iLQR's backward
// pass); nothing is reweighted. Controls at a bound at a step of the nominal trajectory have
// zero gain rows there, as in the iLQR's box-QP.
#ifndef MULTIPHASE_HYBRID_PERIODIC_GAINS_H_
#define MULTIPHASE_HYBRID_PERIODIC_GAINS_H_

#include <string>
#include <vector>

#include "hybrid/policy.h"
#include "hybrid/problem.h"
#include "hybrid/rollout.h"
#include "hybrid/trajectory.h"

namespace multiphase {

// How the phases of a cycle end on event-based dynamics, and how the cycle closes.
struct CycleEvents {
  // Per switch (phase_count() - 1 entries): the gradient of the guard that ends phase j, at
  // the nominal x(T_j-); an empty vector: switched at its time (no projection).
  std::vector<Vector> switch_guard_gradients;
  // The guard that ends the cycle, at the nominal final state; empty: ended at its time.
  Vector end_guard_gradient;
  // Jacobian of the map from the final state (after the end event's projection) to the next
  // cycle's initial state (e.g. a reset at the event); empty: the identity.
  Matrix closure_jacobian;

  // The same cycle with every phase ended at its time (no projection), the closure kept: the
  // time-based model the iLQR's own gains were designed in.
  CycleEvents TimeBased() const;
};

// The cycle's events from the problem's system, with no derivative written by hand: for switch
// j, the gradient of its transition's guard at the nominal x(T_j-) (empty where the transition
// has no guard: switched at its time); for the cycle's end, the gradient of the guard of
// `closing_transition` at the nominal final state, and its jump's Jacobian there as the
// closure. closing_transition: an index into the system's transitions, from the last phase's
// mode to the first phase's; -1: the one transition between those modes. Throws
// std::invalid_argument on an invalid problem, a cycle whose phases or states do not match it,
// a closing transition out of range, between other modes or without a guard, and on a guard or
// jump that misbehaves (EvaluateGuard's checks; the closing jump's Jacobian from
// JumpMap::Evaluate checked for its size and finite entries).
CycleEvents MakeCycleEvents(const HybridProblem& problem, const Trajectory& cycle,
                            int closing_transition = -1);

struct PeriodicGainOptions {
  // Cycles of the backward recursion; > 0.
  int max_cycles = 1000;
  // Converged when an extra cycle changes the cost-to-go Hessian at the cycle's start by less
  // than tolerance relative to its norm (Frobenius); > 0.
  double tolerance = 1e-10;
  // A control within bound_tolerance * max(1, |bound|) of a bound at a nominal step is
  // clamped there (zero gain row); >= 0.
  double bound_tolerance = 1e-9;
  // How the resulting Policy is indexed and run: by default as the event model above assumes,
  // phases started by their events, the reference extrapolated past a phase's end, cyclic.
  PolicyOptions policy = [] {
    PolicyOptions o;
    o.indexing = PolicyIndexing::kTimeSinceEvent;
    o.past_end = PastPhaseEnd::kExtrapolate;
    o.cyclic = true;
    return o;
  }();

  bool IsValid(std::string* error) const;
};

struct PeriodicGainSummary {
  bool converged = false;
  int cycles = 0;              // backward cycles run
  double relative_change = 0;  // of the start Hessian in the last cycle
  Matrix start_hessian;        // the cost-to-go Hessian at the cycle's start (the fixed point)
  std::string message;

  std::string BriefReport() const;
};

// The periodic gains L[j][k] (m_j x n_j) of `trajectory` (a solution of `problem`, with its
// `linearization`), as the Policy u = u_opt + L (x - x_opt) of that trajectory (with
// options.policy). Throws std::invalid_argument on sizes that do not match the problem
// (trajectory, linearization, guards, closure) or bad options. A guard transversal to the
// flow is required: |g_x' f-| <= 1e-12 |g_x| |f-| throws. On no convergence the gains of the
// last cycle are returned with converged = false; a Quu that is not positive definite ends
// the recursion the same way, with a message.
PeriodicGainSummary ComputePeriodicGains(const HybridProblem& problem, const Trajectory& trajectory,
                                         const Linearization& linearization,
                                         const CycleEvents& events,
                                         const PeriodicGainOptions& options, Policy* policy);

// The linearized closed-loop cycle map dx_0 -> dx_0 of the next cycle under
// u = u_opt + L (x - x_opt), with the events' projections (CycleEvents with empty guards: the
// time-based map). Same sizes and throws as above.
Matrix ClosedLoopCycleMap(const HybridProblem& problem, const Trajectory& trajectory,
                          const Linearization& linearization, const CycleEvents& events,
                          const std::vector<std::vector<Matrix>>& gains);

}  // namespace multiphase

#endif  // MULTIPHASE_HYBRID_PERIODIC_GAINS_H_
