// Work-precision of the accurate path: on each problem's grid, the wall time of
// cvodes_bdf at the cheapest tolerance with |J* - J_ref| <= 1e-6 |J_ref| (of a few, timed once
// each; loose tolerances may cost iterations) against rk4's on the
// same grid, J_ref being J* with cvodes_bdf at rtol 1e-12 on that grid (the exact flow). Target:
// ratio <= 3. The problems and grids are the convergence study's tolerance grids (linear
// switching at fixed durations, brachiation individually at the paper's times, the hopper
// cycle), each solved from its first guess. The two integrators' solves alternate and each time
// is the minimum over the repetitions, so that the ratio is measured side by side on a shared
// machine. Counters: ratio, bdf_rtol, bdf_rel_error, rk4_rel_error, bdf_s, rk4_s.
//
// WorkPrecisionRadau5/<problem> (linear and hopper; the brachiation's from its first guess
// lands in different local optima on different integrators, so its comparison is the stiff
// study's, from a shared start): the first rk4 and the first radau5 of 1, 2, 4, 8 equal
// sub-steps with |J* - J_ref| <= 1e-6 |J_ref|, timed alternately. Target (the stiff-problems
// issue): radau5 at most 5x rk4 on these non-stiff problems. Counters: ratio, radau5_substeps,
// rk4_substeps, their errors and times.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <map>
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

// One thread: the ratios are the integrators', and a parallel linearization on a loaded 2-core
// machine adds waits that depend on the load (radau5 on the linear problem: 2.1 ms a solve on
// one thread, 4.5 ms on two alternating with rk4's solves).
IlqrOptions SerialOptions() {
  IlqrOptions o;
  o.num_threads = 1;
  return o;
}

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
    return SolveComplete(problem, integrator, SerialOptions());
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
    return SolveComplete(problem, integrator, SerialOptions());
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
    // The model's settings with the convergence study's stopping tests (studies/convergence.cc),
    // serial (SerialOptions).
    IlqrOptions o = BrachiationSolverSettings().ilqr;
    o.num_threads = 1;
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

// J* with cvodes_bdf at rtol 1e-12 (the exact flow on the grid), once per problem.
double Reference(const std::string& name, const Case& c, const HybridProblem& problem) {
  static std::map<std::string, double> references;
  const auto it = references.find(name);
  if (it != references.end()) return it->second;
  return references[name] = c.solve(problem, *Bdf(1e-12));
}

void BM_WorkPrecision(benchmark::State& state, const std::string& name,
                      const std::function<Case()>& make_case) {
  const Case c = make_case();
  const HybridProblem problem = c.make();
  const double J_ref = Reference(name, c, problem);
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

void BM_Radau5VsRk4(benchmark::State& state, const std::string& name,
                    const std::function<Case()>& make_case) {
  const Case c = make_case();
  const HybridProblem problem = c.make();
  const double J_ref = Reference(name, c, problem);
  const auto first_reaching = [&](const std::string& integrator, double* error) {
    for (int k : {1, 2, 4, 8}) {
      IntegratorOptions o;
      o.substeps = k;
      auto candidate = MakeIntegrator(integrator, o);
      *error = std::abs(c.solve(problem, *candidate) - J_ref) / std::abs(J_ref);
      if (*error <= 1e-6) return candidate;
    }
    return std::unique_ptr<Integrator>();
  };
  double radau_error = 0, rk4_error = 0;
  const auto radau = first_reaching("radau5", &radau_error);
  const auto rk4 = first_reaching("rk4", &rk4_error);
  if (!radau || !rk4) {
    state.SkipWithError(radau ? "rk4 missed 1e-6 with up to 8 substeps"
                              : "radau5 missed 1e-6 with up to 8 substeps");
    return;
  }
  double radau_s = 1e300, rk4_s = 1e300;
  for (auto _ : state) {
    // At least the case's repetitions, and up to 20 within a second: a solve of a few ms is
    // easily slowed several times over on a shared machine.
    const auto start = std::chrono::steady_clock::now();
    for (int r = 0; r < 20; ++r) {
      rk4_s = std::min(rk4_s, Seconds([&] { c.solve(problem, *rk4); }));
      radau_s = std::min(radau_s, Seconds([&] { c.solve(problem, *radau); }));
      const double elapsed =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      if (r + 1 >= c.repetitions && elapsed > 1.0) break;
    }
    state.SetIterationTime(radau_s);
  }
  state.counters["ratio"] = radau_s / rk4_s;
  state.counters["radau5_substeps"] = radau->substeps();
  state.counters["rk4_substeps"] = rk4->substeps();
  state.counters["radau5_rel_error"] = radau_error;
  state.counters["rk4_rel_error"] = rk4_error;
  state.counters["radau5_s"] = radau_s;
  state.counters["rk4_s"] = rk4_s;
}

void RegisterAll() {
  const std::vector<std::pair<std::string, std::function<Case()>>> cases = {
      {"linear", LinearCase}, {"brachiation", BrachiationCase}, {"hopper", HopperCase}};
  for (const auto& [name, make] : cases) {
    benchmark::RegisterBenchmark(("WorkPrecision/" + name).c_str(), BM_WorkPrecision, name, make)
        ->UseManualTime()
        ->Iterations(1)
        ->Unit(benchmark::kSecond);
  }
  for (const auto& [name, make] : cases) {
    if (name == "brachiation") continue;
    benchmark::RegisterBenchmark(("WorkPrecisionRadau5/" + name).c_str(), BM_Radau5VsRk4, name,
                                 make)
        ->UseManualTime()
        ->Iterations(1)
        ->Unit(benchmark::kSecond);
  }
}

const int kRegistered = (RegisterAll(), 0);

}  // namespace
}  // namespace multiphase
