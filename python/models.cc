// models/: the paper's three examples, their parameter structs and problem constructors.
#include <memory>

#include "models/brachiation.h"
#include "models/hopper.h"
#include "models/linear_switching.h"
#include "python/binding_support.h"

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
  m.attr("HOPPER_FLIGHT") = static_cast<int>(kHopperFlight);
  m.attr("HOPPER_STANCE") = static_cast<int>(kHopperStance);
  m.attr("HOPPER_TOUCHDOWN") = static_cast<int>(kHopperTouchdown);
  m.attr("HOPPER_LIFTOFF") = static_cast<int>(kHopperLiftoff);
}

}  // namespace

void BindModels(py::module_& m) {
  BindLinearSwitching(m);
  BindBrachiation(m);
  BindHopper(m);
}

}  // namespace python
}  // namespace multiphase
