// Where an integrator's time goes along a trajectory: every control step of it taken again, one
// at a time, with the wall time per step and, for CVODES, its counters per step: where the
// work-precision ratio of two integrators comes from (convergence study,
// bench/cvodes_step_bench).
#ifndef MULTIPHASE_HYBRID_STEP_PROFILE_H_
#define MULTIPHASE_HYBRID_STEP_PROFILE_H_

#include "hybrid/problem.h"
#include "hybrid/trajectory.h"
#include "integrators/integrator.h"

namespace multiphase {

struct StepProfile {
  int steps = 0;                // control steps per pass
  double seconds_per_step = 0;  // the fastest of the passes, per step
  // CVODES's counters per control step (0 for the explicit integrators).
  double internal_steps = 0, rhs_evals = 0, sensitivity_rhs_evals = 0, newton_iterations = 0,
         linear_setups = 0;
};

// Steps `integrator` from each (x_k, u_k) of `trajectory` on `problem` (its phases' models,
// running costs and step lengths) `passes` times. Throws std::invalid_argument if the
// trajectory does not fit the problem or passes < 1, std::runtime_error (with the step and the
// integrator's message) if a step fails.
StepProfile ProfileSteps(const HybridProblem& problem, const Trajectory& trajectory,
                         Integrator& integrator, StepOutput output, int passes = 3);

}  // namespace multiphase

#endif  // MULTIPHASE_HYBRID_STEP_PROFILE_H_
