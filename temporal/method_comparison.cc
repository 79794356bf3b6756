#include "temporal/method_comparison.h"

#include <stdexcept>

namespace multiphase {

const char* ToString(TimedStart start) {
  switch (start) {
    case TimedStart::kNominal:
      return "nominal";
    case TimedStart::kFixedSolution:
      return "fixed_solution";
    case TimedStart::kIndividualFixed:
      return "individual_fixed";
    case TimedStart::kGiven:
      return "given";
  }
  return "unknown";
}

bool MethodComparisonOptions::IsValid(std::string* error) const {
  auto fail = [error](const std::string& message) {
    if (error) *error = message;
    return false;
  };
  if (individual_timed_start == TimedStart::kIndividualFixed ||
      individual_timed_start == TimedStart::kGiven)
    return fail(std::string("individual_timed_start = ") + ToString(individual_timed_start) +
                ": expected nominal or fixed_solution (the individual way's own fixed solution)");
  if (complete_timed && complete_timed_start == TimedStart::kGiven && given_controls.empty())
    return fail("complete_timed_start = given needs given_controls (one per phase)");
  if (complete_timed && complete_timed_start == TimedStart::kFixedSolution && !complete_fixed)
    return fail("complete_timed_start = fixed_solution needs complete_fixed = true");
  if (complete_timed && complete_timed_start == TimedStart::kIndividualFixed && !individual_fixed)
    return fail("complete_timed_start = individual_fixed needs individual_fixed = true");
  if (individual_timed && individual_timed_start == TimedStart::kFixedSolution && !individual_fixed)
    return fail("individual_timed_start = fixed_solution needs individual_fixed = true");
  if (analyze_complete_curvature && !complete_timed)
    return fail("analyze_complete_curvature needs complete_timed = true");
  if (analyze_individual_curvature && !individual_timed)
    return fail("analyze_individual_curvature needs individual_timed = true");
  return true;
}

MethodComparison CompareMethods(const HybridProblem& problem, const Integrator& integrator,
                                const IlqrOptions& ilqr, const TemporalOptions& temporal,
                                const MethodComparisonOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument("comparison options: " + error);
  MethodComparison out;
  HybridIlqr solver(integrator, ilqr);
  TemporalOptimizer optimizer(integrator, temporal);

  if (options.complete_fixed) {
    CompleteFixedResult& r = out.complete_fixed;
    r.ran = true;
    r.summary = solver.Solve(problem, nullptr, &r.solution);
    if (!r.summary.IsSolutionUsable()) {
      out.message = "complete, fixed durations: " + r.summary.BriefReport();
      return out;
    }
  }
  if (options.individual_fixed) {
    IndividualResult& r = out.individual_fixed;
    r.ran = true;
    if (options.phase_guess) {
      int phase = 0;
      r.solution = SolveIndividually(
          problem, integrator, [&](HybridProblem* subproblem, IlqrSolution* solution) {
            const Controls guess = {options.phase_guess(*subproblem, phase++)};
            return solver.Solve(*subproblem, &guess, solution);
          });
    } else {
      r.solution = SolveIndividually(problem, solver);
    }
    if (!r.solution.IsSolutionUsable()) {
      out.message = "individual, fixed durations: " + r.solution.message;
      return out;
    }
  }
  if (options.complete_timed) {
    CompleteTimedResult& r = out.complete_timed;
    r.ran = true;
    Controls start;
    if (options.complete_timed_start == TimedStart::kFixedSolution)
      start = out.complete_fixed.solution.trajectory.controls();
    else if (options.complete_timed_start == TimedStart::kIndividualFixed)
      start = out.individual_fixed.solution.combined.trajectory.controls();
    else if (options.complete_timed_start == TimedStart::kGiven)
      start = options.given_controls;
    r.summary = optimizer.Solve(
        problem, options.complete_timed_start == TimedStart::kNominal ? nullptr : &start,
        &r.solution);
    if (!r.summary.IsSolutionUsable()) {
      out.message = "complete, time optimization: " + r.summary.BriefReport();
      return out;
    }
    if (options.analyze_complete_curvature) r.curvature = AnalyzeCurvature(optimizer, r.solution);
  }
  if (options.individual_timed) {
    IndividualResult& r = out.individual_timed;
    r.ran = true;
    const bool warm = options.individual_timed_start == TimedStart::kFixedSolution;
    const Controls start =
        warm ? out.individual_fixed.solution.combined.trajectory.controls() : Controls();
    r.solution = SolveIndividuallyWithTimeOptimization(problem, optimizer, &r.phase_summaries,
                                                       warm ? &start : nullptr);
    if (!r.solution.IsSolutionUsable()) {
      out.message = "individual, time optimization: " + r.solution.message;
      return out;
    }
    if (options.analyze_individual_curvature) {
      // Each phase's J*(tau_j) at its optimized duration: the phase's subproblem, its solution
      // and its exact gradient there.
      const IndividualSolution& s = r.solution;
      for (int j = 0; j < problem.phase_count(); ++j) {
        const TemporalSolution at{
            s.subproblems[j], s.phases[j], s.summaries[j],
            ComputeDurationGradient(s.subproblems[j], *s.phases[j].linearization)};
        r.phase_curvatures.push_back(AnalyzeCurvature(optimizer, at));
      }
    }
  }
  return out;
}

}  // namespace multiphase
