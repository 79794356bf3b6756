// models/: the paper's three examples, their parameter structs and problem constructors.
#include <memory>

#include "hybrid/ilqr.h"
#include "models/brachiation.h"
#include "models/hopper.h"
#include "models/hopper_analysis.h"
#include "models/linear_switching.h"
#include "python/binding_support.h"
#include "python/python_dynamics.h"

namespace multiphase {
namespace python {
namespace {

template <class T>
std::shared_ptr<T> Mutable(std::shared_ptr<const T> p) {
  return std::const_pointer_cast<T>(std::move(p));
}

void BindLinearSwitching(py::module_& m) {
  py::class_<LinearOscillator, Dynamics, std::shared_ptr<LinearOscillator>>(
      m, "LinearOscillator", "One mode of Table I's system: x1' = x2, x2' = -k x1 + u (C++).")
      .def(py::init([](double stiffness) {
             return std::make_shared<LinearOscillator>(LinearOscillatorModel{stiffness});
           }),
           py::arg("stiffness"))
      .def_property_readonly("stiffness",
                             [](const LinearOscillator& d) { return d.model().stiffness; });
  m.def("linear_oscillator_flow", &LinearOscillatorFlow, py::arg("stiffness"), py::arg("x0"),
        py::arg("u"), py::arg("t"), "The closed-form flow of one mode over t with u held.");

  py::class_<LinearSwitchingParameters> p(m, "LinearSwitchingParameters",
                                          "Table I's problem (linear_switching.h; [PAPER] "
                                          "values, the step ASSUMED).");
  p.def_readwrite("stiffness", &LinearSwitchingParameters::stiffness)
      .def_readwrite("jump_diagonal", &LinearSwitchingParameters::jump_diagonal)
      .def_readwrite("initial_state", &LinearSwitchingParameters::initial_state)
      .def_readwrite("via_targets", &LinearSwitchingParameters::via_targets)
      .def_readwrite("final_target", &LinearSwitchingParameters::final_target)
      .def_readwrite("via_weight", &LinearSwitchingParameters::via_weight)
      .def_readwrite("final_weight", &LinearSwitchingParameters::final_weight)
      .def_readwrite("control_weight", &LinearSwitchingParameters::control_weight)
      .def_readwrite("durations", &LinearSwitchingParameters::durations)
      .def_readwrite("step", &LinearSwitchingParameters::step)
      .def("validate", &LinearSwitchingParameters::Validate);
  DefKeywordInit(p, std::function<void(const LinearSwitchingParameters&)>(
                        [](const LinearSwitchingParameters& v) { v.Validate(); }));
  m.def(
      "make_linear_switching_system",
      [](const LinearSwitchingParameters& v) { return Mutable(MakeLinearSwitchingSystem(v)); },
      py::arg("parameters") = LinearSwitchingParameters{},
      "Modes 1..3 (indices 0..2) and transitions 1 -> 2, 2 -> 3 with the jump Gamma and no guard.");
  m.def("make_linear_switching_problem", &MakeLinearSwitchingProblem,
        py::arg("parameters") = LinearSwitchingParameters{},
        "The three-phase problem of Table I; each phase gets round(duration / step) steps.");
}

void BindBrachiation(py::module_& m) {
  py::class_<BrachiationLinkParameters> links(m, "BrachiationLinkParameters",
                                              "The links of one mode (brachiation.h).");
  links.def_readwrite("m1", &BrachiationLinkParameters::m1)
      .def_readwrite("m2", &BrachiationLinkParameters::m2)
      .def_readwrite("l1", &BrachiationLinkParameters::l1)
      .def_readwrite("l2", &BrachiationLinkParameters::l2)
      .def_readwrite("lc1", &BrachiationLinkParameters::lc1)
      .def_readwrite("lc2", &BrachiationLinkParameters::lc2)
      .def_readwrite("I1", &BrachiationLinkParameters::I1)
      .def_readwrite("I2", &BrachiationLinkParameters::I2);
  DefKeywordInit(links, {});
  m.def("default_brachiation_mode2_links", &DefaultBrachiationMode2Links);

  py::class_<MaccepaParameters> maccepa(m, "MaccepaParameters", "The MACCEPA actuator.");
  maccepa.def_readwrite("kappa", &MaccepaParameters::kappa)
      .def_readwrite("B", &MaccepaParameters::B)
      .def_readwrite("C", &MaccepaParameters::C)
      .def_readwrite("r_d", &MaccepaParameters::r_d)
      .def_readwrite("l0", &MaccepaParameters::l0);
  DefKeywordInit(maccepa, {});

  py::class_<BrachiationParameters> p(m, "BrachiationParameters",
                                      "The robot (brachiation.h; [NAK] and ASSUMED values).");
  p.def_readwrite("mode1", &BrachiationParameters::mode1)
      .def_readwrite("mode2", &BrachiationParameters::mode2)
      .def_readwrite("damping", &BrachiationParameters::damping)
      .def_readwrite("gravity", &BrachiationParameters::gravity)
      .def_readwrite("maccepa", &BrachiationParameters::maccepa)
      .def_readwrite("servo_bandwidth", &BrachiationParameters::servo_bandwidth)
      .def_readwrite("command_lower", &BrachiationParameters::command_lower)
      .def_readwrite("command_upper", &BrachiationParameters::command_upper)
      .def("validate", &BrachiationParameters::Validate);
  DefKeywordInit(p, std::function<void(const BrachiationParameters&)>(
                        [](const BrachiationParameters& v) { v.Validate(); }));

  py::class_<BrachiationTaskParameters> task(m, "BrachiationTaskParameters",
                                             "The multi-swing task (39).");
  task.def_readwrite("bar_distances", &BrachiationTaskParameters::bar_distances)
      .def_readwrite("durations", &BrachiationTaskParameters::durations)
      .def_readwrite("step", &BrachiationTaskParameters::step)
      .def_readwrite("R1", &BrachiationTaskParameters::R1)
      .def_readwrite("R2", &BrachiationTaskParameters::R2)
      .def_readwrite("via_weights", &BrachiationTaskParameters::via_weights)
      .def_readwrite("terminal_weights", &BrachiationTaskParameters::terminal_weights)
      .def_readwrite("time_weight", &BrachiationTaskParameters::time_weight)
      .def_readwrite("initial_state", &BrachiationTaskParameters::initial_state)
      .def("validate", &BrachiationTaskParameters::Validate);
  DefKeywordInit(task, std::function<void(const BrachiationTaskParameters&)>(
                           [](const BrachiationTaskParameters& v) { v.Validate(); }));

  py::class_<BrachiationFirstGuess> guess(m, "BrachiationFirstGuess",
                                          "The deterministic first guess of the commands.");
  guess.def_readwrite("pump_amplitude", &BrachiationFirstGuess::pump_amplitude)
      .def_readwrite("pump_frequency", &BrachiationFirstGuess::pump_frequency)
      .def_readwrite("pump_pretension", &BrachiationFirstGuess::pump_pretension);
  DefKeywordInit(guess, {});

  py::class_<BrachiationDynamics, Dynamics, std::shared_ptr<BrachiationDynamics>>(
      m, "BrachiationDynamics", "One mode of the brachiating robot (C++).");
  m.def(
      "make_brachiation_dynamics",
      [](const BrachiationParameters& parameters, int mode) {
        return Mutable(MakeBrachiationDynamics(parameters, mode));
      },
      py::arg("parameters"), py::arg("mode"));
  m.def(
      "make_brachiation_grasp_jump", [] { return Mutable(MakeBrachiationGraspJump()); },
      "The grasp (37)-(38) as an AffineJump.");
  m.def(
      "make_brachiation_system",
      [](const BrachiationParameters& v) { return Mutable(MakeBrachiationSystem(v)); },
      py::arg("parameters") = BrachiationParameters{},
      "Modes 1 and 2 (indices 0, 1) and the grasp from each to the other; no guards.");
  m.def("make_brachiation_problem", &MakeBrachiationProblem,
        py::arg("parameters") = BrachiationParameters{},
        py::arg("task") = BrachiationTaskParameters{});
  m.def(
      "brachiation_guess_controls",
      [](const Phase& phase, int index, const Vector& start, const BrachiationFirstGuess& g) {
        const std::vector<Vector> u = BrachiationGuessControls(phase, index, start, g);
        return StackRows(u, u.empty() ? 0 : u.front().size());
      },
      py::arg("phase"), py::arg("index"), py::arg("start"),
      py::arg("guess") = BrachiationFirstGuess{},
      "The first guess (steps, 2) for phase `index` from its start (post-jump) state.");
  m.def("brachiation_bar_errors", &BrachiationBarErrors, py::arg("parameters"), py::arg("task"),
        py::arg("trajectory"),
        "The gripper's distance (m) to bar j at the end of phase j of a trajectory, with the "
        "links of the phase's mode: what the task asks at each bar.");
}

void BindHopper(py::module_& m) {
  py::class_<HopperParameters> p(m, "HopperParameters", "The hopper (hopper.h; ASSUMED values).");
  p.def_readwrite("m_b", &HopperParameters::m_b)
      .def_readwrite("m_l", &HopperParameters::m_l)
      .def_readwrite("I_b", &HopperParameters::I_b)
      .def_readwrite("I_l", &HopperParameters::I_l)
      .def_readwrite("r0", &HopperParameters::r0)
      .def_readwrite("g", &HopperParameters::g)
      .def_readwrite("k_h_nominal", &HopperParameters::k_h_nominal)
      .def_readwrite("k_r_nominal", &HopperParameters::k_r_nominal)
      .def("total_mass", &HopperParameters::total_mass)
      .def("validate", &HopperParameters::Validate);
  DefKeywordInit(p, std::function<void(const HopperParameters&)>(
                        [](const HopperParameters& v) { v.Validate(); }));

  py::class_<HopperTaskParameters> task(m, "HopperTaskParameters",
                                        "One hopping cycle's task (hopper.h).");
  task.def_readwrite("xd0", &HopperTaskParameters::xd0)
      .def_readwrite("th0", &HopperTaskParameters::th0)
      .def_readwrite("passive_flight_time", &HopperTaskParameters::passive_flight_time)
      .def_readwrite("Q_Tf", &HopperTaskParameters::Q_Tf)
      .def_readwrite("Q_T1_1", &HopperTaskParameters::Q_T1_1)
      .def_readwrite("Q_T1_2", &HopperTaskParameters::Q_T1_2)
      .def_readwrite("R", &HopperTaskParameters::R)
      .def_readwrite("u_lower", &HopperTaskParameters::u_lower)
      .def_readwrite("u_upper", &HopperTaskParameters::u_upper)
      .def_readwrite("dt", &HopperTaskParameters::dt)
      .def_readwrite("flight_duration", &HopperTaskParameters::flight_duration)
      .def_readwrite("stance_duration", &HopperTaskParameters::stance_duration)
      .def("validate", &HopperTaskParameters::Validate);
  DefKeywordInit(task, std::function<void(const HopperTaskParameters&)>(
                           [](const HopperTaskParameters& v) { v.Validate(); }));

  py::class_<HopperInitialCondition>(m, "HopperInitialCondition",
                                     "The passive-running lift-off state and stiffnesses.")
      .def_readonly("state", &HopperInitialCondition::state)
      .def_readonly("k_h", &HopperInitialCondition::k_h)
      .def_readonly("k_r", &HopperInitialCondition::k_r)
      .def_readonly("flight_time", &HopperInitialCondition::flight_time)
      .def_readonly("stance_time", &HopperInitialCondition::stance_time)
      .def_readonly("liftoff_angle_error", &HopperInitialCondition::liftoff_angle_error)
      .def_readonly("k_r_iterations", &HopperInitialCondition::k_r_iterations)
      .def("nominal_control", &HopperInitialCondition::nominal_control);
  m.def(
      "compute_passive_initial_condition",
      [](const HopperParameters& params, const HopperTaskParameters& task_parameters) {
        py::gil_scoped_release release;  // C++ only: the event simulator's k_r search
        return ComputePassiveInitialCondition(params, task_parameters);
      },
      py::arg("params") = HopperParameters{}, py::arg("task") = HopperTaskParameters{});

  py::class_<HopperFlight, Dynamics, std::shared_ptr<HopperFlight>>(m, "HopperFlight",
                                                                    "Flight dynamics (C++).")
      .def(py::init([](const HopperParameters& params) {
             params.Validate();
             return std::make_shared<HopperFlight>(HopperFlightModel{params});
           }),
           py::arg("params") = HopperParameters{});
  py::class_<HopperStance, Dynamics, std::shared_ptr<HopperStance>>(m, "HopperStance",
                                                                    "Stance dynamics (C++).")
      .def(py::init([](const HopperParameters& params) {
             params.Validate();
             return std::make_shared<HopperStance>(HopperStanceModel{params});
           }),
           py::arg("params") = HopperParameters{});

  m.def(
      "make_hopper_problem",
      [](const HopperParameters& params, const HopperTaskParameters& task_parameters,
         std::optional<HopperInitialCondition> initial) {
        py::gil_scoped_release release;  // C++ only (the initial condition's search)
        return initial ? MakeHopperProblem(params, task_parameters, *initial)
                       : MakeHopperProblem(params, task_parameters);
      },
      py::arg("params") = HopperParameters{}, py::arg("task") = HopperTaskParameters{},
      py::arg("initial") = py::none(),
      "One cycle: flight then stance, from `initial` (default: the passive initial condition).");
  m.def(
      "make_hopper_system", [](const HopperParameters& v) { return Mutable(MakeHopperSystem(v)); },
      py::arg("params") = HopperParameters{},
      "Modes flight, stance (HOPPER_FLIGHT, HOPPER_STANCE); transitions touchdown, lift-off "
      "(HOPPER_TOUCHDOWN, HOPPER_LIFTOFF; lift-off completes a cycle).");
  m.def(
      "make_hopper_touchdown_guard",
      [](const HopperParameters& v) { return Mutable(MakeHopperTouchdownGuard(v)); },
      py::arg("params") = HopperParameters{}, "y_foot = y - r0 cos th (falls through 0).");
  m.def(
      "make_hopper_liftoff_guard",
      [](const HopperParameters& v) { return Mutable(MakeHopperLiftoffGuard(v)); },
      py::arg("params") = HopperParameters{}, "r - r0 (rises through 0).");
  m.def("make_hopper_simulator", &MakeHopperSimulator, py::arg("params") = HopperParameters{},
        py::arg("options") = EventSimulatorOptions{},
        "The event-based hopper: modes flight, stance; transitions touchdown, lift-off.");
  m.def(
      "make_hopper_control_cost",
      [](const Eigen::Vector4d& R) { return Mutable(MakeHopperControlCost(R)); }, py::arg("R"));
  m.def("hopper_bryson_weights", &HopperBrysonWeights, py::arg("task"));
  m.def(
      "make_hopper_liftoff_jump", [] { return Mutable(MakeHopperLiftoffJump()); },
      "The lift-off reset (rd = 0) as a jump.");

  py::class_<HopperFallLimits> limits(m, "HopperFallLimits", "Fall thresholds (ASSUMED).");
  limits.def_readwrite("min_hip_height", &HopperFallLimits::min_hip_height)
      .def_readwrite("max_leg_angle", &HopperFallLimits::max_leg_angle)
      .def_readwrite("max_body_angle", &HopperFallLimits::max_body_angle);
  DefKeywordInit(limits, {});
  m.def("make_hopper_fall_predicate", &MakeHopperFallPredicate,
        py::arg("limits") = HopperFallLimits{}, "fall(mode, t, x) -> bool.");
  m.def("make_hopper_push_input_map", &MakeHopperPushInputMap, py::arg("params"),
        "input_map(mode, x, force) -> the xdot term of a horizontal push.");
  m.def(
      "hopper_push_term",
      [](const HopperParameters& v, int mode, const Vector& x, double force_x) {
        return HopperPushTerm(v, mode, x, force_x);
      },
      py::arg("params"), py::arg("mode"), py::arg("x"), py::arg("force_x"),
      "The xdot term of a horizontal push F_x on the centre of mass.");
  m.attr("HOPPER_FLIGHT") = static_cast<int>(kHopperFlight);
  m.attr("HOPPER_STANCE") = static_cast<int>(kHopperStance);
  m.attr("HOPPER_TOUCHDOWN") = static_cast<int>(kHopperTouchdown);
  m.attr("HOPPER_LIFTOFF") = static_cast<int>(kHopperLiftoff);
}

void BindHopperAnalysis(py::module_& m) {
  m.def(
      "simulate_passive_hopper",
      [](std::shared_ptr<HybridSystem> system, const HopperInitialCondition& initial,
         const EventSimulatorOptions& options, double duration) {
        return RunWithPythonModels(system.get(), [&](bool) {
          return SimulatePassiveHopper(system, initial, options, duration);
        });
      },
      py::arg("system"), py::arg("initial"), py::arg("options") = EventSimulatorOptions{},
      py::arg("duration") = 60.0,
      "The unpowered gait from the lift-off state, its nominal control held, until `duration` "
      "or a fall.");
  m.def("hopper_paper_pushes", &HopperPaperPushes, py::arg("params") = HopperParameters{},
        py::arg("scale") = 1.0, "+150 N at 1.0 s and -250 N at 2.0 s, 50 ms each, times scale.");

  py::class_<HopperRunMetrics>(m, "HopperRunMetrics", "What a hopper run did (hopper_analysis.h).")
      .def_readonly("hops", &HopperRunMetrics::hops, "Lift-offs.")
      .def_readonly("touchdowns", &HopperRunMetrics::touchdowns)
      .def_readonly("liftoff_deviations", &HopperRunMetrics::liftoff_deviations)
      .def_readonly("mean_speed", &HopperRunMetrics::mean_speed)
      .def("__repr__", [](py::handle self) { return FieldsRepr(self); });
  m.def("measure_hopper_run", &MeasureHopperRun, py::arg("run"), py::arg("x0"));
  m.def("hopper_mean_speed", &HopperMeanSpeed, py::arg("run"), py::arg("t0"), py::arg("t1"),
        "Forward speed over the whole cycles within [t0, t1]; NaN with fewer than two lift-offs.");
  m.def("hopper_free_states_at_liftoff", &HopperFreeStatesAtLiftoff,
        "The states over which the lift-off-to-lift-off cycle maps are measured.");

  py::enum_<HopperFeedback>(m, "HopperFeedback", "The feedback designs (hopper_analysis.h).")
      .value(MULTIPHASE_ENUM_VALUE(HopperFeedback, kOneCycle))
      .value(MULTIPHASE_ENUM_VALUE(HopperFeedback, kPeriodic))
      .value(MULTIPHASE_ENUM_VALUE(HopperFeedback, kPeriodicBryson));
  m.def(
      "hopper_feedback_name", [](HopperFeedback d) { return ToString(d); }, py::arg("design"),
      "'one_cycle', 'periodic', 'periodic_bryson'.");
  m.def("hopper_cycle_design", &HopperCycleDesign, py::arg("design"), py::arg("task"),
        py::arg("feed_back_x") = false,
        "The CycleDesignOptions of `design` on a hopper cycle (for design_cycle_controller).");

  m.attr("HOPPER_MULTICYCLE") = kHopperMulticycle;
  m.attr("HOPPER_PUSH") = kHopperPush;
  py::class_<HopperRunOptions> run_options(m, "HopperRunOptions",
                                           "Which runs make_hopper_runs adds (hopper_analysis.h).");
  run_options.def_readwrite(MULTIPHASE_FIELD(HopperRunOptions, simulator))
      .def_readwrite(MULTIPHASE_FIELD(HopperRunOptions, multicycle_time))
      .def_readwrite(MULTIPHASE_FIELD(HopperRunOptions, push_time))
      .def_readwrite(MULTIPHASE_FIELD(HopperRunOptions, record_push_runs_fully))
      .def_readwrite(MULTIPHASE_FIELD(HopperRunOptions, gain_scan_cases))
      .def_readwrite(MULTIPHASE_FIELD(HopperRunOptions, gain_scales))
      .def_readwrite(MULTIPHASE_FIELD(HopperRunOptions, push_scales));
  DefKeywordInit(run_options,
                 std::function<void(const HopperRunOptions&)>(&CheckValid<HopperRunOptions>));
  DefIsValid(run_options);
  m.def("make_hopper_runs", &MakeHopperRuns, py::arg("params"), py::arg("controllers"),
        py::arg("x0"), py::arg("options") = HopperRunOptions{},
        "The study's runs of every controller ({design name: {cycle name: CycleController}}) "
        "from x0, as a PolicyBatch: per design and cycle RunKey(design, cycle, HOPPER_MULTICYCLE) "
        "and RunKey(design, cycle, HOPPER_PUSH), then the scans at their scales.");
}

// Each model's solver settings, as its study uses them (the sweeps read theirs here).
void BindSolverSettings(py::module_& m) {
  py::class_<LinearSwitchingSolverSettings> linear(
      m, "LinearSwitchingSolverSettings",
      "Table I's solver settings (linear_switching.h): ilqr, descent (the paper's (28)), lbfgs.");
  linear.def_readwrite("ilqr", &LinearSwitchingSolverSettings::ilqr)
      .def_readwrite("descent", &LinearSwitchingSolverSettings::descent)
      .def_readwrite("lbfgs", &LinearSwitchingSolverSettings::lbfgs)
      .def("time_optimization", &LinearSwitchingSolverSettings::TimeOptimization, py::arg("method"),
           "descent or lbfgs as TemporalOptions, with ilqr as their inner.");
  DefKeywordInit(linear, {});

  py::class_<BrachiationSolverSettings> brachiation(
      m, "BrachiationSolverSettings", "The brachiation task's solver settings (brachiation.h).");
  brachiation.def_readwrite("ilqr", &BrachiationSolverSettings::ilqr)
      .def_readwrite("temporal", &BrachiationSolverSettings::temporal)
      .def_readwrite("min_duration", &BrachiationSolverSettings::min_duration)
      .def("time_optimization", &BrachiationSolverSettings::TimeOptimization,
           py::arg("phase_count"),
           "temporal with ilqr as its inner and, for L-BFGS, min_duration on every phase.");
  DefKeywordInit(brachiation, {});

  py::class_<HopperSolverSettings> hopper(m, "HopperSolverSettings",
                                          "The hopper's solver settings (hopper.h).");
  hopper.def_readwrite("ilqr", &HopperSolverSettings::ilqr)
      .def_readwrite("temporal", &HopperSolverSettings::temporal)
      .def("time_optimization", &HopperSolverSettings::TimeOptimization,
           "temporal with ilqr as its inner.");
  DefKeywordInit(hopper, {});
}

}  // namespace

void BindModels(py::module_& m) {
  BindLinearSwitching(m);
  BindBrachiation(m);
  BindHopper(m);
  BindHopperAnalysis(m);
  BindSolverSettings(m);
}

}  // namespace python
}  // namespace multiphase
