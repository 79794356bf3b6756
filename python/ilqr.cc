// hybrid/ (ilqr.h, derivative_check.h, individual.h): the hybrid iLQR, its options, summary
// and solution, the derivative check, the individual (phase by phase) driver.
#include "hybrid/ilqr.h"

#include <memory>
#include <optional>
#include <string>
#include <utility>

#include "hybrid/derivative_check.h"
#include "hybrid/individual.h"
#include "python/binding_support.h"
#include "python/python_dynamics.h"
#include "python/solvers.h"

namespace multiphase {
namespace python {
namespace {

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

}  // namespace

void BindIlqr(py::module_& m) {
  py::enum_<CallbackReturn>(m, "CallbackReturn",
                            "What IlqrOptions.callback and TemporalOptions.callback return (None: "
                            "CONTINUE).")
      .value(MULTIPHASE_ENUM_VALUE(CallbackReturn, kContinue))
      .value(MULTIPHASE_ENUM_VALUE(CallbackReturn, kAbort))
      .value(MULTIPHASE_ENUM_VALUE(CallbackReturn, kTerminateSuccessfully));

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
      .def_readwrite(MULTIPHASE_FIELD(IlqrOptions, check_derivatives))
      .def_readwrite(MULTIPHASE_FIELD(IlqrOptions, derivative_check_tolerance));
  DefCallback<IlqrOptions, IlqrIteration>(options, "IlqrOptions.callback",
                                          HeaderDoc("IlqrOptions::callback"));
  DefLogSink(options, HeaderDoc("IlqrOptions::log_sink"));
  DefKeywordInit(options, std::function<void(const IlqrOptions&)>(&CheckValid<IlqrOptions>));
  DefIsValid(options);

  py::enum_<IlqrTermination>(m, "IlqrTermination")
      .value(MULTIPHASE_ENUM_VALUE(IlqrTermination, kConvergence))
      .value(MULTIPHASE_ENUM_VALUE(IlqrTermination, kNoConvergence))
      .value(MULTIPHASE_ENUM_VALUE(IlqrTermination, kFailure))
      .value(MULTIPHASE_ENUM_VALUE(IlqrTermination, kUserSuccess))
      .value(MULTIPHASE_ENUM_VALUE(IlqrTermination, kUserAbort));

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
        const std::optional<DerivativeMismatch> mismatch = RunWithPythonModels(
            problem, [&](bool) { return CheckDerivatives(problem, trajectory, tolerance); });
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

}  // namespace python
}  // namespace multiphase
