#include "hybrid/event_simulator.h"

#include <cvodes/cvodes.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <exception>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "hybrid/sampled_controller.h"
#include "hybrid/worker_pool.h"
#include "integrators/sundials_support.h"
#include "integrators/validation.h"

namespace multiphase {
namespace {

constexpr double kEpsilon = std::numeric_limits<double>::epsilon();

// Two instants closer than this (relative to 1 + |t|) are one instant: a disturbance
// breakpoint that falls on a control sample, or a sample that falls on the time limit, would
// otherwise leave a segment too short for CVODES to start on.
double TimeTolerance(double t) { return 1e-10 * (1.0 + std::abs(t)); }

int RootDirection(CrossingDirection direction) {
  switch (direction) {
    case CrossingDirection::kRising:
      return 1;
    case CrossingDirection::kFalling:
      return -1;
    case CrossingDirection::kEither:
      return 0;
  }
  return 0;
}

// Whether g at the start of a segment lies on the side a crossing in `direction` starts from.
bool BeforeCrossing(CrossingDirection direction, double g) {
  switch (direction) {
    case CrossingDirection::kRising:
      return g < 0.0;
    case CrossingDirection::kFalling:
      return g > 0.0;
    case CrossingDirection::kEither:
      return g != 0.0;
  }
  return false;
}

Eigen::Map<Vector> View(N_Vector v) {
  return Eigen::Map<Vector>(N_VGetArrayPointer(v), N_VGetLength(v));
}

// What the CVODES callbacks see. Exceptions must not cross the C library: a callback catches
// them and returns -1 (unrecoverable). std::invalid_argument (bad input, e.g. a disturbance term
// of the wrong size) is rethrown after CVode returns; any other message is kept for the result.
// A non-finite right-hand side is unrecoverable too (-1), with the evaluation named, and the
// first failure sticks for the rest of the segment (Rhs): retried with ever smaller steps the
// run only crept up to CV_TOO_MUCH_WORK (26,000 steps), the NaN unnamed.
struct CallbackData {
  const Dynamics* dynamics = nullptr;
  const DisturbanceTerm* disturbance = nullptr;
  const HybridSystem* system = nullptr;
  const std::vector<int>* active = nullptr;  // Transitions out of the current mode.
  int mode = 0;
  Vector u;
  double segment_start = 0.0, segment_end = 0.0;
  std::string error;
  std::exception_ptr bad_input;
  Vector x, f;
};

template <class Body>
int Guarded(void* user_data, Body body) {
  auto* data = static_cast<CallbackData*>(user_data);
  try {
    return body(*data);
  } catch (const std::invalid_argument&) {
    data->bad_input = std::current_exception();
    return -1;
  } catch (const std::exception& e) {
    data->error = e.what();
    return -1;
  }
}

int Rhs(realtype t, N_Vector y, N_Vector ydot, void* user_data) {
  return Guarded(user_data, [&](CallbackData& d) {
    // Once the model has failed in this segment, so does every later call: CVODES, given a
    // failure at a trial state, would otherwise retry from states where the model still works
    // and creep up to the singular region until CV_TOO_MUCH_WORK (docs/performance.md).
    if (!d.error.empty()) return -1;
    d.x = View(y);
    d.dynamics->Evaluate(d.x, d.u, &d.f, nullptr, nullptr);
    CheckDynamicsOutput(*d.dynamics, &d.f, nullptr, nullptr);
    if (d.disturbance != nullptr && *d.disturbance) {
      // Keep the disturbance's time strictly inside the segment, so that a step at a
      // breakpoint (both ends of every segment) is seen from the segment's own side.
      const double length = d.segment_end - d.segment_start;
      const double margin = std::min(
          0.5 * length, std::max(1e-6 * length, 8.0 * kEpsilon * (1.0 + std::abs(d.segment_end))));
      const double td =
          std::clamp(static_cast<double>(t), d.segment_start + margin, d.segment_end - margin);
      const Vector term = (*d.disturbance)(d.mode, td, d.x);
      CheckSize("disturbance term in mode " + std::to_string(d.mode), term.size(), d.f.size());
      d.f += term;
    }
    View(ydot) = d.f;
    if (d.f.allFinite()) return 0;
    d.error = d.system->ModeLabel(d.mode) + ": non-finite right-hand side " + FormatVector(d.f) +
              " at t = " + FormatNumber(t) + ", x = " + FormatVector(d.x) +
              ", u = " + FormatVector(d.u);
    return -1;
  });
}

int Roots(realtype, N_Vector y, realtype* gout, void* user_data) {
  return Guarded(user_data, [&](CallbackData& d) {
    d.x = View(y);
    for (std::size_t i = 0; i < d.active->size(); ++i) {
      const int k = (*d.active)[i];
      const double g = d.system->transitions[k].guard->Evaluate(d.x, nullptr);
      if (!std::isfinite(g)) {
        d.error = d.system->TransitionLabel(k) + " guard is " + FormatNumber(g);
        return -1;
      }
      gout[i] = g;
    }
    return 0;
  });
}

// Keeps CVODES's last error message instead of printing it; warnings are dropped.
void KeepErrorMessage(int error_code, const char* module, const char* function, char* message,
                      void* user_data) {
  if (error_code >= 0) return;
  static_cast<std::string*>(user_data)->assign(std::string(module) + "/" + function + ": " +
                                               message);
}

// CVODES objects for one state size; members are destroyed in reverse order, context last.
struct Workspace {
  Workspace(const EventSimulatorOptions& options, int state_size, CallbackData* data)
      : n(state_size) {
    state = MakeSerialVector(n, context.get());
    N_VConst(0.0, state.get());
    const bool bdf = options.method == EventSimulatorOptions::Method::kBdf;
    memory.reset(CVodeCreate(bdf ? CV_BDF : CV_ADAMS, context.get()));
    CheckSundialsCreated(memory.get(), "CVodeCreate");
    void* mem = memory.get();
    CheckSundialsFlag(CVodeSetErrHandlerFn(mem, KeepErrorMessage, &solver_message),
                      "CVodeSetErrHandlerFn");
    CheckSundialsFlag(CVodeInit(mem, Rhs, 0.0, state.get()), "CVodeInit");
    CheckSundialsFlag(CVodeSetUserData(mem, data), "CVodeSetUserData");
    CheckSundialsFlag(CVodeSStolerances(mem, options.rtol, options.atol), "CVodeSStolerances");
    CheckSundialsFlag(CVodeSetMaxNumSteps(mem, options.max_internal_steps), "CVodeSetMaxNumSteps");
    if (options.max_step > 0.0) {
      CheckSundialsFlag(CVodeSetMaxStep(mem, options.max_step), "CVodeSetMaxStep");
    }
    // BDF: no Jacobian function, CVODES's difference quotients, which also see the disturbance.
    AttachCorrector(mem, bdf, state.get(), context.get(), &corrector);
    // A guard that is zero where a mode starts (the foot on the ground at lift-off) is
    // expected, not worth a warning.
    CheckSundialsFlag(CVodeSetNoInactiveRootWarn(mem), "CVodeSetNoInactiveRootWarn");
  }

  // Root functions of one mode: one per transition out of it, with their directions.
  void SetRoots(const std::vector<Transition>& transitions, const std::vector<int>& active) {
    void* mem = memory.get();
    const int count = static_cast<int>(active.size());
    CheckSundialsFlag(CVodeRootInit(mem, count, count > 0 ? Roots : nullptr), "CVodeRootInit");
    if (count == 0) return;
    std::vector<int> directions(count);
    for (int i = 0; i < count; ++i) {
      directions[i] = RootDirection(transitions[active[i]].direction);
    }
    CheckSundialsFlag(CVodeSetRootDirection(mem, directions.data()), "CVodeSetRootDirection");
  }

  SundialsContext context;
  const int n;
  NVectorPtr state;
  CvodeCorrector corrector;
  CvodeMemoryPtr memory;
  std::string solver_message;
};

// How a segment of integration ended.
struct SegmentOutcome {
  enum class Kind { kReachedEnd, kEvent, kFailure } kind = Kind::kReachedEnd;
  double time = 0.0;    // Where it ended (the event time for kEvent).
  int transition = -1;  // For kEvent.
  std::string message;  // For kFailure.
};

}  // namespace

bool EventSimulatorOptions::IsValid(std::string* error) const {
  auto fail = [error](const std::string& message) {
    *error = message;
    return false;
  };
  if (method != Method::kAdams && method != Method::kBdf) return fail("method is unknown");
  if (!(rtol > 0.0 && rtol < 1.0)) {
    return fail("rtol = " + FormatNumber(rtol) + ": must be in (0, 1)");
  }
  if (!(atol > 0.0) || !std::isfinite(atol)) {
    return fail("atol = " + FormatNumber(atol) + ": must be > 0 and finite");
  }
  if (!(max_time > 0.0) || !std::isfinite(max_time)) {
    return fail("max_time = " + FormatNumber(max_time) + ": must be > 0 and finite");
  }
  if (!(control_interval > 0.0) || !std::isfinite(control_interval)) {
    return fail("control_interval = " + FormatNumber(control_interval) +
                ": must be > 0 and finite");
  }
  if (!(sample_interval >= 0.0) || !std::isfinite(sample_interval)) {
    return fail("sample_interval = " + FormatNumber(sample_interval) + ": must be >= 0 and finite");
  }
  if (max_events <= 0) {
    return fail("max_events = " + std::to_string(max_events) + ": must be > 0");
  }
  if (max_internal_steps <= 0) {
    return fail("max_internal_steps = " + std::to_string(max_internal_steps) + ": must be > 0");
  }
  if (!(max_step >= 0.0) || !std::isfinite(max_step)) {
    return fail("max_step = " + FormatNumber(max_step) + ": must be >= 0 and finite");
  }
  if (!(min_event_interval >= 0.0) || !std::isfinite(min_event_interval)) {
    return fail("min_event_interval = " + FormatNumber(min_event_interval) +
                ": must be >= 0 and finite");
  }
  return true;
}

std::string ToString(SimulationTermination termination) {
  switch (termination) {
    case SimulationTermination::kTimeLimit:
      return "time limit";
    case SimulationTermination::kFall:
      return "fall";
    case SimulationTermination::kEventLimit:
      return "event limit";
    case SimulationTermination::kNumericalFailure:
      return "numerical failure";
    case SimulationTermination::kZeno:
      return "Zeno";
    case SimulationTermination::kPolicyMismatch:
      return "policy mismatch";
  }
  return "unknown";
}

std::string SimulationResult::BriefReport() const {
  std::ostringstream out;
  out << "event simulation: " << ToString(termination) << " at t = " << final_time << " in mode "
      << final_mode << "; " << events.size() << " events, " << completed_cycles << " cycles; "
      << control_samples << " control samples, " << internal_steps << " CVODES steps, "
      << rhs_evaluations << " rhs evaluations, " << wall_time_seconds << " s";
  if (!message.empty()) out << " (" << message << ")";
  return out.str();
}

Disturbance MakePulseDisturbance(std::vector<ForcePulse> pulses, ForceInputMap input_map) {
  if (!input_map) throw std::invalid_argument("force pulse input map is null");
  Disturbance disturbance;
  for (std::size_t i = 0; i < pulses.size(); ++i) {
    const ForcePulse& p = pulses[i];
    const std::string label = "force pulse " + std::to_string(i);
    CheckFinite(label + " start", p.start);
    if (!(p.duration > 0.0) || !std::isfinite(p.duration)) {
      throw std::invalid_argument(label + " duration = " + FormatNumber(p.duration) +
                                  ": must be > 0 and finite");
    }
    CheckFinite(label + " value", p.value);
    disturbance.breakpoints.push_back(p.start);
    disturbance.breakpoints.push_back(p.start + p.duration);
  }
  disturbance.term = [pulses = std::move(pulses), map = std::move(input_map)](
                         int mode, double t, const Vector& x) -> Vector {
    Vector force;
    for (const ForcePulse& p : pulses) {
      if (t < p.start || t >= p.start + p.duration) continue;
      if (force.size() == 0) {
        force = p.value;
      } else {
        CheckSize("force pulse value", p.value.size(), force.size());
        force += p.value;
      }
    }
    if (force.size() == 0) return Vector::Zero(x.size());
    return map(mode, x, force);
  };
  return disturbance;
}

EventSimulator::EventSimulator(std::shared_ptr<const HybridSystem> system,
                               EventSimulatorOptions options)
    : system_(std::move(system)), options_(options) {
  std::string error;
  if (!options_.IsValid(&error)) {
    throw std::invalid_argument("event simulator options: " + error);
  }
  if (!system_) throw std::invalid_argument("event simulator: the system is null");
  system_->Validate();
  for (int k = 0; k < system_->transition_count(); ++k) {
    if (!system_->transitions[k].guard) {
      throw std::invalid_argument(system_->TransitionLabel(k) +
                                  " has no guard: the event simulator needs one on every "
                                  "transition");
    }
  }
}

SimulationResult EventSimulator::Simulate(int initial_mode, const Vector& x0,
                                          const EventControlLaw& law,
                                          const Disturbance& disturbance, const FallPredicate& fall,
                                          double t0) const {
  const int mode_count = system_->mode_count();
  if (initial_mode < 0 || initial_mode >= mode_count) {
    throw std::invalid_argument("initial_mode = " + std::to_string(initial_mode) +
                                ": expected in [0, " + std::to_string(mode_count - 1) + "]");
  }
  if (!law) throw std::invalid_argument("control law is null");
  internal::LawController controller(law, options_.control_interval, t0);
  return Run(initial_mode, x0, &controller, disturbance, fall, t0);
}

SimulationResult EventSimulator::Simulate(const Vector& x0, const Policy& policy,
                                          const Disturbance& disturbance, const FallPredicate& fall,
                                          double t0, int initial_phase) const {
  if (policy.phase_count() == 0) throw std::invalid_argument("policy has no phases");
  if (initial_phase < 0 || initial_phase >= policy.phase_count()) {
    throw std::invalid_argument("initial_phase = " + std::to_string(initial_phase) +
                                ": expected in [0, " + std::to_string(policy.phase_count() - 1) +
                                "]");
  }
  for (int j = 0; j < policy.phase_count(); ++j) {
    const std::string label = "policy phase " + std::to_string(j);
    const int mode = policy.mode(j);
    if (mode < 0 || mode >= system_->mode_count()) {
      throw std::invalid_argument(label + " mode = " + std::to_string(mode) +
                                  ": expected one of the system's, in [0, " +
                                  std::to_string(system_->mode_count() - 1) + "]");
    }
    CheckSize(label + " control size", policy.feedforward(j).front().size(),
              system_->modes[mode].dynamics->control_size());
  }
  internal::PolicyController controller(*system_, policy, initial_phase, t0);
  return Run(policy.mode(initial_phase), x0, &controller, disturbance, fall, t0);
}

SimulationResult EventSimulator::Run(int initial_mode, const Vector& x0,
                                     internal::SampledController* controller,
                                     const Disturbance& disturbance, const FallPredicate& fall,
                                     double t0) const {
  const auto wall_start = std::chrono::steady_clock::now();
  const int mode_count = system_->mode_count();
  CheckSize("x0", x0.size(), system_->modes[initial_mode].dynamics->state_size());
  CheckFinite("x0", x0);
  CheckFinite("t0", t0);
  std::vector<double> breakpoints = disturbance.breakpoints;
  for (std::size_t i = 0; i < breakpoints.size(); ++i) {
    CheckFinite("disturbance breakpoint " + std::to_string(i), breakpoints[i]);
  }
  std::sort(breakpoints.begin(), breakpoints.end());

  std::vector<std::vector<int>> outgoing(mode_count);
  for (int k = 0; k < static_cast<int>(system_->transitions.size()); ++k) {
    outgoing[system_->transitions[k].from_mode].push_back(k);
  }

  SimulationResult result;
  CallbackData data;
  data.system = system_.get();
  data.disturbance = &disturbance.term;
  std::unique_ptr<Workspace> workspace;

  int mode = initial_mode;
  Vector x = x0;
  Vector u;  // The control in effect; empty until the law is evaluated in the current mode.
  double t = t0;
  const double t_final = t0 + options_.max_time;
  bool after_event = false;  // The next control sample is the first after an event.
  double last_record = -std::numeric_limits<double>::infinity();
  bool finished = false;
  // A transition back into its own mode whose reset is checked at the next control sample
  // (where the control the state moves under is known); -1: none.
  int check_reset = -1;

  auto finish = [&](SimulationTermination termination, const std::string& message) {
    result.termination = termination;
    result.message = message;
    finished = true;
  };

  // Enters `mode` at time t: solver memory of its state size and its root functions.
  auto enter_mode = [&]() {
    const int n = system_->modes[mode].dynamics->state_size();
    if (!workspace || workspace->n != n) {
      workspace.reset();
      workspace = std::make_unique<Workspace>(options_, n, &data);
    }
    data.dynamics = system_->modes[mode].dynamics.get();
    data.f.resize(n);  // the model's output, preallocated
    data.active = &outgoing[mode];
    data.mode = mode;
    workspace->SetRoots(system_->transitions, outgoing[mode]);
    u.resize(0);
  };

  // Integrates from t to t_end with the current u; on return x holds the state at the
  // outcome's time.
  auto integrate_segment = [&](double t_end) {
    SegmentOutcome outcome;
    void* mem = workspace->memory.get();
    N_Vector y = workspace->state.get();
    View(y) = x;
    data.u = u;
    data.segment_start = t;
    data.segment_end = t_end;
    data.error.clear();
    data.bad_input = nullptr;
    workspace->solver_message.clear();
    const std::vector<int>& active = outgoing[mode];
    std::vector<double> g_start(active.size());
    for (std::size_t i = 0; i < active.size(); ++i) {
      g_start[i] = system_->transitions[active[i]].guard->Evaluate(x, nullptr);
    }

    CheckSundialsFlag(CVodeReInit(mem, t, y), "CVodeReInit");
    CheckSundialsFlag(CVodeSetStopTime(mem, t_end), "CVodeSetStopTime");
    realtype t_reached = t;
    const int flag = CVode(mem, t_end, y, &t_reached, CV_NORMAL);
    if (data.bad_input) std::rethrow_exception(data.bad_input);
    long steps = 0, rhs = 0;
    CheckSundialsFlag(CVodeGetNumSteps(mem, &steps), "CVodeGetNumSteps");
    CheckSundialsFlag(CVodeGetNumRhsEvals(mem, &rhs), "CVodeGetNumRhsEvals");
    result.internal_steps += steps;
    result.rhs_evaluations += rhs;
    try {
      std::string detail = "at t = " + FormatNumber(t_reached) + " in " + system_->ModeLabel(mode);
      if (!data.error.empty()) detail += "; " + data.error;
      if (!workspace->solver_message.empty()) detail += "; " + workspace->solver_message;
      CheckSundialsFlag(flag, "CVode", detail);
    } catch (const SundialsError& e) {
      outcome.kind = SegmentOutcome::Kind::kFailure;
      outcome.time = t_reached;
      outcome.message = e.what();
      x = View(y);
      return outcome;
    }
    x = View(y);
    if (flag == CV_ROOT_RETURN) {
      std::vector<int> found(active.size(), 0);
      CheckSundialsFlag(CVodeGetRootInfo(mem, found.data()), "CVodeGetRootInfo");
      for (std::size_t i = 0; i < active.size(); ++i) {
        if (found[i] != 0) {
          outcome.kind = SegmentOutcome::Kind::kEvent;
          outcome.time = t_reached;
          outcome.transition = active[i];
          return outcome;
        }
      }
    }
    outcome.time = t_end;
    // A guard that lands exactly on zero at the segment's end is not reported by CVODES (its
    // sign has not changed), nor at the next start (a zero there only deactivates the guard):
    // such a crossing fires here.
    for (std::size_t i = 0; i < active.size(); ++i) {
      const Transition& tr = system_->transitions[active[i]];
      if (BeforeCrossing(tr.direction, g_start[i]) && tr.guard->Evaluate(x, nullptr) == 0.0) {
        outcome.kind = SegmentOutcome::Kind::kEvent;
        outcome.transition = active[i];
        return outcome;
      }
    }
    return outcome;
  };

  try {
    enter_mode();
    while (!finished) {
      // A control sample: at t0, at the controller's sample instants, or at an event.
      if (fall && fall(mode, t, x)) {
        finish(SimulationTermination::kFall,
               "fall predicate true at t = " + FormatNumber(t) + " in " + system_->ModeLabel(mode));
        break;
      }
      if (t >= t_final - TimeTolerance(t_final)) {
        finish(SimulationTermination::kTimeLimit, "");
        break;
      }
      u = controller->Control(mode, t, x);
      ++result.control_samples;
      CheckSize("control law output in " + system_->ModeLabel(mode), u.size(),
                system_->modes[mode].dynamics->control_size());
      if (!u.allFinite()) {
        finish(SimulationTermination::kNumericalFailure, "control law returned " + FormatVector(u) +
                                                             " at t = " + FormatNumber(t) + " in " +
                                                             system_->ModeLabel(mode));
        break;
      }
      if (check_reset >= 0) {
        // The guard just crossed is active again. CVODES fires it only on a sign change in its
        // direction, so a state on its far side (or on it) that moves further in is never
        // caught again: the ball falls through the floor and the run would end "normally".
        const Transition& tr = system_->transitions[check_reset];
        const double side = tr.direction == CrossingDirection::kFalling ? 1.0 : -1.0;
        Vector gradient;
        const double g = EvaluateGuard(system_->TransitionLabel(check_reset) + " guard", *tr.guard,
                                       x, &gradient);
        Vector f(system_->modes[mode].dynamics->state_size());
        system_->modes[mode].dynamics->Evaluate(x, u, &f, nullptr, nullptr);
        CheckDynamicsOutput(*system_->modes[mode].dynamics, &f, nullptr, nullptr);
        const double rate = f.allFinite() ? gradient.dot(f) : 0.0;  // dg/dt along the flow
        check_reset = -1;
        if (side * g <= 0.0 && side * rate <= 0.0) {
          finish(SimulationTermination::kZeno,
                 system_->TransitionLabel(result.events.back().transition) +
                     ": the reset at t = " + FormatNumber(t) + " left the state on the far side " +
                     "of the guard it crossed and moving into it (g = " + FormatNumber(g) +
                     ", dg/dt = " + FormatNumber(rate) + "): the guard would be lost");
          break;
        }
      }
      if (options_.sample_interval == 0.0 ||
          t >= last_record + options_.sample_interval - TimeTolerance(t) ||
          (after_event && options_.record_event_samples)) {
        result.samples.push_back({t, mode, x, u});
        last_record = t;
      }
      after_event = false;

      double t_sample = controller->NextSample();
      if (t_sample > t_final - TimeTolerance(t_final)) t_sample = t_final;
      bool event = false;
      while (!finished && !event && t < t_sample - TimeTolerance(t_sample)) {
        double t_end = t_sample;
        const auto next =
            std::upper_bound(breakpoints.begin(), breakpoints.end(), t + TimeTolerance(t));
        // A breakpoint inside the interval ends the segment; one within the tolerance of
        // the sample replaces it, so that pulse edges are exact.
        if (next != breakpoints.end() && *next <= t_end + TimeTolerance(t_end)) t_end = *next;
        const SegmentOutcome outcome = integrate_segment(t_end);
        if (outcome.kind == SegmentOutcome::Kind::kFailure) {
          t = outcome.time;
          finish(SimulationTermination::kNumericalFailure, outcome.message);
          break;
        }
        t = outcome.time;
        if (outcome.kind == SegmentOutcome::Kind::kReachedEnd) continue;

        event = true;
        const Transition& tr = system_->transitions[outcome.transition];
        SimulationEvent record;
        record.time = t;
        record.transition = outcome.transition;
        record.from_mode = mode;
        record.to_mode = tr.to_mode;
        record.state_before = x;
        if (tr.jump) {
          SizeJumpOutput(*tr.jump, &record.state_after, nullptr);
          tr.jump->Evaluate(x, &record.state_after, nullptr);
          CheckSize(
              system_->TransitionLabel(outcome.transition) + " jump JumpMap::Evaluate: x_plus",
              record.state_after.size(), system_->modes[tr.to_mode].dynamics->state_size());
        } else {
          record.state_after = x;
        }
        x = record.state_after;
        const double since_previous = result.events.empty()
                                          ? std::numeric_limits<double>::infinity()
                                          : t - result.events.back().time;
        result.events.push_back(record);
        if (tr.completes_cycle) ++result.completed_cycles;
        mode = tr.to_mode;
        enter_mode();
        after_event = true;
        std::string not_followed;
        const bool followed = controller->OnEvent(mode, t, &not_followed);
        if (!x.allFinite()) {
          finish(SimulationTermination::kNumericalFailure,
                 system_->TransitionLabel(outcome.transition) + " jump returned " +
                     FormatVector(x) + " at t = " + FormatNumber(t));
        } else if (since_previous < options_.min_event_interval) {
          finish(SimulationTermination::kZeno,
                 "events accumulating: " + system_->TransitionLabel(outcome.transition) +
                     " at t = " + FormatNumber(t) + ", " + FormatNumber(since_previous) +
                     " s after the previous event (min_event_interval = " +
                     FormatNumber(options_.min_event_interval) + ")");
        } else if (!followed) {
          finish(SimulationTermination::kPolicyMismatch, not_followed);
        } else if (static_cast<int>(result.events.size()) >= options_.max_events) {
          finish(SimulationTermination::kEventLimit,
                 std::to_string(result.events.size()) + " events");
        } else if (tr.to_mode == tr.from_mode && tr.direction != CrossingDirection::kEither) {
          check_reset = outcome.transition;
        }
      }
      if (!event) controller->Advance();
    }
  } catch (const SundialsError& e) {
    // A solver set-up call failed: numerical, not bad input.
    finish(SimulationTermination::kNumericalFailure, e.what());
  }

  result.final_time = t;
  result.final_mode = mode;
  result.final_state = x;
  result.samples.push_back({t, mode, x, u});
  result.wall_time_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  return result;
}

std::vector<SimulationResult> SimulatePolicies(const std::shared_ptr<const HybridSystem>& system,
                                               const std::vector<PolicyRun>& runs, int threads) {
  if (threads < 1) {
    throw std::invalid_argument("threads = " + std::to_string(threads) + ": must be >= 1");
  }
  std::vector<SimulationResult> results(runs.size());
  std::vector<std::exception_ptr> failures(runs.size());
  std::atomic<std::size_t> next{0};
  const auto work = [&](int) {
    for (std::size_t i; (i = next++) < runs.size();) {
      const PolicyRun& run = runs[i];
      try {
        results[i] =
            EventSimulator(system, run.options)
                .Simulate(run.x0, run.policy, run.disturbance, run.fall, run.t0, run.initial_phase);
      } catch (...) {
        failures[i] = std::current_exception();
      }
    }
  };
  const int count =
      static_cast<int>(std::min<std::size_t>(threads, std::max<std::size_t>(1, runs.size())));
  WorkerPool pool(count);
  pool.Run(count, work);
  for (const std::exception_ptr& failure : failures)
    if (failure) std::rethrow_exception(failure);
  return results;
}

}  // namespace multiphase
