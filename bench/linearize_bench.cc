// The thread crossover of the linearization: the wall time of TrajectoryEvaluator::Linearize on
// Table I's problem with N steps per phase, on one thread and on two with the pool forced on
// (set_min_parallel_seconds(0)), for euler and rk4. The per-step counter shows where two threads
// start to pay; the default min_parallel_seconds (hybrid/rollout.cc) comes from it. "auto:1" runs
// two threads with the defaults, which measure both paths and keep the faster one: it must never
// be much slower than one thread.
#include <benchmark/benchmark.h>

#include "hybrid/rollout.h"
#include "integrators/integrator_factory.h"
#include "models/linear_switching.h"

namespace multiphase {
namespace {

void BM_Linearize(benchmark::State& state, const std::string& name) {
  const int n = static_cast<int>(state.range(0)), threads = static_cast<int>(state.range(1));
  const bool automatic = state.range(2) != 0;
  LinearSwitchingParameters p;
  p.step = 1.0 / n;
  const HybridProblem problem = MakeLinearSwitchingProblem(p);
  auto integrator = MakeIntegrator(name);
  TrajectoryEvaluator evaluator(*integrator, threads);
  if (!automatic) evaluator.set_min_parallel_seconds(0.0);
  Trajectory trajectory;
  std::string error;
  evaluator.Rollout(problem, NominalControls(problem), &trajectory, &error);
  Linearization linearization;
  evaluator.Linearize(problem, trajectory, &linearization, &error);  // sizes the buffers
  for (auto _ : state) {
    evaluator.Linearize(problem, trajectory, &linearization, &error);
  }
  state.counters["per_step_us"] = benchmark::Counter(
      1e-6 * problem.total_steps(),
      benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

void RegisterAll() {
  for (const std::string name : {"euler", "rk4"}) {
    auto* b =
        benchmark::RegisterBenchmark(("Linearize/table1/" + name).c_str(), BM_Linearize, name);
    for (int n : {30, 100, 300, 1000, 3000})
      for (int threads : {1, 2}) {
        b->Args({n, threads, 0});
        if (threads == 2) b->Args({n, threads, 1});
      }
    b->ArgNames({"N", "threads", "auto"})->Unit(benchmark::kMicrosecond)->UseRealTime();
  }
}

const int kRegistered = (RegisterAll(), 0);

}  // namespace
}  // namespace multiphase
