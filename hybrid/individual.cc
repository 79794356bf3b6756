#include "hybrid/individual.h"

#include <stdexcept>

#include "hybrid/switch_step.h"

namespace multiphase {

HybridProblem PhaseSubproblem(const HybridProblem& problem, int phase, const Vector& start_state) {
  if (phase < 0 || phase >= problem.phase_count()) {
    throw std::invalid_argument("phase = " + std::to_string(phase) + ": expected 0.." +
                                std::to_string(problem.phase_count() - 1));
  }
  HybridProblem sub;
  sub.system = problem.system;
  sub.initial_state = start_state;
  sub.initial_time = problem.switch_times()[phase] - problem.phases[phase].duration;
  sub.phases = {problem.phases[phase]};
  sub.terminal_cost =
      phase + 1 < problem.phase_count() ? problem.switches[phase].via_cost : problem.terminal_cost;
  sub.Validate();
  return sub;
}

bool IndividualSolution::IsSolutionUsable() const {
  for (const auto& s : summaries)
    if (!s.IsSolutionUsable()) return false;
  return !summaries.empty() && summaries.size() == subproblems.size() &&
         combined.trajectory.phases.size() == problem.phases.size();
}

IndividualSolution SolveIndividually(const HybridProblem& problem, const Integrator& integrator,
                                     const PhaseSolver& phase_solver) {
  problem.Validate();
  IndividualSolution result;
  result.problem = problem;
  Vector start = problem.initial_state;
  for (int j = 0; j < problem.phase_count(); ++j) {
    HybridProblem sub = PhaseSubproblem(result.problem, j, start);
    IlqrSolution solution;
    result.summaries.push_back(phase_solver(&sub, &solution));
    if (result.summaries.back().IsSolutionUsable() && solution.trajectory.phases.size() != 1) {
      result.summaries.back().termination = IlqrTermination::kFailure;
      result.summaries.back().message = "the phase solver returned no trajectory";
    }
    if (!result.summaries.back().IsSolutionUsable()) {
      // A failed solve leaves no trajectory to start the next phase from: the sequence ends
      // here, and the stitched solution stays empty.
      IlqrSummary& failed = result.summaries.back();
      const std::string& name = problem.phases[j].name;
      failed.message = "phase " + std::to_string(j) + (name.empty() ? "" : " (" + name + ")") +
                       ": " + failed.message;
      result.message = "individual optimization stopped: " + failed.message;
      result.subproblems.push_back(std::move(sub));
      result.phases.push_back(std::move(solution));
      return result;
    }
    result.problem.phases[j].duration = sub.phases[0].duration;
    result.phase_costs.push_back(solution.cost());
    const Vector& end = solution.trajectory.final_state();
    if (j + 1 < problem.phase_count()) {
      std::string error;
      if (!StepThroughSwitch(problem, j, end, &start, nullptr, nullptr, nullptr, nullptr, &error)) {
        result.message =
            "individual optimization stopped after phase " + std::to_string(j) + ": " + error;
        result.subproblems.push_back(std::move(sub));
        result.phases.push_back(std::move(solution));
        return result;
      }
    }
    result.subproblems.push_back(std::move(sub));
    result.phases.push_back(std::move(solution));
  }

  Controls controls;
  for (const auto& phase : result.phases) {
    controls.push_back(phase.trajectory.phases[0].u);
    result.combined.gains.push_back(phase.gains[0]);
    result.combined.feedforward.push_back(phase.feedforward[0]);
  }
  result.combined.problem = std::make_shared<const HybridProblem>(result.problem);
  TrajectoryEvaluator evaluator(integrator, 1);
  std::string error;
  if (!evaluator.Rollout(result.problem, controls, &result.combined.trajectory, &error)) {
    throw std::runtime_error("individual optimization: stitched rollout failed: " + error);
  }
  return result;
}

IndividualSolution SolveIndividually(const HybridProblem& problem, HybridIlqr& solver) {
  return SolveIndividually(problem, solver.evaluator().integrator(),
                           [&solver](HybridProblem* sub, IlqrSolution* solution) {
                             return solver.Solve(*sub, nullptr, solution);
                           });
}

}  // namespace multiphase
