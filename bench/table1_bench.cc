// Table I's solves timed in C++, the reference for bench/python_bench.py, which times the same
// solves from Python (the overhead of the bindings) and with the model written in Python. One
// solver per case, reused across iterations as a script would; default options but the
// linearization threads (the argument: 1, or 2, the default), the study's step 0.01 s.
#include <benchmark/benchmark.h>

#include "hybrid/ilqr.h"
#include "hybrid/individual.h"
#include "integrators/integrator_factory.h"
#include "models/linear_switching.h"
#include "temporal/temporal_optimizer.h"

namespace multiphase {
namespace {

HybridProblem Table1(double step) {
  LinearSwitchingParameters parameters;
  parameters.step = step;
  return MakeLinearSwitchingProblem(parameters);
}

IlqrOptions Threads(const benchmark::State& state) {
  IlqrOptions options;
  options.num_threads = static_cast<int>(state.range(0));
  return options;
}

void BM_CompleteFixed(benchmark::State& state, const std::string& integrator_name, double step) {
  const HybridProblem problem = Table1(step);
  const auto integrator = MakeIntegrator(integrator_name);
  HybridIlqr solver(*integrator, Threads(state));
  for (auto _ : state) {
    IlqrSolution solution;
    const IlqrSummary summary = solver.Solve(problem, nullptr, &solution);
    if (!summary.IsSolutionUsable()) state.SkipWithError(summary.BriefReport().c_str());
    benchmark::DoNotOptimize(solution.cost());
  }
}

void BM_IndividualFixed(benchmark::State& state, const std::string& integrator_name) {
  const HybridProblem problem = Table1(0.01);
  const auto integrator = MakeIntegrator(integrator_name);
  HybridIlqr solver(*integrator, Threads(state));
  for (auto _ : state) {
    const IndividualSolution solution = SolveIndividually(problem, solver);
    if (!solution.IsSolutionUsable()) state.SkipWithError(solution.message.c_str());
    benchmark::DoNotOptimize(solution.cost());
  }
}

// The default L-BFGS refinement (on cvodes_bdf it converges to the stationary point).
void BM_CompleteTimeOptimization(benchmark::State& state, const std::string& integrator_name) {
  const HybridProblem problem = Table1(0.01);
  const auto integrator = MakeIntegrator(integrator_name);
  TemporalOptions options;
  options.inner = Threads(state);
  TemporalOptimizer optimizer(*integrator, options);
  for (auto _ : state) {
    TemporalSolution solution;
    const TemporalSummary summary = optimizer.Solve(problem, nullptr, &solution);
    if (!summary.IsSolutionUsable()) state.SkipWithError(summary.BriefReport().c_str());
    benchmark::DoNotOptimize(solution.solution.cost());
  }
}

BENCHMARK_CAPTURE(BM_CompleteFixed, euler, std::string("euler"), 0.01)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_CompleteFixed, cvodes_bdf, std::string("cvodes_bdf"), 0.01)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
// One step per phase: almost no work, so the Python side's difference is its cost per call.
BENCHMARK_CAPTURE(BM_CompleteFixed, euler_one_step_per_phase, std::string("euler"), 1.0)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_IndividualFixed, euler, std::string("euler"))
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_CompleteTimeOptimization, cvodes_bdf, std::string("cvodes_bdf"))
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
}  // namespace multiphase
