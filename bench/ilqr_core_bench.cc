// The iLQR core per solve, per iteration and per step, with the heap allocations it makes
// (a replaced global operator new counts them), on one and two linearization threads:
//   table1/N:       the linear switching problem of Table I at the paper's fixed times
//                   (T_1, T_2, T_f) = (1, 2, 3), N steps per phase;
//   brachiation:    the four-swing brachiation task at the paper's fixed times, 1 ms steps, from
//                   the study's first guess (8 states, 2 bounded commands);
//   pendulum3/N:    three modes of a damped pendulum (2 states, 1 control; stiffness and
//                   damping change at each switch, a velocity-halving jump, via points).
// Counters: iterations, per_iteration_ms, per_step_us, allocs_per_iteration (heap allocations
// between the end of the first iteration and the end of the last, per iteration; 0 is the
// target), and J (to check that a change of the core leaves the answer alone).
//
// Only the public API of HybridIlqr is used, so the same file builds against an older tree for
// side-by-side ratios.
#include <benchmark/benchmark.h>

#include <atomic>
#include <cstdlib>
#include <functional>
#include <new>
#include <utility>

#include "hybrid/ilqr.h"
#include "integrators/integrator_factory.h"
#include "models/brachiation.h"
#include "models/linear_switching.h"
#include "models/test_models.h"
#include "tests/counting_allocator.h"

namespace multiphase {
namespace {

HybridProblem Table1Problem(int steps_per_phase) {
  LinearSwitchingParameters p;
  p.step = 1.0 / steps_per_phase;
  return MakeLinearSwitchingProblem(p);
}

// Three modes of a damped pendulum, a jump that halves the velocity at each switch, via points
// on the state and a terminal target.
HybridProblem Pendulum3Problem(int steps_per_phase) {
  auto system = std::make_shared<HybridSystem>();
  const double stiffness[3] = {9.81, 4.0, 16.0}, damping[3] = {0.1, 0.3, 0.05};
  for (int j = 0; j < 3; ++j) {
    system->AddMode(
        "mode " + std::to_string(j + 1),
        std::make_shared<DampedPendulum>(DampedPendulumModel{stiffness[j], damping[j], 1.0}));
  }
  const Matrix Gamma = (Matrix(2, 2) << 1.0, 0.0, 0.0, 0.5).finished();
  for (int j = 0; j < 2; ++j) {
    Transition t;
    t.from_mode = j;
    t.to_mode = j + 1;
    t.jump = std::make_shared<AffineJump>(Gamma, Vector::Zero(2));
    system->AddTransition(t);
  }
  HybridProblem problem;
  problem.system = system;
  problem.initial_state = Eigen::Vector2d(0.2, 0.0);
  const auto cost =
      std::make_shared<QuadraticRunningCost>(0.1 * Matrix::Identity(2, 2), Vector::Zero(2),
                                             0.05 * Matrix::Identity(1, 1), Vector::Zero(1));
  for (int j = 0; j < 3; ++j) {
    Phase phase;
    phase.mode = j;
    phase.running_cost = cost;
    phase.steps = steps_per_phase;
    phase.duration = 1.0;
    problem.phases.push_back(phase);
  }
  for (int j = 0; j < 2; ++j) {
    Switch s;
    s.via_cost =
        std::make_shared<QuadraticPointCost>((Matrix(2, 2) << 200.0, 0.0, 0.0, 1.0).finished(),
                                             Eigen::Vector2d(j == 0 ? 1.5 : -1.0, 0.0));
    problem.switches.push_back(s);
  }
  problem.terminal_cost = std::make_shared<QuadraticPointCost>(200.0 * Matrix::Identity(2, 2),
                                                               Eigen::Vector2d(2.5, 0.0));
  return problem;
}

// The study's first guess, phase by phase from each phase's post-jump start state.
Controls BrachiationGuess(const HybridProblem& problem, const Integrator& integrator) {
  Controls guess(problem.phase_count());
  TrajectoryEvaluator evaluator(integrator, 1);
  Trajectory trajectory;
  std::string error;
  const ControlLaw law = [&](int j, int k, const Vector& x) -> Vector {
    if (k == 0) guess[j] = BrachiationGuessControls(problem.phases[j], j, x);
    return guess[j][k];
  };
  if (!evaluator.Rollout(problem, law, &trajectory, &error)) throw std::runtime_error(error);
  return guess;
}

struct Case {
  HybridProblem problem;
  Controls initial;  // empty: the nominal controls
  IlqrOptions options;
};

// Built on first use (so that a filtered run does not build every problem).
using CaseFactory = std::function<Case()>;

void BM_Solve(benchmark::State& state, const CaseFactory& factory,
              const std::string& integrator_name) {
  const Case c = factory();
  auto integrator = MakeIntegrator(integrator_name);
  IlqrOptions options = c.options;
  options.num_threads = static_cast<int>(state.range(0));
  long allocations_at_first = 0, allocations_at_last = 0;
  int records = 0;
  // The callback returns void in trees older than CallbackReturn; R() is void or kContinue, so
  // that this file still builds against them.
  using R = decltype(options.callback(std::declval<const IlqrIteration&>()));
  options.callback = [&](const IlqrIteration& it) -> R {
    const long now = g_allocations.load(std::memory_order_relaxed);
    if (it.iteration == 1) allocations_at_first = now;
    allocations_at_last = now;
    records = it.iteration;
    return R();
  };
  HybridIlqr solver(*integrator, options);
  const Controls* initial = c.initial.empty() ? nullptr : &c.initial;
  IlqrSummary summary;
  double J = 0.0;
  for (auto _ : state) {
    IlqrSolution solution;
    summary = solver.Solve(c.problem, initial, &solution);
    J = solution.cost();
    benchmark::DoNotOptimize(J);
  }
  const double iterations = static_cast<double>(summary.iterations.size());
  state.counters["iterations"] = iterations;
  // Inverted rates: seconds per (iteration * 1e-3) = ms per iteration, and us per step.
  state.counters["per_iteration_ms"] =
      benchmark::Counter(1e-3 * iterations, benchmark::Counter::kIsIterationInvariantRate |
                                                benchmark::Counter::kInvert);
  state.counters["per_step_us"] = benchmark::Counter(
      1e-6 * iterations * c.problem.total_steps(),
      benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
  state.counters["allocs_per_iteration"] =
      records > 1 ? static_cast<double>(allocations_at_last - allocations_at_first) / (records - 1)
                  : 0.0;
  state.counters["J"] = J;
  state.SetLabel(ToString(summary.termination));
}

void Register(const std::string& name, const CaseFactory& factory, const std::string& integrator,
              std::vector<int> threads = {1, 2}) {
  auto* b = benchmark::RegisterBenchmark(
      (name + "/" + integrator).c_str(),
      [factory, integrator](benchmark::State& s) { BM_Solve(s, factory, integrator); });
  for (int t : threads) b->Arg(t);
  b->ArgName("threads")->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime();
}

void RegisterAll() {
  for (int n : {100, 300, 1000, 10000}) {
    const CaseFactory table1 = [n] { return Case{Table1Problem(n), {}, {}}; };
    Register("table1/N" + std::to_string(n), table1, "euler");
    if (n <= 1000) Register("table1/N" + std::to_string(n), table1, "rk4");
  }
  for (int n : {100, 1000}) {
    const CaseFactory pendulum3 = [n] {
      Case c{Pendulum3Problem(n), {}, {}};
      c.options.max_iterations = 50;
      return c;
    };
    Register("pendulum3/N" + std::to_string(n), pendulum3, "euler");
    Register("pendulum3/N" + std::to_string(n), pendulum3, "rk4");
  }
  const CaseFactory brachiation = [] {
    Case c;
    c.problem = MakeBrachiationProblem();
    auto euler = MakeIntegrator("euler");
    c.initial = BrachiationGuess(c.problem, *euler);
    // The model's line-search and regularization settings; a fixed number of iterations and the
    // library's stopping tolerances (the study runs to its tolerance on each phase separately).
    c.options = BrachiationSolverSettings().ilqr;
    c.options.max_iterations = 15;
    c.options.function_tolerance = IlqrOptions().function_tolerance;
    c.options.expected_reduction_tolerance = IlqrOptions().expected_reduction_tolerance;
    return c;
  };
  Register("brachiation", brachiation, "euler");
}

const int kRegistered = (RegisterAll(), 0);

}  // namespace
}  // namespace multiphase
