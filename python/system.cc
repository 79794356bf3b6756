// hybrid/ (point_costs.h, jumps.h, guard.h, hybrid_system.h): the point and running costs, the
// jump maps, the guards, and the system they make up (modes and transitions).
#include <pybind11/stl_bind.h>

#include <memory>
#include <string>
#include <utility>

#include "hybrid/guard.h"
#include "hybrid/hybrid_system.h"
#include "hybrid/jumps.h"
#include "hybrid/point_costs.h"
#include "integrators/validation.h"
#include "python/binding_support.h"
#include "python/python_dynamics.h"
#include "python/python_parts.h"

namespace multiphase {
namespace python {
namespace {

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

}  // namespace

void BindSystem(py::module_& m) {
  BindCostsAndJumps(m);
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

}  // namespace python
}  // namespace multiphase
