// hybrid/: the problem (phases, switches, costs, jumps), trajectories, the hybrid iLQR, the
// individual driver, the event-based simulator.
#include <pybind11/numpy.h>
#include <pybind11/stl_bind.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <string>
#include <utility>

#include "hybrid/derivative_check.h"
#include "hybrid/event_simulator.h"
#include "hybrid/guard.h"
#include "hybrid/hybrid_system.h"
#include "hybrid/ilqr.h"
#include "hybrid/individual.h"
#include "hybrid/jumps.h"
#include "hybrid/periodic_gains.h"
#include "hybrid/point_costs.h"
#include "hybrid/policy.h"
#include "hybrid/problem.h"
#include "hybrid/rollout.h"
#include "integrators/validation.h"
#include "python/binding_support.h"
#include "python/python_dynamics.h"
#include "python/python_parts.h"
#include "python/solvers.h"

namespace multiphase {
namespace python {
namespace {

// A field holding shared_ptr<const T> as a property of shared_ptr<T> (pybind11's holders are
// non-const); None is a null pointer.
template <class T, class Class, class Owner>
void DefSharedField(Class& cls, const char* name, std::shared_ptr<const T> Owner::*field,
                    const char* doc) {
  cls.def_property(
      name, [field](const Owner& o) { return std::const_pointer_cast<T>(o.*field); },
      [field](Owner& o, std::shared_ptr<T> value) { o.*field = std::move(value); }, doc);
}

// Phase `phase` of the problem and its mode exist (HybridProblem::mode does not check).
void CheckPhaseMode(const HybridProblem& p, int phase) {
  if (!p.system) throw std::invalid_argument("problem has no system");
  if (phase < 0 || phase >= p.phase_count()) {
    throw std::invalid_argument("phase = " + std::to_string(phase) + ": expected in [0, " +
                                std::to_string(p.phase_count()) + ")");
  }
  const int mode = p.phases[phase].mode;
  if (mode < 0 || mode >= p.system->mode_count()) {
    throw std::invalid_argument("phase " + std::to_string(phase) +
                                " mode = " + std::to_string(mode) + ": expected in [0, " +
                                std::to_string(p.system->mode_count()) + ")");
  }
}

py::list UpdateFeedforward(const IlqrSolution& s) {
  py::list out;
  for (const auto& phase : s.feedforward) {
    out.append(py::cast(StackRows(phase, phase.empty() ? 0 : phase.front().size())));
  }
  return out;
}

const HybridProblem& ProblemOf(const IlqrSolution& s) {
  if (!s.problem) {
    throw std::invalid_argument(
        "the solution has no problem (not made by a solver): use "
        "trajectory.state_times(problem, phase)");
  }
  return *s.problem;
}

// The times of a trajectory of `problem`: phase j's states at T_{j-1} + k h_j (k = 0..n_j, the
// last exactly T_j) or its controls at the steps' starts (k < n_j), T_0 the initial time; all
// phases one after the other for no phase (the switch instants twice among the states: the
// pre-jump state of one phase, the post-jump state of the next).
Vector TrajectoryTimes(const HybridProblem& p, const Trajectory& t, std::optional<int> phase,
                       bool states) {
  CheckSize("trajectory phases", static_cast<Eigen::Index>(t.phases.size()), p.phase_count());
  for (int j = 0; j < p.phase_count(); ++j) {
    const size_t steps = states ? t.phases[j].x.size() : t.phases[j].u.size();
    CheckSize("trajectory phase " + std::to_string(j) + (states ? " states" : " controls"),
              static_cast<Eigen::Index>(steps), p.phases[j].steps + (states ? 1 : 0));
  }
  if (phase && (*phase < 0 || *phase >= p.phase_count())) {
    throw std::invalid_argument("phase = " + std::to_string(*phase) + ": expected in [0, " +
                                std::to_string(p.phase_count()) + ")");
  }
  std::vector<double> out;
  double start = p.initial_time;
  for (int j = 0; j < p.phase_count(); ++j) {
    const Phase& ph = p.phases[j];
    if (!phase || *phase == j) {
      for (int k = 0; k < ph.steps; ++k) out.push_back(start + k * ph.step_length());
      if (states) out.push_back(start + ph.duration);
    }
    start += ph.duration;
  }
  return Eigen::Map<const Vector>(out.data(), static_cast<Eigen::Index>(out.size()));
}

// The rows of every phase's states (or controls) one after the other.
Matrix StackPhases(const Trajectory& t, bool states) {
  std::vector<Vector> rows;
  for (const PhaseTrajectory& p : t.phases) {
    const std::vector<Vector>& part = states ? p.x : p.u;
    rows.insert(rows.end(), part.begin(), part.end());
  }
  return StackRows(rows, rows.empty() ? 0 : rows.front().size());
}

template <class Record>
py::list Records(const std::vector<Record>& records) {
  py::list out;
  for (const Record& r : records) out.append(py::cast(r));
  return out;
}

void BindCostsAndJumps(py::module_& m) {
  py::class_<PointCost, std::shared_ptr<PointCost>>(
      m, "PointCost", "A cost on one state: via points psi_j(x(T_j-)) and the terminal phi.")
      .def_property_readonly("state_size", &PointCost::state_size)
      .def(
          "evaluate",
          [](const PointCost& c, const Vector& x) {
            CheckSize("state x", x.size(), c.state_size());
            double value = 0.0;
            Vector gradient(x.size());  // outputs arrive sized (point_costs.h)
            Matrix hessian(x.size(), x.size());
            try {
              c.Evaluate(x, &value, &gradient, &hessian);
            } catch (const PythonModelError& e) {
              throw py::error_already_set(e.error());  // the Python exception itself
            }
            return py::make_tuple(value, gradient, hessian);
          },
          py::arg("x"), "(value, gradient, hessian) at x.");
  py::class_<QuadraticPointCost, PointCost, std::shared_ptr<QuadraticPointCost>>(
      m, "QuadraticPointCost", "(x - target)' Q (x - target), Q symmetric positive semidefinite.")
      .def(py::init<const Matrix&, const Vector&>(), py::arg("Q"), py::arg("target"));
  py::class_<QuadraticRunningCost, RunningCost, std::shared_ptr<QuadraticRunningCost>>(
      m, "QuadraticRunningCost",
      "(x - x_ref)' Q (x - x_ref) + (u - u_ref)' R (u - u_ref), Q and R symmetric positive "
      "semidefinite.")
      .def(py::init<const Matrix&, const Vector&, const Matrix&, const Vector&>(), py::arg("Q"),
           py::arg("x_ref"), py::arg("R"), py::arg("u_ref"));

  py::class_<JumpMap, std::shared_ptr<JumpMap>>(m, "JumpMap",
                                                "x(T+) = Delta(x(T-)) at a switch, Jacobian Gamma.")
      .def_property_readonly("input_size", &JumpMap::input_size)
      .def_property_readonly("output_size", &JumpMap::output_size)
      .def(
          "evaluate",
          [](const JumpMap& j, const Vector& x_minus) {
            CheckSize("state x_minus", x_minus.size(), j.input_size());
            Vector x_plus;
            Matrix jacobian;
            SizeJumpOutput(j, &x_plus, &jacobian);
            try {
              j.Evaluate(x_minus, &x_plus, &jacobian);
            } catch (const PythonModelError& e) {
              throw py::error_already_set(e.error());
            }
            return py::make_tuple(x_plus, jacobian);
          },
          py::arg("x_minus"), "(x_plus, Gamma) at x_minus.");
  py::class_<AffineJump, JumpMap, std::shared_ptr<AffineJump>>(m, "AffineJump",
                                                               "x+ = Gamma x- + gamma.")
      .def(py::init<const Matrix&, const Vector&>(), py::arg("Gamma"), py::arg("gamma"))
      .def_static(
          "identity", [](int n) { return std::make_shared<AffineJump>(AffineJump::Identity(n)); },
          py::arg("n"));
  BindPythonCosts(m);
}

void BindSystem(py::module_& m) {
  py::enum_<CrossingDirection>(m, "CrossingDirection",
                               "Which zero crossings of a guard trigger its transition.")
      .value(MULTIPHASE_ENUM_VALUE(CrossingDirection, kRising))
      .value(MULTIPHASE_ENUM_VALUE(CrossingDirection, kFalling))
      .value(MULTIPHASE_ENUM_VALUE(CrossingDirection, kEither));

  py::class_<Guard, std::shared_ptr<Guard>>(
      m, "Guard", "g(x) on the state of the mode a transition leaves, and its gradient (guard.h).")
      .def_property_readonly("state_size", &Guard::state_size)
      .def(
          "evaluate",
          [](const Guard& g, const Vector& x) {
            Vector gradient;
            const double value = EvaluateGuard("guard", g, x, &gradient);
            return py::make_tuple(value, gradient);
          },
          py::arg("x"),
          "(g, gradient) at x, checked as the C++ EvaluateGuard: ValueError on an x or a "
          "gradient of the wrong size, or a non-finite value.");
  py::class_<AffineGuard, Guard, std::shared_ptr<AffineGuard>>(
      m, "AffineGuard", "g(x) = a' x + b, e.g. a wall at position p: a = e_position, b = -p.")
      .def(py::init<const Vector&, double>(), py::arg("a"), py::arg("b"));
  BindPythonGuard(m);

  py::class_<Mode> mode(m, "Mode",
                        "A mode of a HybridSystem: a name and its flow (hybrid_system.h).");
  mode.def_readwrite("name", &Mode::name);
  DefSharedField<Dynamics>(mode, "dynamics", &Mode::dynamics, "Required.");
  DefKeywordInit(mode, {});

  py::class_<Transition> transition(
      m, "Transition",
      "from_mode -> to_mode when guard(x) crosses zero in `direction`, then x+ = jump(x-) "
      "(hybrid_system.h).");
  transition.def_readwrite("name", &Transition::name)
      .def_readwrite("from_mode", &Transition::from_mode)
      .def_readwrite("to_mode", &Transition::to_mode)
      .def_readwrite("direction", &Transition::direction)
      .def_readwrite("completes_cycle", &Transition::completes_cycle);
  DefSharedField<Guard>(transition, "guard", &Transition::guard,
                        "None: a switch at an instant only (the simulator needs a guard).");
  DefSharedField<JumpMap>(transition, "jump", &Transition::jump, "None: identity.");
  DefKeywordInit(transition, {});

  py::bind_vector<std::vector<Mode>>(m, "ModeList");
  py::bind_vector<std::vector<Transition>>(m, "TransitionList");
  py::implicitly_convertible<py::list, std::vector<Mode>>();
  py::implicitly_convertible<py::list, std::vector<Transition>>();

  py::class_<HybridSystem, std::shared_ptr<HybridSystem>> system(m, "HybridSystem", R"doc(
A hybrid system described once: its modes and transitions (hybrid_system.h), shared by the
problems on it (HybridProblem.system) and the EventSimulator. HybridSystem(modes=[...],
transitions=[...]) is validated (ValueError with the C++ message); HybridSystem() is empty, for
add_mode and add_transition. modes and transitions are lists that refer to the system's own: a
system in use is shared, so change a copy (copy.copy(system)) and assign it.)doc");
  system
      .def(py::init([](const py::kwargs& kwargs) {
             auto value = std::make_shared<HybridSystem>();
             SetFields(py::cast(value.get(), py::return_value_policy::reference), kwargs);
             if (!kwargs.empty()) value->Validate();
             return value;
           }),
           "Keyword arguments set the fields of the same name; with any, the system is "
           "validated.")
      .def_readwrite("modes", &HybridSystem::modes)
      .def_readwrite("transitions", &HybridSystem::transitions)
      .def(
          "add_mode",
          [](HybridSystem& s, std::string name, std::shared_ptr<Dynamics> dynamics) {
            return s.AddMode(std::move(name), std::move(dynamics));
          },
          py::arg("name"), py::arg("dynamics"), "Appends a mode; returns its index.")
      .def("add_transition", &HybridSystem::AddTransition, py::arg("transition"),
           "Appends a transition; returns its index.")
      .def("validate", &HybridSystem::Validate, "ValueError naming what is wrong.")
      .def_property_readonly("mode_count", &HybridSystem::mode_count)
      .def_property_readonly("transition_count", &HybridSystem::transition_count)
      .def("transitions_from", &HybridSystem::TransitionsFrom, py::arg("mode"))
      .def("find_transition", &HybridSystem::FindTransition, py::arg("from_mode"),
           py::arg("to_mode"), "The one transition between the modes (else ValueError).")
      .def("mode_label", &HybridSystem::ModeLabel, py::arg("mode"))
      .def("transition_label", &HybridSystem::TransitionLabel, py::arg("transition"))
      .def("__repr__",
           [](const HybridSystem& s) {
             std::string out = "HybridSystem(modes=[";
             for (int i = 0; i < s.mode_count(); ++i) out += (i ? ", " : "") + s.ModeLabel(i);
             out += "], transitions=[";
             for (int k = 0; k < s.transition_count(); ++k) {
               const Transition& t = s.transitions[k];
               out += (k ? ", " : "") + s.TransitionLabel(k) + ": " + std::to_string(t.from_mode) +
                      " -> " + std::to_string(t.to_mode);
             }
             return out + "])";
           })
      .def("__copy__", [](const HybridSystem& s) { return std::make_shared<HybridSystem>(s); })
      .def(
          "__deepcopy__",
          [](const HybridSystem& s, py::dict) { return std::make_shared<HybridSystem>(s); },
          py::arg("memo"));
}

void BindProblem(py::module_& m) {
  py::class_<Phase> phase(m, "Phase",
                          "One phase: the system's mode it runs, running cost, steps n_j, "
                          "duration tau_j, time cost weight, control bounds, nominal control "
                          "(problem.h).");
  phase.def_readwrite("name", &Phase::name)
      .def_readwrite("mode", &Phase::mode, "Index into the system's modes.")
      .def_readwrite("steps", &Phase::steps)
      .def_readwrite("duration", &Phase::duration)
      .def_readwrite("time_cost_weight", &Phase::time_cost_weight)
      .def_readwrite("control_lower", &Phase::control_lower)
      .def_readwrite("control_upper", &Phase::control_upper)
      .def_readwrite("nominal_control", &Phase::nominal_control)
      .def_property_readonly("step_length", &Phase::step_length);
  DefSharedField<RunningCost>(phase, "running_cost", &Phase::running_cost, "None: no cost.");
  DefKeywordInit(phase, {});

  py::class_<Switch> sw(m, "Switch",
                        "Between two phases: the system's transition (its jump) and a via-point "
                        "cost.");
  sw.def_readwrite("transition", &Switch::transition,
                   "Index into the system's transitions; -1: the one between the two modes.");
  DefSharedField<PointCost>(sw, "via_cost", &Switch::via_cost, "None: none.");
  DefKeywordInit(sw, {});

  py::bind_vector<std::vector<Phase>>(m, "PhaseList");
  py::bind_vector<std::vector<Switch>>(m, "SwitchList");
  py::implicitly_convertible<py::list, std::vector<Phase>>();
  py::implicitly_convertible<py::list, std::vector<Switch>>();

  py::class_<HybridProblem> problem(
      m, "HybridProblem",
      "A system, the phases (each a mode of it) and the switches between them (len(phases) - "
      "1), a terminal cost, the initial state (problem.h). phases and switches are lists that "
      "refer to the problem's own.");
  problem.def_readwrite("initial_state", &HybridProblem::initial_state)
      .def_readwrite("initial_time", &HybridProblem::initial_time)
      .def_readwrite("phases", &HybridProblem::phases)
      .def_readwrite("switches", &HybridProblem::switches)
      .def("validate", &HybridProblem::Validate, "ValueError naming what is wrong.")
      .def_property_readonly("phase_count", &HybridProblem::phase_count)
      .def_property_readonly("total_steps", &HybridProblem::total_steps)
      .def("durations", &HybridProblem::durations)
      .def("set_durations", &HybridProblem::set_durations, py::arg("durations"))
      .def("switch_times", &HybridProblem::switch_times, "T_1, ..., T_K, T_f.")
      .def(
          "dynamics",
          [](const HybridProblem& p, int phase_index) {
            CheckPhaseMode(p, phase_index);
            return std::const_pointer_cast<Dynamics>(p.mode(phase_index).dynamics);
          },
          py::arg("phase"), "The dynamics of phase `phase`'s mode.")
      .def(
          "transition_index",
          [](const HybridProblem& p, int switch_index) {
            if (!p.system) throw std::invalid_argument("problem has no system");
            if (switch_index < 0 || switch_index >= static_cast<int>(p.switches.size())) {
              throw std::invalid_argument("switch = " + std::to_string(switch_index) +
                                          ": expected in [0, " + std::to_string(p.switches.size()) +
                                          ")");
            }
            return p.transition_index(switch_index);
          },
          py::arg("switch"), "The system's transition at switch `switch`.");
  DefSharedField<HybridSystem>(problem, "system", &HybridProblem::system,
                               "Required: the modes and transitions (shared).");
  DefSharedField<PointCost>(problem, "terminal_cost", &HybridProblem::terminal_cost, "None: none.");
  DefKeywordInit(problem, {});
  m.def("clamp_to_bounds", &ClampToBounds, py::arg("phase"), py::arg("u"));

  py::class_<CostBreakdown>(m, "CostBreakdown", "J split into its parts.")
      .def_readonly("running", &CostBreakdown::running)
      .def_readonly("via", &CostBreakdown::via)
      .def_readonly("terminal", &CostBreakdown::terminal)
      .def_readonly("time", &CostBreakdown::time)
      .def_readonly("phase_running", &CostBreakdown::phase_running)
      .def_readonly("switch_via", &CostBreakdown::switch_via)
      .def("total", &CostBreakdown::total);
  py::class_<PhaseTrajectory>(m, "PhaseTrajectory", "One phase's states, controls, step costs.")
      .def_property_readonly(
          "x",
          [](const PhaseTrajectory& p) {
            return StackRows(p.x, p.x.empty() ? 0 : p.x.front().size());
          },
          "(n_j + 1, n): x_{j,0} post-jump ... x_{j,n_j} pre-jump.")
      .def_property_readonly(
          "u",
          [](const PhaseTrajectory& p) {
            return StackRows(p.u, p.u.empty() ? 0 : p.u.front().size());
          },
          "(n_j, m): the control held over each step.")
      .def_property_readonly(
          "step_cost",
          [](const PhaseTrajectory& p) {
            return Vector(Eigen::Map<const Vector>(p.step_cost.data(),
                                                   static_cast<Eigen::Index>(p.step_cost.size())));
          },
          "(n_j,): the running cost of each step.")
      .def_readonly("duration", &PhaseTrajectory::duration,
                    "tau_j of the rollout that wrote it (0: not recorded).");
  py::class_<Trajectory>(m, "Trajectory", "Per phase: states, controls, step costs; the cost.")
      .def_readonly("phases", &Trajectory::phases)
      .def_readonly("cost", &Trajectory::cost)
      .def(
          "controls", [](const Trajectory& t) { return ControlsToPython(t.controls()); },
          "Per phase a (n_j, m) array.")
      .def_property_readonly("final_state", &Trajectory::final_state)
      .def(
          "stacked_states", [](const Trajectory& t) { return StackPhases(t, true); },
          "(sum_j (n_j + 1), n): every phase's states one after the other (each switch's pre- "
          "and post-jump states both); ValueError if the phases' state sizes differ.")
      .def(
          "stacked_controls", [](const Trajectory& t) { return StackPhases(t, false); },
          "(sum_j n_j, m): every phase's controls one after the other.")
      .def(
          "state_times",
          [](const Trajectory& t, const HybridProblem& of, std::optional<int> j) {
            return TrajectoryTimes(of, t, j, true);
          },
          py::arg("problem"), py::arg("phase") = py::none(),
          "The times of phases[phase].x on `problem` (the problem of the trajectory: its "
          "initial time and durations): T_{j-1} + k h_j for k = 0..n_j, the last exactly T_j. "
          "None: all phases, as stacked_states() (each switch instant twice). "
          "IlqrSolution.state_times(phase) needs no problem.")
      .def(
          "control_times",
          [](const Trajectory& t, const HybridProblem& of, std::optional<int> j) {
            return TrajectoryTimes(of, t, j, false);
          },
          py::arg("problem"), py::arg("phase") = py::none(),
          "The start times T_{j-1} + k h_j (k < n_j) of the steps of phases[phase].u, over which "
          "each control is held; None: all phases, as stacked_controls().");

  py::class_<Linearization, std::shared_ptr<Linearization>>(
      m, "Linearization", "The derivatives of everything J depends on, at one trajectory.")
      .def_readonly("steps", &Linearization::steps, "Per phase per step a StepResult.")
      .def_readonly("jump_jacobians", &Linearization::jump_jacobians)
      .def_readonly("via_gradients", &Linearization::via_gradients)
      .def_readonly("via_hessians", &Linearization::via_hessians)
      .def_readonly("terminal_gradient", &Linearization::terminal_gradient)
      .def_readonly("terminal_hessian", &Linearization::terminal_hessian);

  m.def(
      "nominal_controls",
      [](const HybridProblem& p) { return ControlsToPython(NominalControls(p)); },
      py::arg("problem"), "Each phase's nominal control (zero if none), clamped into the bounds.");
  m.def(
      "resample_controls",
      [](py::handle controls, const HybridProblem& target) {
        return ControlsToPython(ResampleControls(ControlsFromPython(controls), target));
      },
      py::arg("controls"), py::arg("target"),
      "Each phase's controls moved onto the step counts of `target` (exact averages).");
}

void BindPolicy(py::module_& m) {
  py::enum_<PolicyIndexing>(m, "PolicyIndexing", "What time into a phase means (policy.h).")
      .value(MULTIPHASE_ENUM_VALUE(PolicyIndexing, kTimeInPhase))
      .value(MULTIPHASE_ENUM_VALUE(PolicyIndexing, kTimeSinceEvent));
  py::enum_<PastPhaseEnd>(m, "PastPhaseEnd", "The reference past a phase's end (policy.h).")
      .value(MULTIPHASE_ENUM_VALUE(PastPhaseEnd, kHold))
      .value(MULTIPHASE_ENUM_VALUE(PastPhaseEnd, kExtrapolate));

  py::class_<PolicyOptions> options(m, "PolicyOptions",
                                    "How a Policy is indexed and run; each field in policy.h.");
  options.def_readwrite(MULTIPHASE_FIELD(PolicyOptions, indexing))
      .def_readwrite(MULTIPHASE_FIELD(PolicyOptions, past_end))
      .def_readwrite(MULTIPHASE_FIELD(PolicyOptions, cyclic))
      .def_readwrite(MULTIPHASE_FIELD(PolicyOptions, feedback_scale))
      .def_readwrite(MULTIPHASE_FIELD(PolicyOptions, ignored_states));
  DefKeywordInit(options, std::function<void(const PolicyOptions&)>(&CheckValid<PolicyOptions>));
  DefIsValid(options);

  py::class_<Policy>(m, "Policy", R"doc(
u = u_ff,k + s L_k (x - x_ref,k), clamped into the phase's bounds (policy.h): the one feedback
policy type of the optimizer's rollouts and the EventSimulator.

Policy(problem, reference, gains, options=PolicyOptions()): `reference` a Trajectory of
`problem`, gains per phase a (n_j, m, n) array (IlqrSolution.gains); ValueError with the C++
message on sizes that do not match. IlqrSolution.make_policy(problem, options) builds the
iLQR's own.)doc")
      .def(py::init<>(), "An empty policy (no phases).")
      .def(py::init([](const HybridProblem& problem, const Trajectory& reference, py::handle gains,
                       const PolicyOptions& policy_options) {
             return Policy(problem, reference, MatricesFromPython(gains, "gains"), policy_options);
           }),
           py::arg("problem"), py::arg("reference"), py::arg("gains"),
           py::arg("options") = PolicyOptions{})
      .def("control_at_step", &Policy::ControlAtStep, py::arg("phase"), py::arg("step"),
           py::arg("x"), "u at step `step` of phase `phase`, as in a time-based rollout.")
      .def("control_at_time", &Policy::ControlAtTime, py::arg("phase"), py::arg("time_in_phase"),
           py::arg("x"), "u at time `time_in_phase` into phase `phase` (options.indexing).")
      .def_property_readonly("phase_count", &Policy::phase_count)
      .def("mode", &Policy::mode, py::arg("phase"))
      .def("steps", &Policy::steps, py::arg("phase"))
      .def("duration", &Policy::duration, py::arg("phase"))
      .def("step_length", &Policy::step_length, py::arg("phase"))
      .def("next_phase", &Policy::NextPhase, py::arg("phase"),
           "phase + 1; after the last, 0 if cyclic, else -1.")
      .def_property("options", &Policy::options, &Policy::set_options,
                    "Assigning checks them (ValueError).")
      .def(
          "feedforward",
          [](const Policy& p, int phase) {
            const std::vector<Vector>& u = p.feedforward(phase);
            return StackRows(u, u.empty() ? 0 : u.front().size());
          },
          py::arg("phase"),
          "(n_j, m): u_ff of each step, the controls the policy plays at x = x_ref (a "
          "solution's policy: its optimal controls u_opt; not IlqrSolution.update_feedforward, "
          "the iLQR's last correction).")
      .def(
          "reference",
          [](const Policy& p, int phase) {
            const std::vector<Vector>& x = p.reference(phase);
            return StackRows(x, x.empty() ? 0 : x.front().size());
          },
          py::arg("phase"), "(n_j + 1, n): x_ref of each step.")
      .def(
          "gains", [](const Policy& p) { return StackMatrices(p.gains()); },
          "Per phase a (n_j, m, n) array.")
      .def("__copy__", [](const Policy& p) { return Policy(p); })
      .def(
          "__deepcopy__", [](const Policy& p, py::dict) { return Policy(p); }, py::arg("memo"));

  py::class_<CycleEvents> events(m, "CycleEvents",
                                 "How the phases of a cycle end on event-based dynamics, and how "
                                 "it closes (periodic_gains.h).");
  events.def_readwrite("switch_guard_gradients", &CycleEvents::switch_guard_gradients)
      .def_readwrite("end_guard_gradient", &CycleEvents::end_guard_gradient)
      .def_readwrite("closure_jacobian", &CycleEvents::closure_jacobian)
      .def("time_based", &CycleEvents::TimeBased);
  DefKeywordInit(events, {});
  m.def("make_cycle_events", &MakeCycleEvents, py::arg("problem"), py::arg("cycle"),
        py::arg("closing_transition") = -1,
        "The cycle's events from the problem's system: guard gradients and the closing jump's "
        "Jacobian at the nominal cycle.");

  py::class_<PeriodicGainOptions> gain_options(m, "PeriodicGainOptions",
                                               "The periodic gains' recursion (periodic_gains.h).");
  gain_options.def_readwrite(MULTIPHASE_FIELD(PeriodicGainOptions, max_cycles))
      .def_readwrite(MULTIPHASE_FIELD(PeriodicGainOptions, tolerance))
      .def_readwrite(MULTIPHASE_FIELD(PeriodicGainOptions, bound_tolerance))
      .def_readwrite(MULTIPHASE_FIELD(PeriodicGainOptions, policy));
  DefKeywordInit(gain_options,
                 std::function<void(const PeriodicGainOptions&)>(&CheckValid<PeriodicGainOptions>));
  DefIsValid(gain_options);

  py::class_<PeriodicGainSummary>(m, "PeriodicGainSummary", "How the periodic recursion ended.")
      .def_readonly("converged", &PeriodicGainSummary::converged)
      .def_readonly("cycles", &PeriodicGainSummary::cycles)
      .def_readonly("relative_change", &PeriodicGainSummary::relative_change)
      .def_readonly("start_hessian", &PeriodicGainSummary::start_hessian)
      .def_readonly("message", &PeriodicGainSummary::message)
      .def("brief_report", &PeriodicGainSummary::BriefReport);
  m.def(
      "compute_periodic_gains",
      [](const HybridProblem& problem, const Trajectory& trajectory,
         const Linearization& linearization, const CycleEvents& cycle_events,
         const PeriodicGainOptions& gain_settings) {
        Policy policy;
        PeriodicGainSummary summary = ComputePeriodicGains(problem, trajectory, linearization,
                                                           cycle_events, gain_settings, &policy);
        return py::make_tuple(std::move(summary), std::move(policy));
      },
      py::arg("problem"), py::arg("trajectory"), py::arg("linearization"), py::arg("events"),
      py::arg("options") = PeriodicGainOptions{},
      "The periodic event-based gains of a cycle: (PeriodicGainSummary, Policy).");
  m.def(
      "closed_loop_cycle_map",
      [](const HybridProblem& problem, const Trajectory& trajectory,
         const Linearization& linearization, const CycleEvents& cycle_events, py::handle gains) {
        return ClosedLoopCycleMap(problem, trajectory, linearization, cycle_events,
                                  MatricesFromPython(gains, "gains"));
      },
      py::arg("problem"), py::arg("trajectory"), py::arg("linearization"), py::arg("events"),
      py::arg("gains"), "The linearized closed-loop map dx_0 -> dx_0 of the next cycle.");
}

void BindIlqr(py::module_& m) {
  py::class_<IlqrOptions> options(m, "IlqrOptions",
                                  "The iLQR's settings; each field's exact test is in ilqr.h.");
  options.def_readwrite(MULTIPHASE_FIELD(IlqrOptions, max_iterations))
      .def_readwrite(MULTIPHASE_FIELD(IlqrOptions, function_tolerance))
      .def_readwrite(MULTIPHASE_FIELD(IlqrOptions, expected_reduction_tolerance))
      .def_readwrite(MULTIPHASE_FIELD(IlqrOptions, gradient_tolerance))
      .def_readwrite(MULTIPHASE_FIELD(IlqrOptions, initial_regularization))
      .def_readwrite(MULTIPHASE_FIELD(IlqrOptions, regularization_factor))
      .def_readwrite(MULTIPHASE_FIELD(IlqrOptions, min_regularization))
      .def_readwrite(MULTIPHASE_FIELD(IlqrOptions, max_regularization))
      .def_readwrite(MULTIPHASE_FIELD(IlqrOptions, step_size_factor))
      .def_readwrite(MULTIPHASE_FIELD(IlqrOptions, min_step_size))
      .def_readwrite(MULTIPHASE_FIELD(IlqrOptions, acceptance_ratio))
      .def_readwrite(MULTIPHASE_FIELD(IlqrOptions, num_threads))
      .def_readwrite(MULTIPHASE_FIELD(IlqrOptions, log_to_stderr))
      .def_readwrite(MULTIPHASE_FIELD(IlqrOptions, callback))
      .def_readwrite(MULTIPHASE_FIELD(IlqrOptions, check_derivatives))
      .def_readwrite(MULTIPHASE_FIELD(IlqrOptions, derivative_check_tolerance));
  DefLogSink(options, HeaderDoc("IlqrOptions::log_sink"));
  DefKeywordInit(options, std::function<void(const IlqrOptions&)>(&CheckValid<IlqrOptions>));
  DefIsValid(options);

  py::enum_<IlqrTermination>(m, "IlqrTermination")
      .value(MULTIPHASE_ENUM_VALUE(IlqrTermination, kConvergence))
      .value(MULTIPHASE_ENUM_VALUE(IlqrTermination, kNoConvergence))
      .value(MULTIPHASE_ENUM_VALUE(IlqrTermination, kFailure));

  py::class_<IlqrIteration> iteration(m, "IlqrIteration", "The record of one iLQR iteration.");
  iteration.def_readonly("iteration", &IlqrIteration::iteration)
      .def_readonly("cost", &IlqrIteration::cost)
      .def_readonly("cost_change", &IlqrIteration::cost_change)
      .def_readonly("expected_reduction", &IlqrIteration::expected_reduction)
      .def_readonly("step_size", &IlqrIteration::step_size)
      .def_readonly("regularization", &IlqrIteration::regularization)
      .def_readonly("gradient_norm", &IlqrIteration::gradient_norm)
      .def_readonly("line_search_trials", &IlqrIteration::line_search_trials)
      .def_readonly("linearization_time", &IlqrIteration::linearization_time)
      .def_readonly("backward_time", &IlqrIteration::backward_time)
      .def_readonly("forward_time", &IlqrIteration::forward_time)
      .def("__repr__", [](py::handle self) { return FieldsRepr(self); });

  py::class_<IlqrSummary>(m, "IlqrSummary", "How an iLQR solve ended, with its iterations.")
      .def_readonly("termination", &IlqrSummary::termination)
      .def_readonly("message", &IlqrSummary::message)
      .def_readonly("initial_cost", &IlqrSummary::initial_cost)
      .def_readonly("final_cost", &IlqrSummary::final_cost)
      .def_property_readonly(
          "iterations", [](const IlqrSummary& s) { return Records(s.iterations); },
          "A list of IlqrIteration records.")
      .def_readonly("num_rollouts", &IlqrSummary::num_rollouts)
      .def_readonly("num_failed_rollouts", &IlqrSummary::num_failed_rollouts)
      .def_readonly("num_linearizations", &IlqrSummary::num_linearizations)
      .def_readonly("total_time", &IlqrSummary::total_time)
      .def_readonly("failed_after_progress", &IlqrSummary::failed_after_progress)
      .def("is_solution_usable", &IlqrSummary::IsSolutionUsable)
      .def("brief_report", &IlqrSummary::BriefReport)
      .def("__repr__",
           [](const IlqrSummary& s) { return "<IlqrSummary " + s.BriefReport() + ">"; });

  py::class_<IlqrSolution>(m, "IlqrSolution", "The optimized trajectory and its feedback gains.")
      .def_readonly("trajectory", &IlqrSolution::trajectory)
      .def_property_readonly(
          "gains", [](const IlqrSolution& s) { return StackMatrices(s.gains); },
          "Per phase a (n_j, m, n) array: L_opt of each step.")
      .def_property_readonly("update_feedforward", &UpdateFeedforward,
                             "Per phase a (n_j, m) array: l_k of the last backward pass, the "
                             "feedforward term of the iLQR's update du = alpha l + L dx (a "
                             "correction, near zero at convergence; not a control: the "
                             "controls are trajectory.controls(), which a policy's "
                             "feedforward(j) plays).")
      .def_property_readonly(
          "feedforward",
          [](const IlqrSolution& s) {
            WarnDeprecated(
                "IlqrSolution.feedforward is deprecated: it is update_feedforward "
                "(l of the last backward pass), not Policy.feedforward(j) (the "
                "controls u_opt)");
            return UpdateFeedforward(s);
          },
          "Deprecated alias of update_feedforward (removed in the next release).")
      .def_property_readonly("linearization",
                             [](const IlqrSolution& s) {
                               return std::const_pointer_cast<Linearization>(s.linearization);
                             })
      .def_property_readonly(
          "problem",
          [](const IlqrSolution& s) -> std::optional<HybridProblem> {
            if (!s.problem) return std::nullopt;
            return *s.problem;
          },
          "A copy of the problem solved (its durations those of the solve), or None for a "
          "solution not made by a solver.")
      .def(
          "make_policy",
          [](const IlqrSolution& s, const PolicyOptions& o) { return s.MakePolicy(o); },
          py::arg("options") = PolicyOptions{},
          "The locally optimal law u_opt + L_opt (x - x_opt) as a Policy of the problem solved "
          "(ValueError for a solution without one: pass the problem).")
      .def(
          "make_policy",
          [](const IlqrSolution& s, const HybridProblem& target, const PolicyOptions& o) {
            return s.MakePolicy(target, o);
          },
          py::arg("problem"), py::arg("options") = PolicyOptions{},
          "The same law as a Policy of `problem` (the problem solved, or one differing only in "
          "what a policy does not keep, e.g. its initial state).")
      .def(
          "state_times",
          [](const IlqrSolution& s, std::optional<int> phase) {
            return TrajectoryTimes(ProblemOf(s), s.trajectory, phase, true);
          },
          py::arg("phase") = py::none(),
          "The times of trajectory.phases[phase].x on the problem solved; all phases "
          "concatenated (as trajectory.stacked_states()) for None.")
      .def(
          "control_times",
          [](const IlqrSolution& s, std::optional<int> phase) {
            return TrajectoryTimes(ProblemOf(s), s.trajectory, phase, false);
          },
          py::arg("phase") = py::none(),
          "The start times of the steps of trajectory.phases[phase].u; all phases concatenated "
          "(as trajectory.stacked_controls()) for None.")
      .def("cost", &IlqrSolution::cost);

  m.def("regularized_hessian", &RegularizedHessian, py::arg("Quu"), py::arg("regularization"));
  m.def(
      "check_derivatives",
      [](const HybridProblem& problem, const Trajectory& trajectory,
         double tolerance) -> std::optional<std::string> {
        problem.Validate();
        const bool python_model = HasPythonModel(problem);
        std::optional<DerivativeMismatch> mismatch = [&] {
          SolveScope scope(python_model);
          return CheckDerivatives(problem, trajectory, tolerance);
        }();
        if (python_model) RaisePendingInterrupt(problem);
        if (!mismatch) return std::nullopt;
        return mismatch->Message();
      },
      py::arg("problem"), py::arg("trajectory"), py::arg("tolerance") = 1e-6,
      "The check of IlqrOptions.check_derivatives (derivative_check.h) along `trajectory` (a "
      "rollout of `problem`): None when every derivative of the models and costs agrees with "
      "its central difference, else the first entry that does not (phase, step, part, entry, "
      "both values, the tolerance).");

  py::class_<PyHybridIlqr>(m, "HybridIlqr", R"doc(
The hybrid iLQR on the controls at fixed durations (ilqr.h).

HybridIlqr(integrator, options=None, **fields): IlqrOptions, or their fields as keywords
(ValueError with the C++ message on invalid ones). solve() runs without the GIL, on
options.num_threads threads, when every model is C++; with a PythonDynamics it keeps the GIL
and runs on one thread. One solve at a time per object.)doc")
      .def(py::init([](const Integrator& integrator, std::optional<IlqrOptions> given,
                       const py::kwargs& kwargs) {
             IlqrOptions o = given.value_or(IlqrOptions{});
             if (!kwargs.empty())
               SetFields(py::cast(&o, py::return_value_policy::reference), kwargs);
             return std::make_unique<PyHybridIlqr>(integrator, o);
           }),
           py::arg("integrator"), py::arg("options") = py::none())
      .def_property_readonly("options", &PyHybridIlqr::options)
      .def("set_options", &PyHybridIlqr::set_options, py::arg("options"))
      .def(
          "solve",
          [](PyHybridIlqr& s, const HybridProblem& problem, py::handle initial_controls) {
            const std::optional<Controls> initial = OptionalControls(initial_controls);
            IlqrSolution solution;
            IlqrSummary summary = s.Run(problem, "HybridIlqr", [&](HybridIlqr& solver) {
              return solver.Solve(problem, initial ? &*initial : nullptr, &solution);
            });
            return py::make_tuple(std::move(summary), std::move(solution));
          },
          py::arg("problem"), py::arg("initial_controls") = py::none(),
          "(IlqrSummary, IlqrSolution); initial_controls: per phase a (n_j, m) array (a warm "
          "start), or None for the nominal controls.");

  py::class_<IndividualSolution>(m, "IndividualSolution",
                                 "The individual (sequential) optimization, phase by phase.")
      .def_readonly("problem", &IndividualSolution::problem)
      .def_readonly("subproblems", &IndividualSolution::subproblems)
      .def_readonly("phases", &IndividualSolution::phases)
      .def_readonly("summaries", &IndividualSolution::summaries)
      .def_readonly("phase_costs", &IndividualSolution::phase_costs)
      .def_readonly("combined", &IndividualSolution::combined)
      .def_readonly("message", &IndividualSolution::message)
      .def("cost", &IndividualSolution::cost)
      .def("is_solution_usable", &IndividualSolution::IsSolutionUsable);
  m.def("phase_subproblem", &PhaseSubproblem, py::arg("problem"), py::arg("phase"),
        py::arg("start_state"));
  m.def(
      "solve_individually",
      [](const HybridProblem& problem, PyHybridIlqr& solver) {
        return solver.Run(problem, "HybridIlqr",
                          [&](HybridIlqr& s) { return SolveIndividually(problem, s); });
      },
      py::arg("problem"), py::arg("solver"),
      "The paper's individual optimization at fixed durations: plain iLQR on each phase.");
  m.def(
      "solve_individually",
      [](const HybridProblem& problem, const Integrator& integrator, py::function phase_solver) {
        // The callable runs with the GIL (it calls the bound solvers, which release it).
        int phase = 0;
        const PhaseSolver solve = [&](HybridProblem* sub, IlqrSolution* solution) {
          const py::object result =
              phase_solver(py::cast(sub, py::return_value_policy::reference), phase++);
          const py::tuple pair = result.cast<py::tuple>();
          if (pair.size() != 2) {
            throw std::invalid_argument(
                "solve_individually: phase_solver must return (IlqrSummary, IlqrSolution)");
          }
          *solution = pair[1].cast<IlqrSolution>();
          return pair[0].cast<IlqrSummary>();
        };
        return SolveIndividually(problem, integrator, solve);
      },
      py::arg("problem"), py::arg("integrator"), py::arg("phase_solver"),
      "The individual optimization with your own solve of each phase: phase_solver(subproblem, "
      "j) -> (IlqrSummary, IlqrSolution), e.g. solver.solve(subproblem, [first_guess]); it may "
      "change subproblem (its duration). The stitched rollout uses `integrator`.");
}

void BindEventSimulator(py::module_& m) {
  py::class_<ForcePulse> pulse(m, "ForcePulse", "A constant force on [start, start + duration).");
  pulse.def_readwrite("start", &ForcePulse::start)
      .def_readwrite("duration", &ForcePulse::duration)
      .def_readwrite("value", &ForcePulse::value);
  DefKeywordInit(pulse, {});
  py::class_<Disturbance> disturbance(m, "Disturbance",
                                      "An additive xdot term term(mode, t, x), smooth between "
                                      "its breakpoints.");
  disturbance.def_readwrite("term", &Disturbance::term)
      .def_readwrite("breakpoints", &Disturbance::breakpoints);
  DefKeywordInit(disturbance, {});
  m.def("make_pulse_disturbance", &MakePulseDisturbance, py::arg("pulses"), py::arg("input_map"));

  py::class_<EventSimulatorOptions> options(m, "EventSimulatorOptions",
                                            "The simulator's settings (event_simulator.h).");
  py::enum_<EventSimulatorOptions::Method>(options, "Method")
      .value(MULTIPHASE_ENUM_VALUE(EventSimulatorOptions::Method, kAdams))
      .value(MULTIPHASE_ENUM_VALUE(EventSimulatorOptions::Method, kBdf));
  options.def_readwrite(MULTIPHASE_FIELD(EventSimulatorOptions, method))
      .def_readwrite(MULTIPHASE_FIELD(EventSimulatorOptions, rtol))
      .def_readwrite(MULTIPHASE_FIELD(EventSimulatorOptions, atol))
      .def_readwrite(MULTIPHASE_FIELD(EventSimulatorOptions, max_time))
      .def_readwrite(MULTIPHASE_FIELD(EventSimulatorOptions, control_interval))
      .def_readwrite(MULTIPHASE_FIELD(EventSimulatorOptions, sample_interval))
      .def_readwrite(MULTIPHASE_FIELD(EventSimulatorOptions, record_event_samples))
      .def_readwrite(MULTIPHASE_FIELD(EventSimulatorOptions, max_events))
      .def_readwrite(MULTIPHASE_FIELD(EventSimulatorOptions, max_internal_steps))
      .def_readwrite(MULTIPHASE_FIELD(EventSimulatorOptions, max_step))
      .def_readwrite(MULTIPHASE_FIELD(EventSimulatorOptions, min_event_interval));
  DefKeywordInit(options, std::function<void(const EventSimulatorOptions&)>(
                              &CheckValid<EventSimulatorOptions>));
  DefIsValid(options);

  py::enum_<SimulationTermination>(m, "SimulationTermination")
      .value(MULTIPHASE_ENUM_VALUE(SimulationTermination, kTimeLimit))
      .value(MULTIPHASE_ENUM_VALUE(SimulationTermination, kFall))
      .value(MULTIPHASE_ENUM_VALUE(SimulationTermination, kEventLimit))
      .value(MULTIPHASE_ENUM_VALUE(SimulationTermination, kNumericalFailure))
      .value(MULTIPHASE_ENUM_VALUE(SimulationTermination, kZeno))
      .value(MULTIPHASE_ENUM_VALUE(SimulationTermination, kPolicyMismatch));
  py::class_<SimulationEvent>(m, "SimulationEvent")
      .def_readonly("time", &SimulationEvent::time)
      .def_readonly("transition", &SimulationEvent::transition)
      .def_readonly("from_mode", &SimulationEvent::from_mode)
      .def_readonly("to_mode", &SimulationEvent::to_mode)
      .def_readonly("state_before", &SimulationEvent::state_before)
      .def_readonly("state_after", &SimulationEvent::state_after);
  py::class_<SimulationResult>(m, "SimulationResult", "What a simulated run did.")
      .def_readonly("termination", &SimulationResult::termination)
      .def_readonly("message", &SimulationResult::message)
      .def_property_readonly(
          "events", [](const SimulationResult& r) { return Records(r.events); },
          "A list of SimulationEvent records.")
      .def_property_readonly(
          "times",
          [](const SimulationResult& r) {
            Vector t(static_cast<Eigen::Index>(r.samples.size()));
            for (size_t i = 0; i < r.samples.size(); ++i) t[Eigen::Index(i)] = r.samples[i].time;
            return t;
          },
          "The samples' times.")
      .def_property_readonly(
          "modes",
          [](const SimulationResult& r) {
            std::vector<int> modes;
            for (const SimulationSample& s : r.samples) modes.push_back(s.mode);
            return modes;
          },
          "The samples' modes.")
      .def_property_readonly(
          "states",
          [](const SimulationResult& r) {
            std::vector<Vector> x;
            for (const SimulationSample& s : r.samples) x.push_back(s.x);
            return StackRows(x, r.samples.empty() ? 0 : r.samples.front().x.size());
          },
          "(samples, n): the states at the samples.")
      .def_property_readonly(
          "controls",
          [](const SimulationResult& r) {
            std::vector<Vector> u;
            for (const SimulationSample& s : r.samples) u.push_back(s.u);
            return StackRows(u, r.samples.empty() ? 0 : r.samples.front().u.size());
          },
          "(samples, m): the control held from each sample.")
      .def_readonly("completed_cycles", &SimulationResult::completed_cycles)
      .def_readonly("final_time", &SimulationResult::final_time)
      .def_readonly("final_mode", &SimulationResult::final_mode)
      .def_readonly("final_state", &SimulationResult::final_state)
      .def_readonly("control_samples", &SimulationResult::control_samples)
      .def_readonly("internal_steps", &SimulationResult::internal_steps)
      .def_readonly("rhs_evaluations", &SimulationResult::rhs_evaluations)
      .def_readonly("wall_time_seconds", &SimulationResult::wall_time_seconds)
      .def("brief_report", &SimulationResult::BriefReport);

  py::class_<EventSimulator>(m, "EventSimulator", R"doc(
Event-based closed-loop simulation of a HybridSystem (event_simulator.h): each transition fires
when its guard crosses zero in its direction, then its jump; a zero-order-hold controller.

EventSimulator(system, options=EventSimulatorOptions()): ValueError on invalid options, an
invalid system or a transition without a guard.
simulate(initial_mode, x0, law, disturbance=None, fall=None, t0=0.0): law(mode, time_in_mode,
x) -> u, sampled every options.control_interval.
simulate(x0, policy, disturbance=None, fall=None, t0=0.0, initial_phase=0): a Policy, sampled at
the step of its current phase (policy.options.indexing decides what starts a phase).
Both run without the GIL when every mode is a C++ model (Python callables -- laws, guards,
disturbances, fall predicates -- take it for each call).)doc")
      .def(py::init([](std::shared_ptr<HybridSystem> system, const EventSimulatorOptions& o) {
             return EventSimulator(std::move(system), o);
           }),
           py::arg("system"), py::arg("options") = EventSimulatorOptions{})
      .def(
          "simulate",
          [](const EventSimulator& s, const Vector& x0, const Policy& policy,
             std::optional<Disturbance> push, const FallPredicate& fall, double t0,
             int initial_phase) {
            const bool python_model = HasPythonModel(&s.system());
            SimulationResult result = [&] {
              SolveScope scope(python_model);
              return s.Simulate(x0, policy, push.value_or(Disturbance{}), fall, t0, initial_phase);
            }();
            if (python_model) RaisePendingInterrupt(PythonParts(&s.system()));
            return result;
          },
          py::arg("x0"), py::arg("policy"), py::arg("disturbance") = py::none(),
          py::arg("fall") = py::none(), py::arg("t0") = 0.0, py::arg("initial_phase") = 0)
      .def(
          "simulate",
          [](const EventSimulator& s, int initial_mode, const Vector& x0,
             const EventControlLaw& law, std::optional<Disturbance> push, const FallPredicate& fall,
             double t0) {
            if (!law) throw std::invalid_argument("simulate: law is None");
            const bool python_model = HasPythonModel(&s.system());
            SimulationResult result = [&] {
              SolveScope scope(python_model);
              return s.Simulate(initial_mode, x0, law, push.value_or(Disturbance{}), fall, t0);
            }();
            if (python_model) RaisePendingInterrupt(PythonParts(&s.system()));
            return result;
          },
          py::arg("initial_mode"), py::arg("x0"), py::arg("law"),
          py::arg("disturbance") = py::none(), py::arg("fall") = py::none(), py::arg("t0") = 0.0)
      .def_property_readonly("system",
                             [](const EventSimulator& s) {
                               return std::const_pointer_cast<HybridSystem>(s.shared_system());
                             })
      .def_property_readonly("options", &EventSimulator::options);

  py::class_<PolicyRun> run(m, "PolicyRun",
                            "One run of simulate_policies: EventSimulator.simulate's arguments "
                            "with its own options.");
  run.def_readwrite("options", &PolicyRun::options)
      .def_readwrite("x0", &PolicyRun::x0)
      .def_readwrite("policy", &PolicyRun::policy)
      .def_readwrite("disturbance", &PolicyRun::disturbance)
      .def_readwrite("fall", &PolicyRun::fall)
      .def_readwrite("t0", &PolicyRun::t0)
      .def_readwrite("initial_phase", &PolicyRun::initial_phase);
  DefKeywordInit(run, {});
  m.def(
      "simulate_policies",
      [](std::shared_ptr<HybridSystem> system, const std::vector<PolicyRun>& runs, int threads) {
        const bool python_model = HasPythonModel(system.get());
        std::vector<SimulationResult> results = [&] {
          SolveScope scope(python_model);
          return SimulatePolicies(system, runs, python_model ? 1 : threads);
        }();
        if (python_model) RaisePendingInterrupt(PythonParts(system.get()));
        return results;
      },
      py::arg("system"), py::arg("runs"), py::arg("threads") = 1,
      "Every run on `system` on up to `threads` threads (one with a Python model), the results "
      "in the runs' order; without the GIL for C++ models.");
}

}  // namespace

void BindHybrid(py::module_& m) {
  BindCostsAndJumps(m);
  BindSystem(m);
  BindProblem(m);
  BindPolicy(m);
  BindIlqr(m);
  BindEventSimulator(m);
}

}  // namespace python
}  // namespace multiphase
