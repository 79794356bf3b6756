#include "hybrid/step_profile.h"

#include <algorithm>
#include <chrono>
#include <stdexcept>
#include <string>

#include "integrators/cvodes_integrator.h"

namespace multiphase {

StepProfile ProfileSteps(const HybridProblem& problem, const Trajectory& trajectory,
                         Integrator& integrator, StepOutput output, int passes) {
  if (passes < 1)
    throw std::invalid_argument("ProfileSteps: passes must be >= 1, got " + std::to_string(passes));
  if (trajectory.phases.size() != problem.phases.size())
    throw std::invalid_argument("ProfileSteps: the trajectory has " +
                                std::to_string(trajectory.phases.size()) + " phases, the problem " +
                                std::to_string(problem.phase_count()));
  StepProfile profile;
  for (int j = 0; j < problem.phase_count(); ++j) {
    const PhaseTrajectory& path = trajectory.phases[j];
    if (static_cast<int>(path.u.size()) != problem.phases[j].steps ||
        path.x.size() != path.u.size() + 1)
      throw std::invalid_argument("ProfileSteps: phase " + std::to_string(j) + " has " +
                                  std::to_string(path.u.size()) + " controls and " +
                                  std::to_string(path.x.size()) + " states, expected " +
                                  std::to_string(problem.phases[j].steps) + " and one more");
    profile.steps += problem.phases[j].steps;
  }
  const auto* cvodes = dynamic_cast<const CvodesIntegrator*>(&integrator);
  CvodesIntegrator::Stats total;  // of the first pass (every pass takes the same steps)
  StepResult r;
  double fastest = 1e300;
  for (int pass = 0; pass < passes; ++pass) {
    const auto start = std::chrono::steady_clock::now();
    for (int j = 0; j < problem.phase_count(); ++j) {
      const Phase& phase = problem.phases[j];
      const PhaseTrajectory& path = trajectory.phases[j];
      for (int k = 0; k < phase.steps; ++k) {
        integrator.Step(problem.dynamics(j), phase.running_cost.get(), path.x[k], path.u[k],
                        phase.step_length(), output, &r);
        if (!r.ok)
          throw std::runtime_error("ProfileSteps: phase " + std::to_string(j) + ", step " +
                                   std::to_string(k) + ": " + r.message);
        if (!cvodes || pass > 0) continue;
        const CvodesIntegrator::Stats& last = cvodes->last_stats();
        total.steps += last.steps;
        total.rhs_evals += last.rhs_evals;
        total.sensitivity_rhs_evals += last.sensitivity_rhs_evals;
        total.nonlinear_iterations += last.nonlinear_iterations;
        total.linear_setups += last.linear_setups;
      }
    }
    fastest = std::min(
        fastest, std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  }
  const double n = profile.steps;
  profile.seconds_per_step = fastest / n;
  profile.internal_steps = total.steps / n;
  profile.rhs_evals = total.rhs_evals / n;
  profile.sensitivity_rhs_evals = total.sensitivity_rhs_evals / n;
  profile.newton_iterations = total.nonlinear_iterations / n;
  profile.linear_setups = total.linear_setups / n;
  return profile;
}

}  // namespace multiphase
