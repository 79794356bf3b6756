// What every outer method of TemporalOptimizer::Solve works on (counts, the warm start, the
// evaluations it caches, the records and the callback), and the methods that run on it:
// L-BFGS with its Newton endgame (lbfgs_newton.cc) and the paper's gradient descent
// (temporal_optimizer.cc). Internal to temporal/, not part of the API.
#ifndef MULTIPHASE_TEMPORAL_OUTER_STATE_H_
#define MULTIPHASE_TEMPORAL_OUTER_STATE_H_

#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>
#include <string>
#include <utility>
#include <vector>

#include "integrators/validation.h"
#include "temporal/durations.h"
#include "temporal/temporal_optimizer.h"

namespace multiphase {
namespace internal {

using Clock = std::chrono::steady_clock;
inline double Seconds(Clock::time_point since) {
  return std::chrono::duration<double>(Clock::now() - since).count();
}

// What every outer method keeps track of: counts, the best point, and the records.
struct OuterState {
  TemporalOptimizer* optimizer = nullptr;
  const HybridProblem* problem = nullptr;
  const DurationParametrization* parametrization = nullptr;
  TemporalSummary* summary = nullptr;
  const TemporalOptions* options = nullptr;
  Clock::time_point start;
  double gradient_tolerance = 0.0;  // TemporalOptions::gradient_tolerance
  TemporalSolution current;         // the warm start: the last accepted iterate
  bool have_current = false;
  int solves_since_record = 0, iterations_since_record = 0;
  // What the iteration callback asked for: once it asks to stop, every method returns at
  // its next check (after the record it was called with) and the callback is not called again.
  CallbackStop user_stop;
  bool StoppedByUser() const { return user_stop.requested(); }

  // max |projected dJ/dtau| (see DurationParametrization::ProjectedGradient).
  double Stationarity(const TemporalSolution& at) const {
    return parametrization->ProjectedGradient(at.problem.durations(), at.gradient.duration)
        .cwiseAbs()
        .maxCoeff();
  }
  // TemporalOptimizer::GradientFloor(): 0 on a fixed-step integrator.
  double gradient_floor = 0.0;

  // Converged: the projected gradient below gradient_tolerance (1 + |J|), or, on an adaptive
  // integrator whose gradient error floor is above that, below the floor: the gradient is then
  // zero to the accuracy the integrator gives it. Returns why, or "" if not converged.
  std::string Convergence(const TemporalSolution& at) const {
    // An inner solve stopped by a numerical failure holds controls short of optimal: its J and
    // gradient are not J*(tau)'s, so no test passes there (the solve ends NO_CONVERGENCE).
    if (at.inner_summary.failed_after_progress) return "";
    const double scale = 1.0 + std::abs(at.solution.cost());
    const double g = Stationarity(at);
    if (g <= gradient_tolerance * scale) return "gradient tolerance reached";
    if (gradient_floor > gradient_tolerance && g <= gradient_floor * scale) {
      return "converged to the integrator's accuracy: |dJ/dtau| = " + FormatNumber(g) +
             " <= " + FormatNumber(gradient_floor * scale) + ", the error floor of dJ*/dtau (" +
             FormatNumber(TemporalOptimizer::kGradientErrorPerRelativeAccuracy) +
             " x the integrator's relative accuracy, times 1 + |J|)";
    }
    return "";
  }
  bool Converged(const TemporalSolution& at) const { return !Convergence(at).empty(); }

  // The accuracy of dJ*/dtau the outer loop needs now: a tenth of what decides its next move,
  // the larger of the tolerance and a tenth of the current gradient (tight only near the end),
  // but never below the integrator's error floor: a more accurate inner solve cannot make the
  // gradient more accurate than that.
  double GradientAccuracy() const {
    if (!have_current || current.problem.phase_count() == 0) return 0.0;
    const double scale = 1.0 + std::abs(current.solution.cost());
    const double needed = 0.1 * std::max(gradient_tolerance * scale, 0.1 * Stationarity(current));
    return std::max(needed, gradient_floor * scale);
  }

  // The last evaluations, for the points the outer loop asks for again (a Newton endgame
  // after an L-BFGS restart that made no progress recomputes its Hessian at the same point):
  // an inner solve on an adaptive integrator costs seconds.
  struct CachedEvaluation {
    Vector tau;
    double accuracy = 0.0;  // the gradient accuracy it was solved for (0: options().inner)
    TemporalSolution at;
  };
  static constexpr size_t kCachedEvaluations = 8;
  std::deque<CachedEvaluation> cache;

  // Evaluates J* and its gradient at tau, warm-started from the latest solution, or takes an
  // earlier evaluation at exactly this tau solved at least as accurately.
  bool Evaluate(const Vector& tau, TemporalSolution* at) {
    const double accuracy = GradientAccuracy();
    for (const CachedEvaluation& cached : cache) {
      const bool as_accurate = accuracy == 0.0
                                   ? cached.accuracy == 0.0
                                   : cached.accuracy > 0.0 && cached.accuracy <= accuracy;
      if (as_accurate && cached.tau == tau) {
        *at = cached.at;
        ++summary->num_cached_evaluations;
        return true;
      }
    }
    IlqrSummary inner;
    const Controls warm = have_current ? current.solution.trajectory.controls() : Controls();
    const bool ok =
        optimizer->Evaluate(*problem, tau, have_current ? &warm : nullptr, at, &inner, accuracy);
    ++summary->num_inner_solves;
    ++solves_since_record;
    summary->num_inner_iterations += static_cast<int>(inner.iterations.size());
    iterations_since_record += static_cast<int>(inner.iterations.size());
    if (!ok) {
      ++summary->num_failed_inner_solves;
      summary->last_inner_failure = inner.BriefReport();
      return false;
    }
    if (cache.size() == kCachedEvaluations) cache.pop_front();
    cache.push_back({tau, accuracy, *at});
    return true;
  }

  void Record(const TemporalSolution& at) {
    TemporalIteration it;
    it.iteration = static_cast<int>(summary->iterations.size());
    it.durations = at.problem.durations();
    it.cost = at.solution.cost();
    it.gradient_norm = Stationarity(at);
    it.inner_solves = solves_since_record;
    it.inner_iterations = iterations_since_record;
    it.time = Seconds(start);
    solves_since_record = iterations_since_record = 0;
    if (options->log_to_stderr) {
      std::string tau;
      for (int j = 0; j < it.durations.size(); ++j)
        tau += (j ? ", " : "") + FormatNumber(it.durations[j]);
      std::vector<char> line(128 + tau.size());
      std::snprintf(line.data(), line.size(),
                    "  time-opt %3d  J %.10g  |dJ/dtau| %.3e  tau (%s)  inner %d/%d  %.1fs",
                    it.iteration, it.cost, it.gradient_norm, tau.c_str(), it.inner_solves,
                    it.inner_iterations, it.time);
      WriteLogLine(options->log_sink, line.data());
    }
    summary->iterations.push_back(std::move(it));
    user_stop.Call(options->callback, summary->iterations.back());
  }
  // The message of a solve the callback stopped.
  std::string UserStopMessage() const {
    return user_stop.Message("outer iteration", summary->iterations.back().iteration);
  }
  int outer_iterations() const { return static_cast<int>(summary->iterations.size()) - 1; }
};

// L-BFGS (Ceres) with a Newton endgame, from state->current; writes the summary's termination
// and message and the last iterate (lbfgs_newton.cc).
void SolveLbfgs(const TemporalOptions& options, OuterState* state, TemporalSolution* solution);

}  // namespace internal
}  // namespace multiphase

#endif  // MULTIPHASE_TEMPORAL_OUTER_STATE_H_
