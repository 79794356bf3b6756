#include "temporal/duration_gradient.h"

#include <stdexcept>

#include "core/validation.h"
#include "hybrid/switch_step.h"

namespace multiphase {

DurationGradient ComputeDurationGradient(const HybridProblem& problem, const Linearization& lin) {
  const int phases = problem.phase_count();
  CheckSize("linearization phases", lin.steps.size(), phases);
  DurationGradient g;
  g.step = Vector::Zero(phases);
  g.duration = Vector::Zero(phases);
  Vector lambda = lin.terminal_gradient;  // lambda_{k+1} while walking back
  Vector lambda_minus;
  for (int j = phases - 1; j >= 0; --j) {
    const auto& steps = lin.steps[j];
    CheckSize("linearization steps of phase " + std::to_string(j), steps.size(),
              problem.phases[j].steps);
    for (int k = problem.phases[j].steps - 1; k >= 0; --k) {
      const StepResult& s = steps[k];
      g.step[j] += s.cost_h + lambda.dot(s.F_h);
      lambda = s.cost_x + s.A.transpose() * lambda;
    }
    if (j > 0) {
      SwitchCostToGoGradient(lin, j - 1, lambda, &lambda_minus);
      lambda.swap(lambda_minus);
    }
    g.duration[j] = g.step[j] / problem.phases[j].steps + problem.phases[j].time_cost_weight;
  }
  CheckFinite("duration gradient", g.duration);
  return g;
}

}  // namespace multiphase
