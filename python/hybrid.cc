// hybrid/: the problem (phases, switches, costs, jumps), trajectories, the hybrid iLQR, the
// individual driver, the event-based simulator.
#include <pybind11/numpy.h>
#include <pybind11/stl_bind.h>

#include <memory>

#include "hybrid/event_simulator.h"
#include "hybrid/ilqr.h"
#include "hybrid/individual.h"
#include "hybrid/jumps.h"
#include "hybrid/point_costs.h"
#include "hybrid/problem.h"
#include "hybrid/rollout.h"
#include "integrators/validation.h"
#include "python/binding_support.h"
#include "python/python_dynamics.h"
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
            Vector gradient;
            Matrix hessian;
            c.Evaluate(x, &value, &gradient, &hessian);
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
            j.Evaluate(x_minus, &x_plus, &jacobian);
            return py::make_tuple(x_plus, jacobian);
          },
          py::arg("x_minus"), "(x_plus, Gamma) at x_minus.");
  py::class_<AffineJump, JumpMap, std::shared_ptr<AffineJump>>(m, "AffineJump",
                                                               "x+ = Gamma x- + gamma.")
      .def(py::init<const Matrix&, const Vector&>(), py::arg("Gamma"), py::arg("gamma"))
      .def_static(
          "identity", [](int n) { return std::make_shared<AffineJump>(AffineJump::Identity(n)); },
          py::arg("n"));
}

void BindProblem(py::module_& m) {
  py::class_<Phase> phase(m, "Phase",
                          "One phase: dynamics, running cost, steps n_j, duration tau_j, time "
                          "cost weight, control bounds, nominal control (problem.h).");
  phase.def_readwrite("name", &Phase::name)
      .def_readwrite("steps", &Phase::steps)
      .def_readwrite("duration", &Phase::duration)
      .def_readwrite("time_cost_weight", &Phase::time_cost_weight)
      .def_readwrite("control_lower", &Phase::control_lower)
      .def_readwrite("control_upper", &Phase::control_upper)
      .def_readwrite("nominal_control", &Phase::nominal_control)
      .def_property_readonly("step_length", &Phase::step_length);
  DefSharedField<Dynamics>(phase, "dynamics", &Phase::dynamics, "Required.");
  DefSharedField<RunningCost>(phase, "running_cost", &Phase::running_cost, "None: no cost.");
  DefKeywordInit(phase, {});

  py::class_<Switch> sw(m, "Switch", "Between two phases: a jump and a via-point cost.");
  DefSharedField<JumpMap>(sw, "jump", &Switch::jump, "None: identity.");
  DefSharedField<PointCost>(sw, "via_cost", &Switch::via_cost, "None: none.");
  DefKeywordInit(sw, {});

  py::bind_vector<std::vector<Phase>>(m, "PhaseList");
  py::bind_vector<std::vector<Switch>>(m, "SwitchList");
  py::implicitly_convertible<py::list, std::vector<Phase>>();
  py::implicitly_convertible<py::list, std::vector<Switch>>();

  py::class_<HybridProblem> problem(
      m, "HybridProblem",
      "Phases, the switches between them (len(phases) - 1), a terminal cost, the initial state "
      "(problem.h). phases and switches are lists that refer to the problem's own.");
  problem.def_readwrite("initial_state", &HybridProblem::initial_state)
      .def_readwrite("initial_time", &HybridProblem::initial_time)
      .def_readwrite("phases", &HybridProblem::phases)
      .def_readwrite("switches", &HybridProblem::switches)
      .def("validate", &HybridProblem::Validate, "ValueError naming what is wrong.")
      .def_property_readonly("phase_count", &HybridProblem::phase_count)
      .def_property_readonly("total_steps", &HybridProblem::total_steps)
      .def("durations", &HybridProblem::durations)
      .def("set_durations", &HybridProblem::set_durations, py::arg("durations"))
      .def("switch_times", &HybridProblem::switch_times, "T_1, ..., T_K, T_f.");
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
          "(n_j,): the running cost of each step.");
  py::class_<Trajectory>(m, "Trajectory", "Per phase: states, controls, step costs; the cost.")
      .def_readonly("phases", &Trajectory::phases)
      .def_readonly("cost", &Trajectory::cost)
      .def(
          "controls", [](const Trajectory& t) { return ControlsToPython(t.controls()); },
          "Per phase a (n_j, m) array.")
      .def_property_readonly("final_state", &Trajectory::final_state);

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

void BindIlqr(py::module_& m) {
  py::class_<IlqrOptions> options(m, "IlqrOptions",
                                  "The iLQR's settings; each field's exact test is in ilqr.h.");
  options.def_readwrite("max_iterations", &IlqrOptions::max_iterations)
      .def_readwrite("function_tolerance", &IlqrOptions::function_tolerance)
      .def_readwrite("expected_reduction_tolerance", &IlqrOptions::expected_reduction_tolerance)
      .def_readwrite("gradient_tolerance", &IlqrOptions::gradient_tolerance)
      .def_readwrite("initial_regularization", &IlqrOptions::initial_regularization)
      .def_readwrite("regularization_factor", &IlqrOptions::regularization_factor)
      .def_readwrite("min_regularization", &IlqrOptions::min_regularization)
      .def_readwrite("max_regularization", &IlqrOptions::max_regularization)
      .def_readwrite("step_size_factor", &IlqrOptions::step_size_factor)
      .def_readwrite("min_step_size", &IlqrOptions::min_step_size)
      .def_readwrite("acceptance_ratio", &IlqrOptions::acceptance_ratio)
      .def_readwrite("num_threads", &IlqrOptions::num_threads)
      .def_readwrite("log_to_stderr", &IlqrOptions::log_to_stderr)
      .def_readwrite("callback", &IlqrOptions::callback,
                     "Called with each IlqrIteration (None: no callback).");
  DefKeywordInit(options, std::function<void(const IlqrOptions&)>(&CheckValid<IlqrOptions>));
  DefIsValid(options);

  py::enum_<IlqrTermination>(m, "IlqrTermination")
      .value("CONVERGENCE", IlqrTermination::kConvergence)
      .value("NO_CONVERGENCE", IlqrTermination::kNoConvergence)
      .value("FAILURE", IlqrTermination::kFailure);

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
      .def("is_solution_usable", &IlqrSummary::IsSolutionUsable)
      .def("brief_report", &IlqrSummary::BriefReport)
      .def("__repr__",
           [](const IlqrSummary& s) { return "<IlqrSummary " + s.BriefReport() + ">"; });

  py::class_<IlqrSolution>(m, "IlqrSolution", "The optimized trajectory and its feedback gains.")
      .def_readonly("trajectory", &IlqrSolution::trajectory)
      .def_property_readonly(
          "gains", [](const IlqrSolution& s) { return StackMatrices(s.gains); },
          "Per phase a (n_j, m, n) array: L_opt of each step.")
      .def_property_readonly(
          "feedforward",
          [](const IlqrSolution& s) {
            py::list out;
            for (const auto& phase : s.feedforward) {
              out.append(py::cast(StackRows(phase, phase.empty() ? 0 : phase.front().size())));
            }
            return out;
          },
          "Per phase a (n_j, m) array: l of the last backward pass.")
      .def_property_readonly("linearization",
                             [](const IlqrSolution& s) {
                               return std::const_pointer_cast<Linearization>(s.linearization);
                             })
      .def("control", &IlqrSolution::Control, py::arg("problem"), py::arg("phase"), py::arg("step"),
           py::arg("x"),
           "u_opt + L_opt (x - x_opt) at step `step` of `phase`, clamped into the bounds.")
      .def("cost", &IlqrSolution::cost);

  m.def("regularized_hessian", &RegularizedHessian, py::arg("Quu"), py::arg("regularization"));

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
}

void BindEventSimulator(py::module_& m) {
  py::enum_<CrossingDirection>(m, "CrossingDirection")
      .value("RISING", CrossingDirection::kRising)
      .value("FALLING", CrossingDirection::kFalling)
      .value("EITHER", CrossingDirection::kEither);

  py::class_<SimulatedMode> mode(m, "SimulatedMode", "A mode of the event simulator.");
  mode.def_readwrite("name", &SimulatedMode::name);
  DefSharedField<Dynamics>(mode, "dynamics", &SimulatedMode::dynamics, "Required.");
  DefKeywordInit(mode, {});

  py::class_<ModeTransition> transition(
      m, "ModeTransition",
      "from_mode -> to_mode when guard(x) crosses zero in `direction`, then x+ = reset(x-).");
  transition.def_readwrite("name", &ModeTransition::name)
      .def_readwrite("from_mode", &ModeTransition::from_mode)
      .def_readwrite("to_mode", &ModeTransition::to_mode)
      .def_readwrite("guard", &ModeTransition::guard)
      .def_readwrite("direction", &ModeTransition::direction)
      .def_readwrite("completes_cycle", &ModeTransition::completes_cycle);
  DefSharedField<JumpMap>(transition, "reset", &ModeTransition::reset, "None: identity.");
  DefKeywordInit(transition, {});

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
      .value("ADAMS", EventSimulatorOptions::Method::kAdams)
      .value("BDF", EventSimulatorOptions::Method::kBdf);
  options.def_readwrite("method", &EventSimulatorOptions::method)
      .def_readwrite("rtol", &EventSimulatorOptions::rtol)
      .def_readwrite("atol", &EventSimulatorOptions::atol)
      .def_readwrite("max_time", &EventSimulatorOptions::max_time)
      .def_readwrite("control_interval", &EventSimulatorOptions::control_interval)
      .def_readwrite("sample_interval", &EventSimulatorOptions::sample_interval)
      .def_readwrite("max_events", &EventSimulatorOptions::max_events)
      .def_readwrite("max_internal_steps", &EventSimulatorOptions::max_internal_steps)
      .def_readwrite("max_step", &EventSimulatorOptions::max_step)
      .def_readwrite("min_event_interval", &EventSimulatorOptions::min_event_interval);
  DefKeywordInit(options, std::function<void(const EventSimulatorOptions&)>(
                              &CheckValid<EventSimulatorOptions>));
  DefIsValid(options);

  py::enum_<SimulationTermination>(m, "SimulationTermination")
      .value("TIME_LIMIT", SimulationTermination::kTimeLimit)
      .value("FALL", SimulationTermination::kFall)
      .value("EVENT_LIMIT", SimulationTermination::kEventLimit)
      .value("NUMERICAL_FAILURE", SimulationTermination::kNumericalFailure)
      .value("ZENO", SimulationTermination::kZeno);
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
Event-based closed-loop simulation: modes, guarded transitions with resets, a zero-order-hold
controller law(mode, time_in_mode, x) -> u (event_simulator.h). simulate() runs without the
GIL when every mode is a C++ model (the Python callables take it for each call).)doc")
      .def(py::init<std::vector<SimulatedMode>, std::vector<ModeTransition>,
                    EventSimulatorOptions>(),
           py::arg("modes"), py::arg("transitions"), py::arg("options") = EventSimulatorOptions{})
      .def(
          "simulate",
          [](const EventSimulator& s, int initial_mode, const Vector& x0,
             const EventControlLaw& law, std::optional<Disturbance> push, const FallPredicate& fall,
             double t0) {
            if (!law) throw std::invalid_argument("simulate: law is None");
            bool python_model = false;
            std::vector<const Dynamics*> models;
            for (const SimulatedMode& simulated : s.modes()) {
              python_model = python_model || IsPythonModel(simulated.dynamics.get());
              models.push_back(simulated.dynamics.get());
            }
            SimulationResult result = [&] {
              SolveScope scope(python_model);
              return s.Simulate(initial_mode, x0, law, push.value_or(Disturbance{}), fall, t0);
            }();
            if (python_model) RaisePendingInterrupt(models);
            return result;
          },
          py::arg("initial_mode"), py::arg("x0"), py::arg("law"),
          py::arg("disturbance") = py::none(), py::arg("fall") = py::none(), py::arg("t0") = 0.0)
      .def_property_readonly("modes", &EventSimulator::modes)
      .def_property_readonly("transitions", &EventSimulator::transitions)
      .def_property_readonly("options", &EventSimulator::options);
}

}  // namespace

void BindHybrid(py::module_& m) {
  BindCostsAndJumps(m);
  BindProblem(m);
  BindIlqr(m);
  BindEventSimulator(m);
}

}  // namespace python
}  // namespace multiphase
