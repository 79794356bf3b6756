// The cart-and-wall problem solved from C++ (the reference of cart_wall.py --time): for each
// integrator named on the command line, the fastest of `--repeat` solves, one JSON object a
// line: {"integrator", "solve", "seconds", "cost"}. --solve fixed: the iLQR at the problem's
// durations; timeopt (default): the switch times and the final time optimized too.
#include <chrono>
#include <cstdio>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "cart_wall.h"
#include "hybrid/ilqr.h"
#include "integrators/integrator_factory.h"
#include "temporal/temporal_optimizer.h"

int main(int argc, char** argv) {
  namespace mp = multiphase;
  int repeat = 1;
  std::string solve = "timeopt";
  std::vector<std::string> integrators;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--repeat") && i + 1 < argc) {
      repeat = std::stoi(argv[++i]);
    } else if (!std::strcmp(argv[i], "--solve") && i + 1 < argc) {
      solve = argv[++i];
    } else {
      integrators.push_back(argv[i]);
    }
  }
  if (integrators.empty()) integrators = {"euler", "rk4", "cvodes_bdf"};
  const mp::HybridProblem problem = MakeCartWallProblem();
  for (const std::string& name : integrators) {
    auto integrator = mp::MakeIntegrator(name);
    double best = std::numeric_limits<double>::infinity(), cost = 0.0;
    for (int r = 0; r < repeat; ++r) {
      // One thread, as a solve with a Python model runs: the comparison is of the models.
      mp::TemporalOptions options;
      options.inner.num_threads = 1;
      const auto start = std::chrono::steady_clock::now();
      if (solve == "fixed") {
        mp::HybridIlqr solver(*integrator, options.inner);
        mp::IlqrSolution solution;
        solver.Solve(problem, nullptr, &solution);
        cost = solution.cost();
      } else {
        mp::TemporalOptimizer optimizer(*integrator, options);
        mp::TemporalSolution solution;
        optimizer.Solve(problem, nullptr, &solution);
        cost = solution.solution.cost();
      }
      const std::chrono::duration<double> elapsed = std::chrono::steady_clock::now() - start;
      best = std::min(best, elapsed.count());
    }
    std::printf("{\"integrator\": \"%s\", \"solve\": \"%s\", \"seconds\": %.6f, \"cost\": %.17g}\n",
                name.c_str(), solve.c_str(), best, cost);
  }
  return 0;
}
