// integrators/: the model interfaces, the integrators by name, one step.
#include <memory>

#include "integrators/dynamics.h"
#include "integrators/integrator.h"
#include "integrators/integrator_factory.h"
#include "integrators/linear_dynamics.h"
#include "integrators/validation.h"
#include "python/binding_support.h"
#include "python/python_dynamics.h"

namespace multiphase {
namespace python {

void BindIntegrators(py::module_& m) {
  py::class_<Dynamics, std::shared_ptr<Dynamics>>(
      m, "Dynamics", "xdot = f(x, u) of one mode (a C++ model, or PythonDynamics).")
      .def_property_readonly("state_size", &Dynamics::state_size)
      .def_property_readonly("control_size", &Dynamics::control_size)
      .def(
          "evaluate",
          [](const Dynamics& d, const Vector& x, const Vector& u) {
            CheckSize("state x", x.size(), d.state_size());
            CheckSize("control u", u.size(), d.control_size());
            Vector f;
            Matrix fx, fu;
            SizeDynamicsOutput(x.size(), u.size(), &f, &fx, &fu);  // outputs arrive sized
            try {
              d.Evaluate(x, u, &f, &fx, &fu);
            } catch (const PythonModelError& e) {
              throw py::error_already_set(e.error());  // the Python exception itself
            }
            CheckDynamicsOutput(d, &f, &fx, &fu);
            return py::make_tuple(f, fx, fu);
          },
          py::arg("x"), py::arg("u"), "(f, fx, fu) at (x, u).");
  BindPythonDynamics(m);
  py::class_<LinearDynamics, Dynamics, std::shared_ptr<LinearDynamics>>(m, "LinearDynamics", R"doc(
An affine mode xdot = A x + B u + c in C++, with its exact Jacobians (fx = A, fu = B).

LinearDynamics(A, B, c): A (n, n), B (n, m) (m = 0: an (n, 0) array for a mode without
controls), c (n,). ValueError naming the argument and both sizes, or the first NaN or Inf. A
linear model needs no C++ of its own: it solves at C++ speed and keeps the GIL released and the
parallel linearization, unlike PythonDynamics.)doc")
      .def(py::init<const Matrix&, const Matrix&, const Vector&>(), py::arg("A"), py::arg("B"),
           py::arg("c"))
      .def_property_readonly("A", &LinearDynamics::A)
      .def_property_readonly("B", &LinearDynamics::B)
      .def_property_readonly("c", &LinearDynamics::c);

  py::class_<RunningCost, std::shared_ptr<RunningCost>>(
      m, "RunningCost", "l(x, u), integrated over each step by the integrator.")
      .def_property_readonly("state_size", &RunningCost::state_size)
      .def_property_readonly("control_size", &RunningCost::control_size)
      .def(
          "evaluate",
          [](const RunningCost& c, const Vector& x, const Vector& u) {
            CheckSize("state x", x.size(), c.state_size());
            CheckSize("control u", u.size(), c.control_size());
            double l = 0.0;
            Vector lx, lu;
            Matrix lxx, lux, luu;
            SizeRunningCostOutput(x.size(), u.size(), &lx, &lu, &lxx, &lux, &luu);
            try {
              c.Evaluate(x, u, &l, &lx, &lu, &lxx, &lux, &luu);
            } catch (const PythonModelError& e) {
              throw py::error_already_set(e.error());
            }
            CheckRunningCostOutput(c, &lx, &lu, &lxx, &lux, &luu);
            return py::make_tuple(l, lx, lu, lxx, lux, luu);
          },
          py::arg("x"), py::arg("u"), "(l, lx, lu, lxx, lux, luu) at (x, u).");

  py::class_<IntegratorOptions> options(
      m, "IntegratorOptions",
      "Settings of the integrators: the tolerances of the adaptive (CVODES) ones, the sub-steps "
      "of the fixed-step ones (integrator.h).");
  options.def_readwrite(MULTIPHASE_FIELD(IntegratorOptions, rtol))
      .def_readwrite(MULTIPHASE_FIELD(IntegratorOptions, atol))
      .def_readwrite(MULTIPHASE_FIELD(IntegratorOptions, max_internal_steps))
      .def_readwrite(MULTIPHASE_FIELD(IntegratorOptions, sensitivity_error_control))
      .def_readwrite(MULTIPHASE_FIELD(IntegratorOptions, substeps))
      .def_readwrite(MULTIPHASE_FIELD(IntegratorOptions, substep_growth));
  DefKeywordInit(options,
                 std::function<void(const IntegratorOptions&)>(&CheckValid<IntegratorOptions>));
  DefIsValid(options);
  m.attr("MIN_RELATIVE_TOLERANCE") = kMinRelativeTolerance;

  py::class_<Integrator, std::shared_ptr<Integrator>>(
      m, "Integrator",
      "One step x_{k+1} = F(x_k, u_k, h) and its sensitivities; from make_integrator(). Used by "
      "one thread at a time (solvers take their own copies).")
      .def_property_readonly("name", &Integrator::name)
      .def_property_readonly("is_adaptive", &Integrator::is_adaptive)
      .def_property_readonly("relative_accuracy", &Integrator::relative_accuracy)
      .def_property_readonly("substeps", &Integrator::substeps)
      .def_property_readonly("substep_growth", &Integrator::substep_growth)
      .def("clone", [](const Integrator& i) { return std::shared_ptr<Integrator>(i.Clone()); })
      .def("__repr__", [](const Integrator& i) { return "<Integrator " + i.name() + ">"; });

  m.def("integrator_names", &IntegratorNames, "The names make_integrator knows, sorted.");
  m.def(
      "make_integrator",
      [](const std::string& name, std::optional<IntegratorOptions> given,
         const py::kwargs& kwargs) {
        IntegratorOptions o = given.value_or(IntegratorOptions{});
        if (!kwargs.empty()) {
          SetFields(py::cast(&o, py::return_value_policy::reference), kwargs);
        }
        return std::shared_ptr<Integrator>(MakeIntegrator(name, o));
      },
      py::arg("name"), py::arg("options") = py::none(),
      "make_integrator('cvodes_bdf', rtol=1e-10): an integrator by name (integrator_names()), "
      "with IntegratorOptions or their fields as keywords. ValueError on an unknown name or "
      "invalid options.");

  py::class_<StepResult>(m, "StepResult", "One step: value, derivatives (if asked), status.")
      .def_readonly("x_next", &StepResult::x_next)
      .def_readonly("cost", &StepResult::cost)
      .def_readonly("A", &StepResult::A)
      .def_readonly("B", &StepResult::B)
      .def_readonly("F_h", &StepResult::F_h)
      .def_readonly("cost_x", &StepResult::cost_x)
      .def_readonly("cost_u", &StepResult::cost_u)
      .def_readonly("cost_h", &StepResult::cost_h)
      .def_readonly("cost_xx", &StepResult::cost_xx)
      .def_readonly("cost_ux", &StepResult::cost_ux)
      .def_readonly("cost_uu", &StepResult::cost_uu)
      .def_readonly("ok", &StepResult::ok)
      .def_readonly("message", &StepResult::message)
      .def("__repr__", [](const StepResult& r) {
        return std::string("<StepResult ") + (r.ok ? "ok" : "failed: " + r.message) + ">";
      });

  m.def(
      "step",
      [](Integrator& integrator, std::shared_ptr<Dynamics> dynamics,
         std::shared_ptr<RunningCost> running_cost, const Vector& x, const Vector& u, double h,
         bool derivatives) {
        if (!dynamics) throw std::invalid_argument("step: dynamics is None");
        StepResult result;
        // Held GIL: one step is microseconds, less than a release costs.
        integrator.Step(*dynamics, running_cost.get(), x, u, h,
                        derivatives ? StepOutput::kDerivatives : StepOutput::kValue, &result);
        RaisePendingInterrupt({AsPythonPart(dynamics.get()), AsPythonPart(running_cost.get())});
        return result;
      },
      py::arg("integrator"), py::arg("dynamics"), py::arg("running_cost"), py::arg("x"),
      py::arg("u"), py::arg("h"), py::arg("derivatives") = true,
      "One step of length h from x under u held (running_cost may be None): a StepResult with "
      "x_next, cost and, if derivatives, A, B, F_h and the cost gradient cost_x, cost_u, cost_h. "
      "A numerical failure (or a model that raised) is ok=False with the message, as in C++; bad "
      "sizes or h <= 0 are a ValueError.");
}

}  // namespace python
}  // namespace multiphase
