// Where the accurate path's time goes, one control step at a time: each problem's first phase
// (Table I's oscillator, 2 x 1, h = 0.01 s; the hopper's flight, h = 2 ms; brachiation, 8 x 2,
// h = 0.01 s) stepped along a moving trajectory (five rk4 iLQR iterations from the first
// guess), by cvodes_bdf at several tolerances and by rk4, with and without derivatives.
// Counters per control step (hybrid/step_profile.h): the CVODES internal steps, right-hand sides,
// sensitivity right-hand sides, Newton iterations and linear-solver setups; `vs_rk4`, the time
// of the step over rk4's on the same steps, and `internal_step_vs_rk4_step`, one internal step
// over one whole rk4 step, both measured in the same benchmark. The work-precision ratio of a
// solve (work_precision_bench) is below vs_rk4 times the ratio of the solves' iLQR
// iterations: the backward pass costs the same on both.
#include <benchmark/benchmark.h>

#include <functional>
#include <memory>
#include <string>

#include "hybrid/ilqr.h"
#include "hybrid/individual.h"
#include "hybrid/step_profile.h"
#include "integrators/integrator_factory.h"
#include "models/brachiation.h"
#include "models/hopper.h"
#include "models/linear_switching.h"

namespace multiphase {
namespace {

// A problem's first phase alone and a trajectory through it.
struct StepSequence {
  HybridProblem problem;
  Trajectory path;
};

StepSequence Along(const HybridProblem& full, const Controls* guess) {
  StepSequence s{PhaseSubproblem(full, 0, full.initial_state), {}};
  IlqrOptions options;
  options.max_iterations = 5;  // moving, not converged: a typical iterate
  HybridIlqr solver(*MakeIntegrator("rk4"), options);
  IlqrSolution solution;
  solver.Solve(s.problem, guess, &solution);
  s.path = solution.trajectory;
  return s;
}

StepSequence Linear() {
  LinearSwitchingParameters p;
  p.step = 0.01;
  return Along(MakeLinearSwitchingProblem(p), nullptr);
}

StepSequence Hopper() {
  HopperTaskParameters task;
  task.dt = 0.002;
  return Along(MakeHopperProblem(HopperParameters{}, task), nullptr);
}

StepSequence Brachiation() {
  BrachiationTaskParameters task;
  task.step = 0.01;
  const HybridProblem problem = MakeBrachiationProblem(BrachiationParameters{}, task);
  const Controls guess = {BrachiationGuessControls(problem.phases[0], 0, problem.initial_state)};
  return Along(problem, &guess);
}

void BM_ControlStep(benchmark::State& state, const std::function<StepSequence()>& make, double rtol,
                    StepOutput output) {
  const StepSequence s = make();
  IntegratorOptions options;
  options.rtol = rtol;
  options.atol = rtol * 1e-2;  // as the convergence study
  const auto bdf = MakeIntegrator("cvodes_bdf", options);
  const auto rk4 = MakeIntegrator("rk4");
  StepProfile profile;
  for (auto _ : state) profile = ProfileSteps(s.problem, s.path, *bdf, output, 1);
  const double rk4_seconds = ProfileSteps(s.problem, s.path, *rk4, output, 5).seconds_per_step;
  const double bdf_seconds = ProfileSteps(s.problem, s.path, *bdf, output, 5).seconds_per_step;
  state.counters["control_steps"] = profile.steps;
  state.counters["vs_rk4"] = bdf_seconds / rk4_seconds;
  state.counters["internal_steps"] = profile.internal_steps;
  state.counters["rhs"] = profile.rhs_evals;
  state.counters["sensitivity_rhs"] = profile.sensitivity_rhs_evals;
  state.counters["newton"] = profile.newton_iterations;
  state.counters["lu_setups"] = profile.linear_setups;
  state.counters["internal_step_vs_rk4_step"] = bdf_seconds / profile.internal_steps / rk4_seconds;
}

void RegisterAll() {
  const std::vector<std::pair<std::string, std::function<StepSequence()>>> problems = {
      {"linear", Linear}, {"hopper", Hopper}, {"brachiation", Brachiation}};
  for (const auto& [problem, make] : problems) {
    for (const auto& [label, output] :
         {std::pair{"derivatives", StepOutput::kDerivatives}, {"value", StepOutput::kValue}}) {
      for (const auto& [rtol, name] :
           {std::pair{1e-4, "1e-4"}, {1e-6, "1e-6"}, {1e-8, "1e-8"}, {1e-10, "1e-10"}}) {
        benchmark::RegisterBenchmark(
            ("ControlStep/" + problem + "/cvodes_bdf/" + label + "/rtol:" + name).c_str(),
            BM_ControlStep, make, rtol, output);
      }
    }
  }
}

const int kRegistered = (RegisterAll(), 0);

}  // namespace
}  // namespace multiphase
