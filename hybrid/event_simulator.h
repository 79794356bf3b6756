// Event-based closed-loop simulation of a hybrid system (the paper's Sec. IV-C multi-cycle runs:
// "realistic event based switching dynamics"), as opposed to the time-based switching the
// optimizer assumes.
//
//   - The system: a HybridSystem (hybrid_system.h), the same object a HybridProblem refers to.
//     Modes: each a Dynamics xdot = f_i(x, u) (+ an additive disturbance term d(i, t, x)).
//     Transitions i -> j: a guard g(x) whose zero crossing in a given direction, located by
//     CVODES root finding to the integrator's tolerance, triggers the jump x+ = Delta(x-)
//     (null: identity) and starts mode j.
//   - Control: a digital controller, sampled and held in between (zero-order hold): either a
//     law u = law(mode, time since the mode was entered, x) sampled every control_interval,
//     the sample clock restarting at each event; or a Policy (policy.h), sampled at the step
//     of its current phase, so that one run covers any number of phases and cycles. CVODES is
//     re-initialized at every sample and at every disturbance breakpoint, so the right-hand
//     side it integrates is smooth on each segment.
//   - A fall predicate, checked at every control sample and after every event, ends the run.
//   - Zeno behaviour (a guard that a reset leaves behind, events that accumulate) ends the run
//     with kZeno instead of a silent loss of the guard.
// A numerical failure (a CVODES error, a non-finite control or state) is recorded in the result,
// never thrown; bad input (invalid options, inconsistent modes or transitions, wrong sizes, also
// of what the dynamics, the law and the resets return) throws std::invalid_argument.
#ifndef MULTIPHASE_HYBRID_EVENT_SIMULATOR_H_
#define MULTIPHASE_HYBRID_EVENT_SIMULATOR_H_

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "hybrid/hybrid_system.h"
#include "hybrid/policy.h"
#include "integrators/dynamics.h"

namespace multiphase {

// u = law(mode, time since the current mode was entered, x at the sample).
using EventControlLaw = std::function<Vector(int mode, double time_in_mode, const Vector& x)>;
// The additive term of xdot in `mode` at absolute time t.
using DisturbanceTerm = std::function<Vector(int mode, double t, const Vector& x)>;
// True when the system has fallen (or otherwise failed its task); ends the run.
using FallPredicate = std::function<bool(int mode, double t, const Vector& x)>;

// An additive disturbance of xdot. Between consecutive breakpoints the term must be smooth in t
// and x; CVODES is restarted at each breakpoint, and on each segment the term is evaluated at
// times kept strictly inside the segment, so a step in time (a pulse edge at a breakpoint) takes
// effect exactly at its breakpoint.
struct Disturbance {
  DisturbanceTerm term;             // Null: no disturbance.
  std::vector<double> breakpoints;  // Absolute times; any order; must be finite.
};

// A constant generalized force `value` acting on [start, start + duration).
struct ForcePulse {
  double start = 0.0;
  double duration = 0.0;  // > 0
  Vector value;
};
// Maps a generalized force to its additive xdot term in a mode at state x.
using ForceInputMap = std::function<Vector(int mode, const Vector& x, const Vector& force)>;

// A Disturbance of force pulses, whose edges are its breakpoints; overlapping pulses add.
// Throws std::invalid_argument on a duration <= 0, a non-finite start or value, a null map.
Disturbance MakePulseDisturbance(std::vector<ForcePulse> pulses, ForceInputMap input_map);

struct EventSimulatorOptions {
  enum class Method {
    kAdams,  // Nonstiff (fixed-point iteration); the default for mechanical models.
    kBdf,    // Stiff (Newton with a dense difference-quotient Jacobian).
  };
  // CVODES's linear multistep method: kAdams for nonstiff models, kBdf for stiff ones.
  Method method = Method::kAdams;
  // CVODES relative and absolute tolerances; rtol in (0, 1), atol > 0 and finite.
  double rtol = 1e-10;
  double atol = 1e-12;
  // The run ends (kTimeLimit) at t0 + max_time; > 0 and finite.
  double max_time = 10.0;
  // Zero-order-hold period of the control law; > 0 and finite.
  double control_interval = 1e-3;
  // Samples are recorded at the first control sample at or after each multiple of this
  // spacing since the last record; >= 0 and finite; 0 records every control sample.
  double sample_interval = 0.0;
  // Whether the control sample at each event (the first in the new mode) is recorded whatever
  // sample_interval says, so that a thinned record still shows where every phase starts.
  bool record_event_samples = false;
  // The run ends (kEventLimit) once this many events have fired; > 0.
  int max_events = 100000;
  // CVODES's internal steps within one segment (at most one control interval); > 0.
  long max_internal_steps = 20000;
  // Largest internal step; 0: no limit; >= 0 and finite. A guard that crosses zero and back
  // within one internal step is missed: bound the step when guards oscillate fast.
  double max_step = 0.0;
  // An event less than this after the previous one ends the run as kZeno (events
  // accumulating, as a bouncing ball's do); >= 0 and finite; 0 disables the test.
  double min_event_interval = 1e-9;

  bool IsValid(std::string* error) const;
};

enum class SimulationTermination {
  kTimeLimit,         // Reached t0 + max_time.
  kFall,              // The fall predicate returned true.
  kEventLimit,        // max_events events fired.
  kNumericalFailure,  // CVODES failed, or the law or the state became non-finite.
  kZeno,              // The guard would be lost or events accumulate: a transition back into
                      // its own mode whose reset leaves the state on the far side of (or on)
                      // the guard it just crossed and moving into it, so that CVODES could see
                      // no further crossing; or an event within min_event_interval of the
                      // previous one.
  kPolicyMismatch,    // A Policy indexed by events cannot follow an event: it leads into a
                      // mode other than that of the policy's next phase, or past the last
                      // phase of a non-cyclic policy.
};
std::string ToString(SimulationTermination termination);

struct SimulationEvent {
  double time = 0.0;
  int transition = 0;  // Index into the system's transitions.
  int from_mode = 0, to_mode = 0;
  Vector state_before, state_after;  // x(t-) on the guard, x(t+) after the reset.
};

struct SimulationSample {
  double time = 0.0;
  int mode = 0;
  Vector x;  // At the sample.
  Vector u;  // Held from this sample to the next (the last one: the control in effect).
};

struct SimulationResult {
  SimulationTermination termination = SimulationTermination::kTimeLimit;
  std::string message;  // Why the run ended; for kNumericalFailure the solver's message.
  std::vector<SimulationEvent> events;
  std::vector<SimulationSample> samples;  // Ends with the final state.
  int completed_cycles = 0;               // Events of transitions with completes_cycle.
  double final_time = 0.0;
  int final_mode = 0;
  Vector final_state;
  // Work done.
  long control_samples = 0;  // Evaluations of the control law.
  long internal_steps = 0;   // CVODES steps, summed over the segments.
  long rhs_evaluations = 0;  // Right-hand-side evaluations, summed over the segments.
  double wall_time_seconds = 0.0;

  // One line: termination, final time, events, cycles, work.
  std::string BriefReport() const;
};

namespace internal {
class SampledController;  // What the simulator samples: a law or a Policy (sampled_controller.h).
}  // namespace internal

class EventSimulator {
 public:
  // Throws std::invalid_argument on invalid options, a null or invalid system
  // (HybridSystem::Validate), or a transition without a guard.
  explicit EventSimulator(std::shared_ptr<const HybridSystem> system,
                          EventSimulatorOptions options = {});

  // Runs from x0 in initial_mode at time t0 until a termination. The law must return a control
  // of the mode's size (else std::invalid_argument); a non-finite control ends the run as a
  // numerical failure. Throws std::invalid_argument on a bad initial_mode, x0 of the wrong
  // size or non-finite, or a non-finite t0. Thread-safe: each call owns its solver memory.
  SimulationResult Simulate(int initial_mode, const Vector& x0, const EventControlLaw& law,
                            const Disturbance& disturbance = {},
                            const FallPredicate& fall = nullptr, double t0 = 0.0) const;

  // Runs `policy` (a policy of a problem on this system, policy.h) from x0 at t0, starting in
  // its phase `initial_phase` and that phase's mode. The control is sampled every h_j of the
  // policy's current phase, and held in between (options().control_interval is not used), so
  // that one run holds u exactly as the optimization did, phase after phase, for any number
  // of cycles:
  //   - kTimeSinceEvent: every event starts the policy's next phase, whose sample clock starts
  //     at the event; an event the policy cannot follow ends the run (kPolicyMismatch);
  //   - kTimeInPhase: the phases follow the nominal schedule from t0 (phase j's clock starts at
  //     t0 + T_j - T_0 whatever the events do); an event is a control sample of its own (the
  //     new mode's control at once), and the phases' control sizes must fit the modes they
  //     meet (else std::invalid_argument, as for a law).
  // Throws std::invalid_argument as above, and on an empty policy, a bad initial_phase, or a
  // phase whose mode is not one of the system's or whose control size is not its mode's.
  SimulationResult Simulate(const Vector& x0, const Policy& policy,
                            const Disturbance& disturbance = {},
                            const FallPredicate& fall = nullptr, double t0 = 0.0,
                            int initial_phase = 0) const;

  const HybridSystem& system() const { return *system_; }
  const std::shared_ptr<const HybridSystem>& shared_system() const { return system_; }
  const EventSimulatorOptions& options() const { return options_; }

 private:
  SimulationResult Run(int initial_mode, const Vector& x0, internal::SampledController* controller,
                       const Disturbance& disturbance, const FallPredicate& fall, double t0) const;

  std::shared_ptr<const HybridSystem> system_;
  EventSimulatorOptions options_;
};

// One run of a batch: a policy on the batch's system with its own options, start, disturbance
// and fall predicate (EventSimulator::Simulate's arguments).
struct PolicyRun {
  EventSimulatorOptions options;
  Vector x0;
  Policy policy;
  Disturbance disturbance;
  FallPredicate fall;
  double t0 = 0.0;
  int initial_phase = 0;
};

// Runs every run on `system` on up to `threads` threads (>= 1), and returns the results in the
// runs' order; each is the result Simulate gives for that run alone. Throws
// std::invalid_argument on threads < 1, or as EventSimulator and Simulate do (the first failing
// run's exception, once every thread has finished).
std::vector<SimulationResult> SimulatePolicies(const std::shared_ptr<const HybridSystem>& system,
                                               const std::vector<PolicyRun>& runs, int threads);

}  // namespace multiphase

#endif  // MULTIPHASE_HYBRID_EVENT_SIMULATOR_H_
