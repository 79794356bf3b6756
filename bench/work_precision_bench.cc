// Work-precision of the accurate path: on each problem's grid, the wall time of
// cvodes_bdf at the cheapest tolerance with |J* - J_ref| <= 1e-6 |J_ref| (of a few, timed once
// each; loose tolerances may cost iterations) against rk4's on the
// same grid, J_ref being J* with cvodes_bdf at rtol 1e-12 on that grid (the exact flow). Target:
// ratio <= 3. The problems and grids are the convergence study's tolerance grids (linear
// switching at fixed durations, brachiation individually at the paper's times, the hopper
// cycle), each solved from its first guess. The two integrators' solves alternate and each time
// is the minimum over the repetitions, so that the ratio is measured side by side on a shared
// machine. Counters: ratio, bdf_rtol, bdf_rel_error, rk4_rel_error, bdf_s, rk4_s.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <string>

#include "core/validation.h"
#include "hybrid/ilqr.h"
#include "hybrid/individual.h"
#include "integrators/integrator_factory.h"
#include "models/brachiation.h"
#include "models/hopper.h"
#include "models/linear_switching.h"

namespace multiphase {
namespace {

struct Case {
  std::function<HybridProblem()> make;
  // Solves the problem with the integrator; returns J*.
  std::function<double(const HybridProblem&, const Integrator&)> solve;
  std::vector<double> tolerances;  // loose to tight, atol = rtol / 100 as in the study
  int repetitions;
};

int g_iterations = 0;  // iLQR iterations of the last solve

double SolveComplete(const HybridProblem& problem, const Integrator& integrator,
                     const IlqrOptions& options) {
  HybridIlqr solver(integrator, options);
  IlqrSolution solution;
  const IlqrSummary summary = solver.Solve(problem, nullptr, &solution);
  if (!summary.IsSolutionUsable())
    throw std::runtime_error(integrator.name() + ": " + summary.BriefReport());
  g_iterations = static_cast<int>(summary.iterations.size());
  return solution.cost();
}

Case LinearCase() {
  Case c;
  c.make = [] {
    LinearSwitchingParameters p;
    p.step = 0.01;
    return MakeLinearSwitchingProblem(p);
  };
  c.solve = [](const HybridProblem& problem, const Integrator& integrator) {
    return SolveComplete(problem, integrator, IlqrOptions{});
  };
  c.tolerances = {1e-7, 1e-8, 1e-9, 1e-10};
  c.repetitions = 3;
  return c;
}

Case HopperCase() {
  Case c;
  c.make = [] {
    const HopperParameters hp;
    HopperTaskParameters task;
    const HopperInitialCondition ic = ComputePassiveInitialCondition(hp, task);
    task.dt = 0.002;
    return MakeHopperProblem(hp, task, ic);
  };
  c.solve = [](const HybridProblem& problem, const Integrator& integrator) {
    return SolveComplete(problem, integrator, IlqrOptions{});
  };
  c.tolerances = {1e-9, 1e-10, 1e-11};
  c.repetitions = 3;
  return c;
}

Case BrachiationCase() {
  Case c;
  c.make = [] {
    BrachiationTaskParameters task;
    task.step = 0.01;
    return MakeBrachiationProblem(BrachiationParameters{}, task);
  };
  c.solve = [](const HybridProblem& problem, const Integrator& integrator) {
    // The model's settings with the convergence study's stopping tests (studies/convergence.cc).
    IlqrOptions o = BrachiationSolverSettings().ilqr;
    o.function_tolerance = 1e-9;
    o.expected_reduction_tolerance = IlqrOptions().expected_reduction_tolerance;
    // The reference at rtol 1e-12 needs more than the default 200 iterations on a phase (554
    // in all): stopped there, it was 2.1e-6 |J| off, twice the target.
    o.max_iterations = 1000;
    HybridIlqr solver(integrator, o);
    int phase = 0;
    g_iterations = 0;
    const IndividualSolution ind =
        SolveIndividually(problem, integrator, [&](HybridProblem* sub, IlqrSolution* out) {
          const Controls guess = {
              BrachiationGuessControls(sub->phases[0], phase++, sub->initial_state)};
          const IlqrSummary summary = solver.Solve(*sub, &guess, out);
          g_iterations += static_cast<int>(summary.iterations.size());
          return summary;
        });
    if (!ind.IsSolutionUsable())
      throw std::runtime_error(integrator.name() + ": individual optimization failed");
    return ind.cost();
  };
  c.tolerances = {1e-7, 1e-8, 1e-9};
  c.repetitions = 1;  // a solve takes seconds
  return c;
}

double Seconds(const std::function<void()>& f) {
  const auto start = std::chrono::steady_clock::now();
  f();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

std::unique_ptr<Integrator> Bdf(double rtol) {
  IntegratorOptions o;
  o.rtol = rtol;
  o.atol = rtol * 1e-2;
  return MakeIntegrator("cvodes_bdf", o);
}

void BM_WorkPrecision(benchmark::State& state, const std::function<Case()>& make_case) {
  const Case c = make_case();
  const HybridProblem problem = c.make();
  const double J_ref = c.solve(problem, *Bdf(1e-12));
  const double bound = 1e-6 * std::abs(J_ref);
  auto rk4 = MakeIntegrator("rk4");
  double rk4_J = 0, bdf_J = 0, rtol = 0;
  std::unique_ptr<Integrator> bdf;
  double fastest = 1e300, closest = 1e300;
  for (double tol : c.tolerances) {  // the cheapest tolerance that meets the bound
    auto candidate = Bdf(tol);
    double J = 0;
    const double seconds = Seconds([&] { J = c.solve(problem, *candidate); });
    closest = std::min(closest, std::abs(J - J_ref) / std::abs(J_ref));
    if (std::abs(J - J_ref) <= bound && seconds < fastest) {
      fastest = seconds;
      bdf = std::move(candidate);
      rtol = tol;
      bdf_J = J;
    }
  }
  if (!bdf) {
    const std::string message =
        "cvodes_bdf missed 1e-6 |J_ref| at every tolerance (closest: " + FormatNumber(closest) +
        " relative)";
    state.SkipWithError(message.c_str());
    return;
  }
  for (auto _ : state) {
    double rk4_s = 1e300, bdf_s = 1e300;
    for (int r = 0; r < c.repetitions; ++r) {
      rk4_s = std::min(rk4_s, Seconds([&] { rk4_J = c.solve(problem, *rk4); }));
      state.counters["rk4_iterations"] = g_iterations;
      bdf_s = std::min(bdf_s, Seconds([&] { bdf_J = c.solve(problem, *bdf); }));
      state.counters["bdf_iterations"] = g_iterations;
    }
    state.SetIterationTime(bdf_s);
    state.counters["bdf_s"] = bdf_s;
    state.counters["rk4_s"] = rk4_s;
    state.counters["ratio"] = bdf_s / rk4_s;
  }
  state.counters["bdf_rtol"] = rtol;
  state.counters["bdf_rel_error"] = std::abs(bdf_J - J_ref) / std::abs(J_ref);
  state.counters["rk4_rel_error"] = std::abs(rk4_J - J_ref) / std::abs(J_ref);
}

void RegisterAll() {
  const std::vector<std::pair<std::string, std::function<Case()>>> cases = {
      {"linear", LinearCase}, {"brachiation", BrachiationCase}, {"hopper", HopperCase}};
  for (const auto& [name, make] : cases) {
    benchmark::RegisterBenchmark(("WorkPrecision/" + name).c_str(), BM_WorkPrecision, make)
        ->UseManualTime()
        ->Iterations(1)
        ->Unit(benchmark::kSecond);
  }
}

const int kRegistered = (RegisterAll(), 0);

}  // namespace
}  // namespace multiphase
