// The hopper study's two time optimizations (studies/hopper.cc OptimizeCycles) alone, for
// measuring the outer loop's cost: the complete cycle from the fixed-duration solution, and the
// individual one (flight, then stance) from the individual fixed-duration solution. Prints each
// TemporalSummary, its counts, and the process CPU time each took.
//   hopper_timeopt_probe [integrator=cvodes_bdf] [cases=both|complete|ind] [terminal_scale=1]
//                        [inner_tolerance=1e-7] [verbose=0]
#include <cstdio>
#include <ctime>
#include <string>

#include "hybrid/individual.h"
#include "integrators/integrator_factory.h"
#include "models/hopper.h"
#include "temporal/temporal_optimizer.h"

using namespace multiphase;

namespace {
double Cpu() { return static_cast<double>(std::clock()) / CLOCKS_PER_SEC; }
void Print(const char* label, const TemporalSummary& s, double cpu) {
  std::printf("%s: %s\n  -> outer %zu, inner solves %d, iLQR iterations %d, cpu %.1f s\n", label,
              s.BriefReport().c_str(), s.iterations.empty() ? 0 : s.iterations.size() - 1,
              s.num_inner_solves, s.num_inner_iterations, cpu);
  std::fflush(stdout);
}
}  // namespace

int main(int argc, char** argv) {
  const std::string name = argc > 1 ? argv[1] : "cvodes_bdf";
  const std::string cases = argc > 2 ? argv[2] : "both";
  const double scale = argc > 3 ? std::stod(argv[3]) : 1.0;
  const HopperSolverSettings settings;  // the study's
  const double inner_tolerance = argc > 4 ? std::stod(argv[4]) : settings.ilqr.function_tolerance;
  const bool verbose = argc > 5 && std::stoi(argv[5]) != 0;
  const HopperParameters params;
  HopperTaskParameters task;
  task.Q_Tf *= scale;
  const HopperInitialCondition ic = ComputePassiveInitialCondition(params, task);
  const HybridProblem problem = MakeHopperProblem(params, task, ic);
  auto integrator = MakeIntegrator(name);
  IlqrOptions ilqr = settings.ilqr;
  ilqr.num_threads = 1;
  ilqr.function_tolerance = ilqr.expected_reduction_tolerance = inner_tolerance;
  TemporalOptions temporal;
  temporal.inner = ilqr;
  temporal.log_to_stderr = verbose;
  HybridIlqr solver(*integrator, ilqr);
  TemporalOptimizer optimizer(*integrator, temporal);
  const double start = Cpu();
  if (cases == "both" || cases == "complete") {
    IlqrSolution fixed;
    const IlqrSummary fs = solver.Solve(problem, nullptr, &fixed);
    std::printf("complete fixed: %s\n", fs.BriefReport().c_str());
    const Controls controls = fixed.trajectory.controls();
    TemporalSolution timed;
    const double t0 = Cpu();
    const TemporalSummary cs = optimizer.Solve(problem, &controls, &timed);
    Print("complete timeopt", cs, Cpu() - t0);
    std::printf("  T = %s\n", FormatVector(timed.problem.switch_times()).c_str());
  }
  if (cases == "both" || cases == "ind") {
    const IndividualSolution ind_fixed = SolveIndividually(problem, solver);
    const Controls controls = ind_fixed.combined.trajectory.controls();
    std::vector<TemporalSummary> summaries;
    const double t0 = Cpu();
    const IndividualSolution ind =
        SolveIndividuallyWithTimeOptimization(problem, optimizer, &summaries, &controls);
    for (size_t j = 0; j < summaries.size(); ++j)
      Print(j == 0 ? "ind flight" : "ind stance", summaries[j], 0.0);
    std::printf("ind timeopt cpu %.1f s, T = %s, J = %.10g\n", Cpu() - t0,
                FormatVector(ind.problem.switch_times()).c_str(), ind.cost());
  }
  if (cases == "floor") {  // the error of dJ*/dtau on the flight subproblem, as for the floor test
    const IndividualSolution ind_fixed = SolveIndividually(problem, solver);
    HybridProblem flight = PhaseSubproblem(problem, 0, problem.initial_state);
    for (const double tau : {0.46, 0.6}) {
      flight.set_durations(Vector::Constant(1, tau));
      double g[2], J[2];
      for (int exact = 0; exact < 2; ++exact) {
        IntegratorOptions io;
        if (exact) io.rtol = 1e-12, io.atol = 1e-14;
        auto integ = MakeIntegrator(name, io);
        TemporalOptions t = temporal;
        if (exact) {
          t.inner.function_tolerance = 0;
          t.inner.expected_reduction_tolerance = 1e-18;
          t.inner.gradient_tolerance = 0;
          t.inner.max_iterations = 500;
        }
        TemporalOptimizer opt(*integ, t);
        TemporalSolution at;
        IlqrSummary s;
        const Controls warm{ind_fixed.phases[0].trajectory.controls()[0]};
        opt.Evaluate(flight, flight.durations(), &warm, &at, &s);
        if (!exact) {  // as the outer loop asks at its end: a tenth of 1e-6 (1 + |J|)
          const Controls w2 = at.solution.trajectory.controls();
          opt.Evaluate(flight, flight.durations(), &w2, &at, &s, 1e-7);
        }
        g[exact] = at.gradient.duration[0];
        J[exact] = at.solution.cost();
        std::printf("tau %.3f %s: J %.10g dJ/dtau %.6e (%s)\n", tau, exact ? "exact" : "rtol ",
                    J[exact], g[exact], s.BriefReport().c_str());
      }
      std::printf("tau %.3f: gradient error %.3e relative to 1+|J|\n", tau,
                  std::abs(g[0] - g[1]) / (1 + std::abs(J[1])));
      std::fflush(stdout);
    }
  }
  std::printf("total cpu %.1f s\n", Cpu() - start);
  return 0;
}
