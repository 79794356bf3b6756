// Bindings of the cycle design and the batch of policy runs (hybrid/cycle_design.h,
// hybrid/policy_batch.h): what a study of a gait's many cycles is built from.
#include <pybind11/operators.h>

#include <functional>
#include <string>
#include <vector>

#include "hybrid/cycle_design.h"
#include "hybrid/ilqr.h"
#include "hybrid/policy_batch.h"
#include "python/binding_support.h"
#include "python/python_dynamics.h"

namespace multiphase {
namespace python {

void BindCycles(py::module_& m) {
  py::class_<NominalCycle> cycle_class(
      m, "NominalCycle",
      "A nominal cycle: its problem (with its durations), trajectory and iLQR gains.");
  cycle_class.def_readwrite("problem", &NominalCycle::problem)
      .def_readwrite("trajectory", &NominalCycle::trajectory)
      .def_property(
          "gains", [](const NominalCycle& c) { return StackMatrices(c.gains); },
          [](NominalCycle& c, py::handle gains) { c.gains = MatricesFromPython(gains, "gains"); },
          "Per phase an (n_j, m, n) array.")
      .def_static(
          "of",
          [](const HybridProblem& problem, const IlqrSolution& solution) {
            return NominalCycle{problem, solution.trajectory, solution.gains};
          },
          py::arg("problem"), py::arg("solution"),
          "The cycle of a solution (IlqrSolution, TemporalSolution.solution, "
          "IndividualSolution.combined) of `problem`.");
  DefKeywordInit(cycle_class, {});

  py::enum_<CycleFeedback>(m, "CycleFeedback", "The feedback designs of a cycle (cycle_design.h).")
      .value(MULTIPHASE_ENUM_VALUE(CycleFeedback, kOneCycle))
      .value(MULTIPHASE_ENUM_VALUE(CycleFeedback, kPeriodic));

  py::class_<CycleDesignOptions> options(m, "CycleDesignOptions",
                                         "How design_cycle_controller designs (cycle_design.h).");
  options.def_readwrite(MULTIPHASE_FIELD(CycleDesignOptions, feedback))
      .def_readwrite(MULTIPHASE_FIELD(CycleDesignOptions, ignored_states))
      .def_readwrite(MULTIPHASE_FIELD(CycleDesignOptions, free_states))
      .def_readwrite(MULTIPHASE_FIELD(CycleDesignOptions, closing_transition))
      .def_readwrite(MULTIPHASE_FIELD(CycleDesignOptions, running_cost))
      .def_readwrite(MULTIPHASE_FIELD(CycleDesignOptions, one_cycle_policy))
      .def_readwrite(MULTIPHASE_FIELD(CycleDesignOptions, periodic));
  DefKeywordInit(options,
                 std::function<void(const CycleDesignOptions&)>(&CheckValid<CycleDesignOptions>));
  DefIsValid(options);

  py::class_<CycleController> controller(
      m, "CycleController",
      "A design's policy on the event-based dynamics and its cycle-map radii.");
  controller.def_readwrite(MULTIPHASE_FIELD(CycleController, policy))
      .def_readwrite(MULTIPHASE_FIELD(CycleController, event_based_radius))
      .def_readwrite(MULTIPHASE_FIELD(CycleController, time_based_radius))
      .def_readwrite(MULTIPHASE_FIELD(CycleController, max_gain))
      .def_readwrite(MULTIPHASE_FIELD(CycleController, max_gain_by_state))
      .def_readwrite(MULTIPHASE_FIELD(CycleController, periodic))
      .def("__repr__", [](py::handle self) { return FieldsRepr(self); });
  m.def(
      "design_cycle_controller",
      [](const NominalCycle& cycle, const CycleDesignOptions& design, const Integrator& integrator,
         int num_threads) {
        return RunWithPythonModels(cycle.problem, [&](bool python_model) {
          TrajectoryEvaluator evaluator(integrator, python_model ? 1 : num_threads);
          return DesignCycleController(cycle, design, &evaluator);
        });
      },
      py::arg("cycle"), py::arg("options"), py::arg("integrator"), py::arg("num_threads") = 1,
      "Designs options.feedback on `cycle`, linearized with `integrator` (the one the cycle was "
      "optimized with) on num_threads threads. RuntimeError if the linearization fails.");
  m.def("cycle_map_radius", &CycleMapRadius, py::arg("cycle_map"),
        py::arg("states") = std::vector<int>{},
        "The spectral radius of a cycle map restricted to `states` (empty: all).");

  py::class_<RunKey> key(m, "RunKey",
                         "The name of a run of a PolicyBatch: RunKey(design, nominal, scenario, "
                         "scale=1.0); hashable, a dict key.");
  key.def(py::init([](std::string design, std::string nominal, std::string scenario, double scale) {
            return RunKey{design, nominal, scenario, scale};
          }),
          py::arg("design"), py::arg("nominal"), py::arg("scenario"), py::arg("scale") = 1.0)
      .def_readwrite(MULTIPHASE_FIELD(RunKey, design))
      .def_readwrite(MULTIPHASE_FIELD(RunKey, nominal))
      .def_readwrite(MULTIPHASE_FIELD(RunKey, scenario))
      .def_readwrite(MULTIPHASE_FIELD(RunKey, scale))
      .def(py::self == py::self)
      .def("__hash__",
           [](const RunKey& k) {
             return py::hash(py::make_tuple(k.design, k.nominal, k.scenario, k.scale));
           })
      .def("__repr__", [](const RunKey& k) {
        return "RunKey(" + py::repr(py::str(k.design)).cast<std::string>() + ", " +
               py::repr(py::str(k.nominal)).cast<std::string>() + ", " +
               py::repr(py::str(k.scenario)).cast<std::string>() + ", " +
               py::repr(py::float_(k.scale)).cast<std::string>() + ")";
      });

  py::class_<PolicyBatch>(m, "PolicyBatch",
                          "Policy runs by RunKey, simulated on threads; results by key "
                          "(policy_batch.h).")
      .def(py::init<>())
      .def("add", &PolicyBatch::Add, py::arg("key"), py::arg("run"),
           "ValueError on a key already in the batch.")
      .def_property_readonly("keys", &PolicyBatch::keys, "In the order added.")
      .def("__len__", &PolicyBatch::size)
      .def(
          "simulate",
          [](const PolicyBatch& batch, std::shared_ptr<HybridSystem> system, int threads) {
            return RunWithPythonModels(system.get(), [&](bool python_model) {
              return batch.Simulate(system, python_model ? 1 : threads);
            });
          },
          py::arg("system"), py::arg("threads") = 1,
          "Every run on `system` on up to `threads` threads (one with a Python model), without "
          "the GIL for C++ models: {RunKey: SimulationResult}.");
}

}  // namespace python
}  // namespace multiphase
