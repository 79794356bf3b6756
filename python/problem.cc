// hybrid/ (problem.h, trajectory.h, rollout.h): phases, switches and the problem, trajectories
// and their times, the linearization, the nominal and resampled controls.
#include "hybrid/problem.h"

#include <pybind11/stl_bind.h>

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "hybrid/rollout.h"
#include "hybrid/trajectory.h"
#include "python/binding_support.h"

namespace multiphase {
namespace python {
namespace {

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

// The rows of every phase's states (or controls) one after the other.
Matrix StackPhases(const Trajectory& t, bool states) {
  std::vector<Vector> rows;
  for (const PhaseTrajectory& p : t.phases) {
    const std::vector<Vector>& part = states ? p.x : p.u;
    rows.insert(rows.end(), part.begin(), part.end());
  }
  return StackRows(rows, rows.empty() ? 0 : rows.front().size());
}

}  // namespace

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

}  // namespace python
}  // namespace multiphase
