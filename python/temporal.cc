// temporal/: the optimization of the switch instants and the final time.
#include "python/binding_support.h"
#include "python/solvers.h"
#include "temporal/duration_gradient.h"
#include "temporal/durations.h"
#include "temporal/method_comparison.h"
#include "temporal/temporal_optimizer.h"

namespace multiphase {
namespace python {
namespace {

// temporal/method_comparison.h: the four ways of solving, as the studies run them.
void BindMethodComparison(py::module_& m) {
  py::enum_<TimedStart>(m, "TimedStart", "Where a timed way starts (method_comparison.h).")
      .value(MULTIPHASE_ENUM_VALUE(TimedStart, kNominal))
      .value(MULTIPHASE_ENUM_VALUE(TimedStart, kFixedSolution))
      .value(MULTIPHASE_ENUM_VALUE(TimedStart, kIndividualFixed))
      .value(MULTIPHASE_ENUM_VALUE(TimedStart, kGiven));

  py::class_<MethodComparisonOptions> comparison_options(
      m, "MethodComparisonOptions",
      "Which ways run, where the timed ones start, the individual way's first guess per phase "
      "(phase_guess(subproblem, phase) -> a list of controls, or None) and the curvatures.");
  comparison_options.def_readwrite(MULTIPHASE_FIELD(MethodComparisonOptions, complete_fixed))
      .def_readwrite(MULTIPHASE_FIELD(MethodComparisonOptions, complete_timed))
      .def_readwrite(MULTIPHASE_FIELD(MethodComparisonOptions, individual_fixed))
      .def_readwrite(MULTIPHASE_FIELD(MethodComparisonOptions, individual_timed))
      .def_readwrite(MULTIPHASE_FIELD(MethodComparisonOptions, complete_timed_start))
      .def_readwrite(MULTIPHASE_FIELD(MethodComparisonOptions, individual_timed_start))
      .def_readwrite(MULTIPHASE_FIELD(MethodComparisonOptions, phase_guess))
      .def_readwrite(MULTIPHASE_FIELD(MethodComparisonOptions, analyze_complete_curvature))
      .def_readwrite(MULTIPHASE_FIELD(MethodComparisonOptions, analyze_individual_curvature));
  DefKeywordInit(comparison_options, std::function<void(const MethodComparisonOptions&)>(
                                         &CheckValid<MethodComparisonOptions>));
  DefIsValid(comparison_options);

  py::class_<CompleteFixedResult>(m, "CompleteFixedResult", "The complete way at fixed durations.")
      .def_readonly("ran", &CompleteFixedResult::ran)
      .def_readonly("summary", &CompleteFixedResult::summary)
      .def_readonly("solution", &CompleteFixedResult::solution);
  py::class_<CompleteTimedResult>(m, "CompleteTimedResult",
                                  "The complete way with the durations optimized.")
      .def_readonly("ran", &CompleteTimedResult::ran)
      .def_readonly("summary", &CompleteTimedResult::summary)
      .def_readonly("solution", &CompleteTimedResult::solution)
      .def_readonly("curvature", &CompleteTimedResult::curvature);
  py::class_<IndividualResult>(m, "IndividualResult", "An individual way, fixed or timed.")
      .def_readonly("ran", &IndividualResult::ran)
      .def_readonly("solution", &IndividualResult::solution)
      .def_readonly("phase_summaries", &IndividualResult::phase_summaries)
      .def_readonly("phase_curvatures", &IndividualResult::phase_curvatures);
  py::class_<MethodComparison>(m, "MethodComparison", "The four ways of solving and their results.")
      .def_readonly("complete_fixed", &MethodComparison::complete_fixed)
      .def_readonly("complete_timed", &MethodComparison::complete_timed)
      .def_readonly("individual_fixed", &MethodComparison::individual_fixed)
      .def_readonly("individual_timed", &MethodComparison::individual_timed)
      .def_readonly("message", &MethodComparison::message)
      .def("is_solution_usable", &MethodComparison::IsSolutionUsable);

  m.def(
      "compare_methods",
      [](const HybridProblem& problem, const Integrator& integrator, const IlqrOptions& ilqr,
         const TemporalOptions& temporal, const MethodComparisonOptions& options) {
        // As a solver's solve: one thread and the GIL kept for a Python model.
        ForgetCallbackErrors(ilqr);
        ForgetCallbackErrors(temporal);
        MethodComparison result = RunWithPythonModels(problem, [&](bool python_model) {
          return python_model ? CompareMethods(problem, integrator, OneThread(ilqr),
                                               OneThread(temporal), options)
                              : CompareMethods(problem, integrator, ilqr, temporal, options);
        });
        RaiseCallbackErrors(temporal);
        RaiseCallbackErrors(ilqr);
        return result;
      },
      py::arg("problem"), py::arg("integrator"), py::arg("ilqr"), py::arg("temporal"),
      py::arg("options") = MethodComparisonOptions{},
      "The ways asked for (C++ CompareMethods): complete fixed, individual fixed, complete "
      "timed, individual timed, each timed one from where options says; the fixed ways by "
      "iLQR with `ilqr`, the timed ones by one TemporalOptimizer with `temporal`.");
}

}  // namespace

void BindTemporal(py::module_& m) {
  py::enum_<TemporalMethod>(m, "TemporalMethod")
      .value(MULTIPHASE_ENUM_VALUE(TemporalMethod, kLbfgs))
      .value(MULTIPHASE_ENUM_VALUE(TemporalMethod, kGradientDescent));
  py::enum_<FinalTime>(m, "FinalTime")
      .value(MULTIPHASE_ENUM_VALUE(FinalTime, kFree))
      .value(MULTIPHASE_ENUM_VALUE(FinalTime, kFixed));

  py::class_<TemporalOptions> options(
      m, "TemporalOptions",
      "The outer optimizer's settings (temporal_optimizer.h); `inner` is the IlqrOptions.");
  options.def_readwrite(MULTIPHASE_FIELD(TemporalOptions, method))
      .def_readwrite(MULTIPHASE_FIELD(TemporalOptions, final_time))
      .def_readwrite(MULTIPHASE_FIELD(TemporalOptions, lower_durations))
      .def_readwrite(MULTIPHASE_FIELD(TemporalOptions, upper_durations))
      .def_readwrite(MULTIPHASE_FIELD(TemporalOptions, max_iterations))
      .def_readwrite(MULTIPHASE_FIELD(TemporalOptions, gradient_tolerance))
      .def_readwrite(MULTIPHASE_FIELD(TemporalOptions, function_tolerance))
      .def_readwrite(MULTIPHASE_FIELD(TemporalOptions, initial_step_limit))
      .def_readwrite(MULTIPHASE_FIELD(TemporalOptions, learning_rate))
      .def_readwrite(MULTIPHASE_FIELD(TemporalOptions, min_learning_rate))
      .def_readwrite(MULTIPHASE_FIELD(TemporalOptions, inner))
      .def_readwrite(MULTIPHASE_FIELD(TemporalOptions, log_to_stderr));
  DefCallback<TemporalOptions, TemporalIteration>(options, "TemporalOptions.callback",
                                                  HeaderDoc("TemporalOptions::callback"));
  DefLogSink(options, HeaderDoc("TemporalOptions::log_sink"));
  DefKeywordInit(options,
                 std::function<void(const TemporalOptions&)>(&CheckValid<TemporalOptions>));
  DefIsValid(options);

  py::enum_<TemporalTermination>(m, "TemporalTermination")
      .value(MULTIPHASE_ENUM_VALUE(TemporalTermination, kConvergence))
      .value(MULTIPHASE_ENUM_VALUE(TemporalTermination, kNoConvergence))
      .value(MULTIPHASE_ENUM_VALUE(TemporalTermination, kFailure))
      .value(MULTIPHASE_ENUM_VALUE(TemporalTermination, kUserSuccess))
      .value(MULTIPHASE_ENUM_VALUE(TemporalTermination, kUserAbort));

  py::class_<TemporalIteration>(m, "TemporalIteration", "The record of one outer iteration.")
      .def_readonly("iteration", &TemporalIteration::iteration)
      .def_readonly("durations", &TemporalIteration::durations)
      .def_readonly("cost", &TemporalIteration::cost)
      .def_readonly("gradient_norm", &TemporalIteration::gradient_norm)
      .def_readonly("inner_solves", &TemporalIteration::inner_solves)
      .def_readonly("inner_iterations", &TemporalIteration::inner_iterations)
      .def_readonly("time", &TemporalIteration::time)
      .def("__repr__", [](py::handle self) { return FieldsRepr(self); });

  py::class_<TemporalSummary>(m, "TemporalSummary", "How a time optimization ended.")
      .def_readonly("method", &TemporalSummary::method)
      .def_readonly("termination", &TemporalSummary::termination)
      .def_readonly("message", &TemporalSummary::message)
      .def_readonly("initial_cost", &TemporalSummary::initial_cost)
      .def_readonly("final_cost", &TemporalSummary::final_cost)
      .def_readonly("initial_durations", &TemporalSummary::initial_durations)
      .def_readonly("final_durations", &TemporalSummary::final_durations)
      .def_readonly("final_gradient_norm", &TemporalSummary::final_gradient_norm)
      .def_property_readonly(
          "iterations",
          [](const TemporalSummary& s) {
            py::list out;
            for (const TemporalIteration& it : s.iterations) out.append(py::cast(it));
            return out;
          },
          "A list of TemporalIteration records.")
      .def_readonly("num_inner_solves", &TemporalSummary::num_inner_solves)
      .def_readonly("num_inner_iterations", &TemporalSummary::num_inner_iterations)
      .def_readonly("num_failed_inner_solves", &TemporalSummary::num_failed_inner_solves)
      .def_readonly("last_inner_failure", &TemporalSummary::last_inner_failure)
      .def_readonly("num_restarts", &TemporalSummary::num_restarts)
      .def_readonly("num_newton_steps", &TemporalSummary::num_newton_steps)
      .def_readonly("total_time", &TemporalSummary::total_time)
      .def("is_solution_usable", &TemporalSummary::IsSolutionUsable)
      .def("brief_report", &TemporalSummary::BriefReport)
      .def("__repr__",
           [](const TemporalSummary& s) { return "<TemporalSummary " + s.BriefReport() + ">"; });

  py::class_<DurationGradient>(m, "DurationGradient", "dJ/dh_j and dJ/dtau_j.")
      .def_readonly("step", &DurationGradient::step)
      .def_readonly("duration", &DurationGradient::duration);
  m.def("compute_duration_gradient", &ComputeDurationGradient, py::arg("problem"),
        py::arg("linearization"),
        "The exact dJ/dtau by the discrete adjoint, at a linearization of the problem.");

  py::class_<TemporalSolution>(m, "TemporalSolution",
                               "The problem at the optimized durations and its inner solution.")
      .def(py::init<>())
      .def_readwrite("problem", &TemporalSolution::problem)
      .def_readwrite("solution", &TemporalSolution::solution)
      .def_readwrite("inner_summary", &TemporalSolution::inner_summary)
      .def_readwrite("gradient", &TemporalSolution::gradient)
      .def("make_policy", &TemporalSolution::MakePolicy, py::arg("options") = PolicyOptions{},
           "The inner solution's law as a Policy of `problem` (the optimized durations).");

  py::class_<PyTemporalOptimizer>(m, "TemporalOptimizer", R"doc(
The optimization of the switch instants and the final time with the inner iLQR
(temporal_optimizer.h). TemporalOptimizer(integrator, options=None, **fields): TemporalOptions
or their fields as keywords (ValueError with the C++ message on invalid ones). Threads and GIL
as HybridIlqr: without the GIL for C++ models, one thread with the GIL for a PythonDynamics.)doc")
      .def(py::init([](const Integrator& integrator, std::optional<TemporalOptions> given,
                       const py::kwargs& kwargs) {
             TemporalOptions o = given.value_or(TemporalOptions{});
             if (!kwargs.empty())
               SetFields(py::cast(&o, py::return_value_policy::reference), kwargs);
             return std::make_unique<PyTemporalOptimizer>(integrator, o);
           }),
           py::arg("integrator"), py::arg("options") = py::none())
      .def_property_readonly("options", &PyTemporalOptimizer::options)
      .def(
          "solve",
          [](PyTemporalOptimizer& s, const HybridProblem& problem, py::handle initial_controls) {
            const std::optional<Controls> initial = OptionalControls(initial_controls);
            TemporalSolution solution;
            TemporalSummary summary =
                s.Run(problem, "TemporalOptimizer", [&](TemporalOptimizer& optimizer) {
                  return optimizer.Solve(problem, initial ? &*initial : nullptr, &solution);
                });
            return py::make_tuple(std::move(summary), std::move(solution));
          },
          py::arg("problem"), py::arg("initial_controls") = py::none(),
          "(TemporalSummary, TemporalSolution), from the problem's durations.")
      .def(
          "evaluate",
          [](PyTemporalOptimizer& s, const HybridProblem& problem, const Vector& durations,
             py::handle warm, double gradient_accuracy) {
            const std::optional<Controls> start = OptionalControls(warm);
            TemporalSolution at;
            IlqrSummary inner;
            const bool ok = s.Run(problem, "TemporalOptimizer", [&](TemporalOptimizer& o) {
              return o.Evaluate(problem, durations, start ? &*start : nullptr, &at, &inner,
                                gradient_accuracy);
            });
            return py::make_tuple(ok, std::move(at), std::move(inner));
          },
          py::arg("problem"), py::arg("durations"), py::arg("warm") = py::none(),
          py::arg("gradient_accuracy") = 0.0,
          "J*(tau) and dJ*/dtau: (ok, TemporalSolution, inner IlqrSummary).")
      .def(
          "cost_accuracy",
          [](PyTemporalOptimizer& s, const HybridProblem& problem) {
            return s.For(problem).CostAccuracy();
          },
          py::arg("problem"),
          "How well J* is known, relative to 1 + |J| (for this problem's solver).");

  const auto individually_timed = [](const HybridProblem& problem, PyTemporalOptimizer& optimizer,
                                     py::handle initial_controls) {
    const std::optional<Controls> initial = OptionalControls(initial_controls);
    std::vector<TemporalSummary> summaries;
    IndividualSolution solution =
        optimizer.Run(problem, "TemporalOptimizer", [&](TemporalOptimizer& o) {
          return SolveIndividuallyWithTimeOptimization(problem, o, &summaries,
                                                       initial ? &*initial : nullptr);
        });
    return std::make_pair(std::move(summaries), std::move(solution));
  };
  m.def(
      "solve_individually_timed",
      [individually_timed](const HybridProblem& problem, PyTemporalOptimizer& optimizer,
                           py::handle initial_controls) {
        auto result = individually_timed(problem, optimizer, initial_controls);
        return py::make_tuple(std::move(result.first), std::move(result.second));
      },
      py::arg("problem"), py::arg("optimizer"), py::arg("initial_controls") = py::none(),
      "The individual optimization with each phase's duration optimized (C++ "
      "SolveIndividuallyWithTimeOptimization): (a TemporalSummary per phase, "
      "IndividualSolution), summaries first as every solve() returns them.");
  m.def(
      "solve_individually_with_time_optimization",
      [individually_timed](const HybridProblem& problem, PyTemporalOptimizer& optimizer,
                           py::handle initial_controls) {
        WarnDeprecated(
            "solve_individually_with_time_optimization is deprecated: use "
            "solve_individually_timed, which returns (summaries, solution)");
        auto result = individually_timed(problem, optimizer, initial_controls);
        return py::make_tuple(std::move(result.second), std::move(result.first));
      },
      py::arg("problem"), py::arg("optimizer"), py::arg("initial_controls") = py::none(),
      "Deprecated (removed in the next release): solve_individually_timed with the results in "
      "the old order, (IndividualSolution, a TemporalSummary per phase).");

  py::class_<CurvatureReport>(m, "CurvatureReport", "How J*(tau) curves at a point.")
      .def_readonly("hessian", &CurvatureReport::hessian)
      .def_readonly("hessian_error", &CurvatureReport::hessian_error)
      .def_readonly("eigenvalues", &CurvatureReport::eigenvalues)
      .def_readonly("eigenvectors", &CurvatureReport::eigenvectors)
      .def_readonly("gradient_norm", &CurvatureReport::gradient_norm)
      .def_readonly("newton_decrease", &CurvatureReport::newton_decrease)
      .def_readonly("stationary", &CurvatureReport::stationary)
      .def_readonly("classification", &CurvatureReport::classification);
  m.def(
      "analyze_curvature",
      [](PyTemporalOptimizer& optimizer, const TemporalSolution& at, double relative_step,
         double stationary_tolerance) {
        return optimizer.Run(at.problem, "TemporalOptimizer", [&](TemporalOptimizer& o) {
          return AnalyzeCurvature(o, at, relative_step, stationary_tolerance);
        });
      },
      py::arg("optimizer"), py::arg("at"), py::arg("relative_step") = 1e-3,
      py::arg("stationary_tolerance") = 1e-5,
      "The Hessian of J*(tau) by differences of the exact gradient, and what the point is.");

  m.def("scaling_factors", &ScalingFactors, py::arg("nominal_durations"), py::arg("durations"),
        "The paper's beta_j = tau0_j / tau_j.");
  BindMethodComparison(m);
}

}  // namespace python
}  // namespace multiphase
