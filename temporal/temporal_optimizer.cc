#include "temporal/temporal_optimizer.h"

#include <ceres/gradient_problem.h>
#include <ceres/gradient_problem_solver.h>
#include <ceres/iteration_callback.h>

#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>
#include <functional>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

#include "integrators/validation.h"

namespace multiphase {
namespace {

using Clock = std::chrono::steady_clock;
double Seconds(Clock::time_point since) {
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
  // What the iteration callback returned last: once it asks to stop, every method returns at
  // its next check (after the record it was called with) and the callback is not called again.
  CallbackReturn user_stop = CallbackReturn::kContinue;
  bool StoppedByUser() const { return user_stop != CallbackReturn::kContinue; }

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
    if (options->callback && !StoppedByUser()) {
      user_stop = options->callback(summary->iterations.back());
    }
  }
  // The message of a solve the callback stopped.
  std::string UserStopMessage() const {
    return std::string("the iteration callback returned ") + ToString(user_stop) +
           " at outer iteration " + std::to_string(summary->iterations.back().iteration);
  }
  int outer_iterations() const { return static_cast<int>(summary->iterations.size()) - 1; }
};

// The Hessian of J*(tau) by central differences of the exact gradient, each gradient from an
// inner solve warm-started at `at`. Its asymmetry estimates its error (the exact Hessian is
// symmetric). Returns false if an inner solve failed.
struct GradientHessian {
  Matrix hessian;      // symmetrized
  double error = 0.0;  // max |H - H'| of the raw differences
};
bool HessianByGradientDifferences(
    const TemporalSolution& at, double relative_step,
    const std::function<bool(const Vector&, TemporalSolution*)>& evaluate, GradientHessian* out,
    std::string* failed_at) {
  const Vector tau = at.problem.durations();
  const int n = static_cast<int>(tau.size());
  Matrix raw(n, n);
  for (int j = 0; j < n; ++j) {
    const double delta = relative_step * tau[j];
    Vector gradients[2];
    for (int side = 0; side < 2; ++side) {
      Vector shifted = tau;
      shifted[j] += side == 0 ? delta : -delta;
      TemporalSolution probe;
      if (!evaluate(shifted, &probe)) {
        *failed_at = FormatVector(shifted);
        return false;
      }
      gradients[side] = probe.gradient.duration;
    }
    raw.col(j) = (gradients[0] - gradients[1]) / (2.0 * delta);
  }
  out->hessian = 0.5 * (raw + raw.transpose());
  out->error = (raw - raw.transpose()).cwiseAbs().maxCoeff();
  return true;
}

// An orthonormal basis of the feasible directions: all of R^n for a free final time, the
// plane sum(dtau) = 0 for a fixed one.
Matrix FeasibleBasis(int n, FinalTime final_time) {
  if (final_time == FinalTime::kFree || n == 1) return Matrix::Identity(n, n);
  const Eigen::HouseholderQR<Matrix> qr(Matrix::Ones(n, 1));
  const Matrix Q = qr.householderQ() * Matrix::Identity(n, n);
  return Q.rightCols(n - 1);
}

// The Hessian's eigenvalues on the feasible directions and what their signs say, given the
// Hessian's error: an eigenvalue within the error of zero is not known to be either sign.
struct CurvatureShape {
  Vector eigenvalues;   // ascending
  Matrix eigenvectors;  // in the feasible basis
  double threshold = 0.0;
  int shape = 0;  // 0 positive definite, 1 has a flat direction, 2 indefinite
};
CurvatureShape ShapeOf(const Matrix& reduced_hessian, double error) {
  Eigen::SelfAdjointEigenSolver<Matrix> eigen(reduced_hessian);
  CurvatureShape c;
  c.eigenvalues = eigen.eigenvalues();
  c.eigenvectors = eigen.eigenvectors();
  const double largest = c.eigenvalues.cwiseAbs().maxCoeff();
  c.threshold = std::max(error, 1e-10 * largest);
  const double smallest = c.eigenvalues.minCoeff();
  c.shape = smallest > c.threshold ? 0 : (smallest < -c.threshold ? 2 : 1);
  return c;
}

// Why Ceres stopped, in words that say what happened.
std::string CeresStopReason(const ceres::GradientProblemSolver::Summary& s) {
  if (s.message.find("Parameter tolerance") != std::string::npos) {
    return "the L-BFGS line search found no acceptable step (Ceres: " + s.message + ")";
  }
  return "Ceres L-BFGS: " + s.message;
}

class DurationCost : public ceres::FirstOrderFunction {
 public:
  // Ceres's variables are z / scale (see TemporalOptions::initial_step_limit).
  DurationCost(OuterState* state, std::vector<TemporalSolution>* evaluations, double scale)
      : state_(state), evaluations_(evaluations), scale_(scale) {}

  bool Evaluate(const double* parameters, double* cost, double* gradient) const override {
    const DurationParametrization& p = *state_->parametrization;
    const Vector z = scale_ * Eigen::Map<const Vector>(parameters, NumParameters());
    const Vector tau = p.Durations(z);
    TemporalSolution at;
    if (!state_->Evaluate(tau, &at)) return false;
    *cost = at.solution.cost();
    if (gradient != nullptr) {
      Eigen::Map<Vector>(gradient, NumParameters()) =
          scale_ * p.Jacobian(z).transpose() * at.gradient.duration;
    }
    evaluations_->push_back(std::move(at));
    if (evaluations_->size() > 16) evaluations_->erase(evaluations_->begin());
    return true;
  }
  int NumParameters() const override { return state_->parametrization->parameter_count(); }

 private:
  OuterState* state_;
  std::vector<TemporalSolution>* evaluations_;
  const double scale_;
};

// Records each accepted L-BFGS iterate and stops on the projected gradient test.
class LbfgsMonitor : public ceres::IterationCallback {
 public:
  LbfgsMonitor(OuterState* state, const std::vector<TemporalSolution>* evaluations,
               const TemporalOptions& options, bool record_start)
      : state_(state), evaluations_(evaluations), options_(options), record_start_(record_start) {}

  ceres::CallbackReturnType operator()(const ceres::IterationSummary& s) override {
    if (s.iteration == 0 && !record_start_) return ceres::SOLVER_CONTINUE;  // a restart
    const TemporalSolution* at = nullptr;
    for (auto it = evaluations_->rbegin(); it != evaluations_->rend(); ++it) {
      if (it->solution.cost() == s.cost) {
        at = &*it;
        break;
      }
    }
    if (at == nullptr) return ceres::SOLVER_CONTINUE;
    state_->Record(*at);
    if (s.iteration > 0) ++accepted_steps;
    // On an adaptive integrator, an accepted step that lowers J by less than J* is known has
    // told L-BFGS nothing it can trust: its curvature pairs are noise from here on, and its line
    // searches crawl. The Newton endgame, with the Hessian from gradient differences, decides.
    const double decrease = state_->current.solution.cost() - at->solution.cost();
    const double noise = state_->optimizer->CostAccuracy() * (1.0 + std::abs(at->solution.cost()));
    const bool below_noise = state_->gradient_floor > 0 && s.iteration > 0 && decrease < noise;
    // Line-search trials warm-start from the last accepted iterate, not from whichever trial
    // ran last: on a non-convex inner problem that would make J*(tau) depend on the order of
    // evaluation.
    state_->current = *at;
    state_->have_current = true;
    if (state_->StoppedByUser())
      return ceres::SOLVER_TERMINATE_SUCCESSFULLY;  // SolveLbfgs names it
    if (state_->Converged(*at)) return ceres::SOLVER_TERMINATE_SUCCESSFULLY;
    if (below_noise) {
      stalled = "L-BFGS lowered J by " + FormatNumber(decrease) + ", less than J* is known (" +
                FormatNumber(noise) + ")";
      return ceres::SOLVER_TERMINATE_SUCCESSFULLY;
    }
    // A duration on a bound that its gradient pulls away from: its parametrization has
    // saturated (dtau/dz = 0 in floating point), so L-BFGS can no longer move it back.
    const DurationParametrization& p = *state_->parametrization;
    const Vector tau = at->problem.durations();
    for (int j = 0; j < tau.size(); ++j) {
      const double near = DurationParametrization::kOnBoundTolerance * (1.0 + std::abs(tau[j]));
      const bool on_bound = tau[j] <= p.lower()[j] + near || tau[j] >= p.upper()[j] - near;
      if (on_bound && !p.IsActive(j, tau, at->gradient.duration)) {
        saturated = "L-BFGS left phase " + std::to_string(j) + "'s duration on its bound " +
                    FormatNumber(tau[j]) + ", where its parametrization cannot move it back";
        return ceres::SOLVER_TERMINATE_SUCCESSFULLY;
      }
    }
    return ceres::SOLVER_CONTINUE;
  }

  int accepted_steps = 0;
  // Why the monitor stopped L-BFGS short of convergence, if it did.
  std::string saturated, stalled;

 private:
  OuterState* state_;
  const std::vector<TemporalSolution>* evaluations_;
  const TemporalOptions& options_;
  const bool record_start_;
};

// One L-BFGS run from state->current (or the problem's durations), with fresh memory.
ceres::GradientProblemSolver::Summary RunLbfgs(const TemporalOptions& options, OuterState* state,
                                               bool first_run, int max_iterations,
                                               int* accepted_steps) {
  std::vector<TemporalSolution> evaluations;
  const double scale = options.initial_step_limit;
  ceres::GradientProblem gradient_problem(new DurationCost(state, &evaluations, scale));
  LbfgsMonitor monitor(state, &evaluations, options, first_run);
  ceres::GradientProblemSolver::Options ceres_options;
  ceres_options.line_search_direction_type = ceres::LBFGS;
  ceres_options.max_num_iterations = max_iterations;
  ceres_options.function_tolerance = options.function_tolerance;
  ceres_options.gradient_tolerance = 0.0;  // the monitor applies the projected, relative test
  ceres_options.parameter_tolerance = 1e-14;
  // z is a log-duration: Ceres's default expansion (10) lets one line search try e^10 times a
  // duration, which costs an adaptive integrator dearly for nothing; 3 still grows fast.
  ceres_options.max_line_search_step_expansion = 3.0;
  ceres_options.logging_type = ceres::SILENT;
  ceres_options.callbacks.push_back(&monitor);
  const Vector start = first_run ? state->problem->durations() : state->current.problem.durations();
  Vector z = state->parametrization->Parameters(start) / scale;
  ceres::GradientProblemSolver::Summary ceres_summary;
  ceres::Solve(ceres_options, gradient_problem, z.data(), &ceres_summary);
  *accepted_steps = monitor.accepted_steps;
  if (!monitor.saturated.empty()) ceres_summary.message = monitor.saturated;
  if (!monitor.stalled.empty()) ceres_summary.message = monitor.stalled;
  return ceres_summary;
}

enum class NewtonResult { kConverged, kImproved, kFailed };

// One step of Newton's method on J*(tau) from state->current, with the Hessian by gradient
// differences (2 inner solves per duration): the eigenvalues of the Hessian on the feasible
// directions are replaced by their absolute values, floored at its error (a descent direction
// even where J* is not convex), the step is kept inside the bounds (at most 90% of the way to
// each), and halved until J decreases (Armijo), or, within J*'s noise, until the gradient
// does. Converged when the Hessian is positive definite beyond its error and the step's
// predicted decrease is below the noise of J*: J* is then at its minimum to the accuracy
// the integrator and the inner solve give it.
NewtonResult NewtonIteration(const TemporalOptions& options, OuterState* state,
                             std::string* message) {
  const TemporalSolution at = state->current;
  const Vector tau = at.problem.durations();
  const Vector gradient = at.gradient.duration;
  const double J = at.solution.cost();
  const int n = static_cast<int>(tau.size());
  // Differences of 1e-3 tau keep the truncation error small on fixed-step integrators; with
  // an adaptive one, the gradient's noise divided by the difference dominates, so 1e-2.
  const double relative_step = state->optimizer->CostAccuracy() > 1e-13 ? 1e-2 : 1e-3;
  GradientHessian H;
  std::string failed_at;
  if (!HessianByGradientDifferences(
          at, relative_step,
          [state](const Vector& t, TemporalSolution* s) { return state->Evaluate(t, s); }, &H,
          &failed_at)) {
    *message = "Newton step: the inner solve for the Hessian failed at tau = " + failed_at;
    return NewtonResult::kFailed;
  }
  // Durations held on their bounds stay there; the step is taken in the others.
  Matrix Z = FeasibleBasis(n, options.final_time);
  std::vector<int> free;
  for (int j = 0; j < n; ++j)
    if (!state->parametrization->IsActive(j, tau, gradient)) free.push_back(j);
  if (static_cast<int>(free.size()) < n) {
    Matrix selected = Matrix::Zero(n, static_cast<Eigen::Index>(free.size()));
    for (size_t i = 0; i < free.size(); ++i) selected(free[i], static_cast<Eigen::Index>(i)) = 1.0;
    Z = selected;
  }
  if (Z.cols() == 0) {
    *message = "Newton step: every duration is held on a bound";
    return NewtonResult::kFailed;
  }
  const CurvatureShape c = ShapeOf(Z.transpose() * H.hessian * Z, H.error);
  const Vector g_reduced = c.eigenvectors.transpose() * (Z.transpose() * gradient);
  const Vector modified = c.eigenvalues.cwiseAbs().cwiseMax(std::max(c.threshold, 1e-300));
  const Vector step = -Z * (c.eigenvectors * g_reduced.cwiseQuotient(modified));
  const double predicted = 0.5 * g_reduced.dot(g_reduced.cwiseQuotient(modified));
  // After the Hessian's solves, which asked for the accuracy the endgame needs.
  const double accuracy = state->optimizer->CostAccuracy();
  const double noise = accuracy * (1.0 + std::abs(J));
  if (c.shape == 0 && predicted <= noise) {
    *message = "stationary to the accuracy of J*: the Newton step would lower J by " +
               FormatNumber(predicted) + " <= " + FormatNumber(noise) + " (relative accuracy " +
               FormatNumber(accuracy) + " of the integrator and the inner solve)";
    return NewtonResult::kConverged;
  }
  // Projected onto the feasible durations, a little inside the bounds (L-BFGS's parametrization
  // cannot start on one): a duration that reaches its bound stops there, and the next
  // iteration holds it if the gradient keeps pushing.
  const DurationParametrization& p = *state->parametrization;
  const Vector margin = 1e-9 * (Vector::Ones(n) + tau.cwiseAbs());
  const Vector inner_upper = (p.upper().array() == std::numeric_limits<double>::infinity())
                                 .select(p.upper(), p.upper() - margin);
  const double total = tau.sum();
  const double stationarity = state->Stationarity(at);
  double alpha = 1.0;
  for (int trial = 0; trial < 8; ++trial, alpha *= 0.5) {
    const Vector target = ProjectOntoFeasibleDurations(options.final_time, p.lower() + margin,
                                                       inner_upper, total, tau + alpha * step);
    const Vector moved = target - tau;
    if (moved.cwiseAbs().maxCoeff() <= 1e-12 * tau.cwiseAbs().maxCoeff()) break;  // blocked
    TemporalSolution candidate;
    if (!state->Evaluate(target, &candidate)) continue;
    const double J_new = candidate.solution.cost();
    const bool armijo = J_new < J && J_new <= J + 1e-4 * gradient.dot(moved);
    const bool within_noise =
        J_new <= J + noise && state->Stationarity(candidate) < 0.5 * stationarity;
    if (armijo || within_noise) {
      state->current = std::move(candidate);
      state->Record(state->current);
      ++state->summary->num_newton_steps;
      return NewtonResult::kImproved;
    }
  }
  *message = "Newton step: no decrease along the Newton direction (predicted decrease " +
             FormatNumber(predicted) + ", Hessian eigenvalues " + FormatVector(c.eigenvalues) + ")";
  return NewtonResult::kFailed;
}

// L-BFGS (Ceres) with a Newton endgame. Ceres stops without convergence when its line search
// finds no acceptable step (a noisy J*, a poor L-BFGS model), at a vanishing step or change
// in J. Then Newton steps on the exact gradient take over while they improve (in tau, so a
// duration whose logistic parametrization saturated on a bound can still move back); when
// they stop improving, L-BFGS restarts with fresh memory from the last iterate. The solve ends
// when the projected gradient test holds, when Newton finds J* at its minimum to its accuracy,
// when the iteration budget is spent, or when neither method can make progress since the last
// restart (then with both reasons).
void SolveLbfgs(const TemporalOptions& options, OuterState* state, TemporalSolution* solution) {
  TemporalSummary& summary = *state->summary;
  std::string lbfgs_stop;
  for (bool first_run = true;; first_run = false) {
    const int remaining = options.max_iterations - std::max(state->outer_iterations(), 0);
    if (remaining <= 0) {
      summary.termination = TemporalTermination::kNoConvergence;
      summary.message = "max_iterations reached";
      break;
    }
    int accepted = 0;
    const auto ceres_summary = RunLbfgs(options, state, first_run, remaining, &accepted);
    if (summary.iterations.empty()) {
      summary.termination = TemporalTermination::kFailure;
      summary.message = "Ceres: " + ceres_summary.message + " (no successful inner solve";
      summary.message +=
          summary.last_inner_failure.empty() ? ")" : "; last: " + summary.last_inner_failure + ")";
      return;
    }
    if (!first_run) ++summary.num_restarts;
    if (state->StoppedByUser()) break;
    if (std::string why = state->Convergence(state->current); !why.empty()) {
      summary.termination = TemporalTermination::kConvergence;
      summary.message = std::move(why);
      break;
    }
    lbfgs_stop = CeresStopReason(ceres_summary);
    if (state->outer_iterations() >= options.max_iterations) continue;  // reported above
    // The endgame: Newton steps while they improve.
    std::string newton_stop;
    NewtonResult result;
    int newton_steps = 0;
    do {
      result = NewtonIteration(options, state, &newton_stop);
      if (result == NewtonResult::kImproved) ++newton_steps;
    } while (result == NewtonResult::kImproved && !state->Converged(state->current) &&
             !state->StoppedByUser() && state->outer_iterations() < options.max_iterations);
    if (state->StoppedByUser()) break;
    if (const std::string why = state->Convergence(state->current); !why.empty()) {
      summary.termination = TemporalTermination::kConvergence;
      summary.message = why + " (Newton endgame after " + lbfgs_stop + ")";
      break;
    }
    if (result == NewtonResult::kConverged) {
      summary.termination = TemporalTermination::kConvergence;
      summary.message = newton_stop;
      break;
    }
    if (result == NewtonResult::kImproved) continue;  // the iteration budget is spent
    // Newton failed: restart L-BFGS from the last iterate, with fresh memory, if either made
    // progress since the last restart.
    if (accepted > 0 || newton_steps > 0) continue;
    summary.termination = TemporalTermination::kNoConvergence;
    summary.message = lbfgs_stop + "; " + newton_stop;
    break;
  }
  *solution = state->current;
  if (summary.termination == TemporalTermination::kNoConvergence) {
    summary.message +=
        "; |dJ/dtau| = " + FormatNumber(state->Stationarity(*solution)) +
        " is above the tolerance " +
        FormatNumber(options.gradient_tolerance * (1.0 + std::abs(solution->solution.cost())));
  }
}

// What a solve that did not converge adds to its message: the inner failures that stopped it
// (the last accepted iterate is returned, as the iLQR returns its own after a failure).
void NameInnerFailures(const TemporalSolution& solution, TemporalSummary* summary) {
  if (summary->termination != TemporalTermination::kNoConvergence) return;
  if (solution.inner_summary.failed_after_progress) {
    summary->message += "; the inner solve at the final durations stopped on a failure: " +
                        solution.inner_summary.message;
  } else if (summary->num_failed_inner_solves > 0 &&
             summary->message.rfind("max_iterations reached", 0) != 0) {
    summary->message += "; " + std::to_string(summary->num_failed_inner_solves) +
                        " inner solves failed, the last: " + summary->last_inner_failure;
  }
}

void SolveGradientDescent(const TemporalOptions& options, OuterState* state,
                          TemporalSolution* solution) {
  TemporalSummary& summary = *state->summary;
  const Vector nominal = state->problem->durations();
  TemporalSolution at;
  if (!state->Evaluate(nominal, &at)) {
    summary.termination = TemporalTermination::kFailure;
    summary.message = "inner iLQR failed at the initial durations: " + summary.last_inner_failure;
    return;
  }
  state->current = at;
  state->have_current = true;
  state->Record(at);
  Vector beta = Vector::Ones(nominal.size());
  double eta = options.learning_rate;
  summary.termination = TemporalTermination::kNoConvergence;
  summary.message = "max_iterations reached";
  for (int iteration = 1; iteration <= options.max_iterations && !state->StoppedByUser();
       ++iteration) {
    const double J = at.solution.cost();
    if (std::string why = state->Convergence(at); !why.empty()) {
      summary.termination = TemporalTermination::kConvergence;
      summary.message = std::move(why);
      break;
    }
    const Vector tau = at.problem.durations();
    const Vector grad_beta = ScalingGradient(tau, beta, at.gradient.duration);
    bool accepted = false;
    while (eta >= options.min_learning_rate) {
      const Vector trial_beta = beta - eta * grad_beta;
      TemporalSolution trial;
      if ((trial_beta.array() > 0).all() &&
          state->Evaluate(DurationsFromScaling(nominal, trial_beta), &trial) &&
          trial.solution.cost() <= J) {
        beta = trial_beta;
        at = std::move(trial);
        accepted = true;
        break;
      }
      eta *= 0.5;
    }
    if (!accepted) {
      summary.message = "learning rate fell below min_learning_rate without a decrease";
      break;
    }
    state->current = at;
    state->Record(at);
    if (state->StoppedByUser()) break;
    if (J - at.solution.cost() < options.function_tolerance * std::abs(J) &&
        !at.inner_summary.failed_after_progress) {
      summary.termination = TemporalTermination::kConvergence;
      summary.message = "function tolerance reached";
      break;
    }
  }
  *solution = at;
}

// A phase whose duration has collapsed towards 0 with no lower bound to hold it: the
// optimizer wants the phase gone, which the caller should hear in those words.
std::string VanishedPhases(const Vector& tau, const Vector& lower) {
  std::string out;
  for (int j = 0; j < tau.size(); ++j) {
    if (lower[j] == 0.0 && tau[j] <= 1e-9 * tau.sum()) {
      out += (out.empty() ? "" : "; ") + std::string("phase ") + std::to_string(j) +
             "'s duration collapsed to " + FormatNumber(tau[j]) +
             " s (the optimum removes it; set lower_durations to keep it)";
    }
  }
  return out;
}

}  // namespace

const char* ToString(TemporalMethod method) {
  return method == TemporalMethod::kLbfgs ? "lbfgs" : "gradient_descent";
}

const char* ToString(TemporalTermination termination) {
  switch (termination) {
    case TemporalTermination::kConvergence:
      return "CONVERGENCE";
    case TemporalTermination::kNoConvergence:
      return "NO_CONVERGENCE";
    case TemporalTermination::kUserSuccess:
      return "USER_SUCCESS";
    case TemporalTermination::kUserAbort:
      return "USER_ABORT";
    case TemporalTermination::kFailure:
      return "FAILURE";
  }
  return "UNKNOWN";
}

bool TemporalOptions::IsValid(std::string* error) const {
  auto fail = [error](const std::string& message) {
    *error = message;
    return false;
  };
  if (max_iterations < 1)
    return fail("max_iterations = " + std::to_string(max_iterations) + ": must be >= 1");
  if (!(gradient_tolerance >= 0))
    return fail("gradient_tolerance = " + FormatNumber(gradient_tolerance) + ": must be >= 0");
  if (!(function_tolerance >= 0))
    return fail("function_tolerance = " + FormatNumber(function_tolerance) + ": must be >= 0");
  if (!(learning_rate > 0) || !std::isfinite(learning_rate))
    return fail("learning_rate = " + FormatNumber(learning_rate) + ": must be > 0");
  if (!(min_learning_rate > 0))
    return fail("min_learning_rate = " + FormatNumber(min_learning_rate) + ": must be > 0");
  if (!(initial_step_limit > 0 && initial_step_limit <= 1))
    return fail("initial_step_limit = " + FormatNumber(initial_step_limit) + ": must be in (0, 1]");
  if (method == TemporalMethod::kGradientDescent) {
    if (final_time != FinalTime::kFree)
      return fail("gradient descent supports only a free final time");
    if (lower_durations.size() || upper_durations.size())
      return fail("gradient descent does not take duration bounds (use lbfgs)");
  }
  std::string inner_error;
  if (!inner.IsValid(&inner_error)) return fail("inner: " + inner_error);
  return true;
}

std::string TemporalSummary::BriefReport() const {
  std::ostringstream out;
  out.precision(10);
  out << "time optimization (" << ToString(method) << "): " << ToString(termination) << ", J "
      << initial_cost << " -> " << final_cost << ", |dJ/dtau| " << final_gradient_norm
      << ", durations " << FormatVector(initial_durations) << " -> "
      << FormatVector(final_durations) << " in " << (iterations.empty() ? 0 : iterations.size() - 1)
      << " iterations (" << num_inner_solves << " inner solves, " << num_inner_iterations
      << " iLQR iterations";
  if (num_cached_evaluations > 0) out << ", " << num_cached_evaluations << " repeated points";
  out << "), " << total_time << " s: " << message;
  return out.str();
}

TemporalOptimizer::TemporalOptimizer(const Integrator& integrator, const TemporalOptions& options)
    : options_(options),
      inner_(integrator,
             [&options] {
               std::string error;
               if (!options.IsValid(&error))
                 throw std::invalid_argument("temporal options: " + error);
               return options.inner;
             }()),
      integrator_accuracy_(integrator.relative_accuracy()),
      last_expected_reduction_tolerance_(options_.inner.expected_reduction_tolerance) {}

bool TemporalOptimizer::Evaluate(const HybridProblem& problem, const Vector& durations,
                                 const Controls* warm, TemporalSolution* at, IlqrSummary* inner,
                                 double gradient_accuracy) {
  at->problem = problem;
  at->problem.set_durations(durations);
  IlqrOptions tightened = options_.inner;
  if (gradient_accuracy > 0) {
    // In units of 1 + |J|, with J from the warm start's neighbourhood unknown here: the
    // problem's J is O(1 + |J|) wherever the outer loop is, so the last J seen stands in.
    const double scale = 1.0 + std::abs(last_cost_);
    const double target = std::max(std::pow(gradient_accuracy / 10.0, 2) / scale, 1e-16);
    tightened.expected_reduction_tolerance =
        std::min(tightened.expected_reduction_tolerance, target);
    tightened.function_tolerance = std::min(tightened.function_tolerance, target);
  }
  inner_.set_options(tightened);
  last_expected_reduction_tolerance_ = tightened.expected_reduction_tolerance;
  *inner = inner_.Solve(at->problem, warm, &at->solution);
  inner_.set_options(options_.inner);
  if (inner->IsSolutionUsable()) last_cost_ = at->solution.cost();
  at->inner_summary = *inner;
  // An inner solve that made no iteration has not optimized anything: its J and gradient are
  // those of the warm start, not of J*(tau).
  if (!inner->IsSolutionUsable() || inner->iterations.empty() || !at->solution.linearization) {
    return false;
  }
  try {
    at->gradient = ComputeDurationGradient(at->problem, *at->solution.linearization);
  } catch (const std::invalid_argument& e) {  // a non-finite gradient: no usable evaluation
    inner->termination = IlqrTermination::kFailure;
    inner->message = std::string("duration gradient: ") + e.what();
    at->inner_summary = *inner;
    return false;
  }
  return true;
}

double TemporalOptimizer::GradientFloor() const {
  return kGradientErrorPerRelativeAccuracy * integrator_accuracy_;
}

double TemporalOptimizer::CostAccuracy() const {
  return integrator_accuracy_ + last_expected_reduction_tolerance_;
}

TemporalSummary TemporalOptimizer::Solve(const HybridProblem& problem,
                                         const Controls* initial_controls,
                                         TemporalSolution* solution) {
  problem.Validate();
  if (initial_controls) CheckControls(problem, *initial_controls);
  const DurationParametrization parametrization(options_.final_time, problem.durations(),
                                                options_.lower_durations, options_.upper_durations);
  TemporalSummary summary;
  summary.method = options_.method;
  summary.initial_durations = problem.durations();
  OuterState state;
  state.optimizer = this;
  state.problem = &problem;
  state.parametrization = &parametrization;
  state.summary = &summary;
  state.options = &options_;
  state.start = Clock::now();
  last_expected_reduction_tolerance_ = options_.inner.expected_reduction_tolerance;
  state.gradient_tolerance = options_.gradient_tolerance;
  state.gradient_floor = GradientFloor();
  if (initial_controls) {  // Seed the warm start.
    state.current.solution.trajectory.phases.resize(problem.phase_count());
    for (int j = 0; j < problem.phase_count(); ++j)
      state.current.solution.trajectory.phases[j].u = (*initial_controls)[j];
    state.have_current = true;
  }
  if (options_.method == TemporalMethod::kLbfgs) {
    SolveLbfgs(options_, &state, solution);
  } else {
    SolveGradientDescent(options_, &state, solution);
  }
  if (state.StoppedByUser()) {
    summary.termination = state.user_stop == CallbackReturn::kAbort
                              ? TemporalTermination::kUserAbort
                              : TemporalTermination::kUserSuccess;
    summary.message = state.UserStopMessage();
    *solution = state.current;
  }
  if (!summary.iterations.empty()) {
    NameInnerFailures(*solution, &summary);
    summary.initial_cost = summary.iterations.front().cost;
    summary.final_cost = solution->solution.cost();
    summary.final_durations = solution->problem.durations();
    summary.final_gradient_norm = state.Stationarity(*solution);
    const std::string vanished = VanishedPhases(summary.final_durations, parametrization.lower());
    if (!vanished.empty()) summary.message += "; " + vanished;
  }
  summary.total_time = Seconds(state.start);
  if (options_.log_to_stderr) WriteLogLine(options_.log_sink, "  " + summary.BriefReport());
  return summary;
}

IndividualSolution SolveIndividuallyWithTimeOptimization(const HybridProblem& problem,
                                                         TemporalOptimizer& optimizer,
                                                         std::vector<TemporalSummary>* summaries,
                                                         const Controls* initial_controls) {
  if (initial_controls) CheckControls(problem, *initial_controls);
  const Integrator& integrator = optimizer.inner_solver().evaluator().integrator();
  const TemporalOptions& full = optimizer.options();
  int phase = 0;
  return SolveIndividually(problem, integrator, [&](HybridProblem* sub, IlqrSolution* out) {
    TemporalOptions options = full;
    options.final_time = FinalTime::kFree;  // one phase: its duration is its final time
    if (full.lower_durations.size())
      options.lower_durations = full.lower_durations.segment(phase, 1);
    if (full.upper_durations.size())
      options.upper_durations = full.upper_durations.segment(phase, 1);
    const Controls warm = initial_controls ? Controls{(*initial_controls)[phase]} : Controls();
    ++phase;
    TemporalOptimizer phase_optimizer(integrator, options);
    TemporalSolution solution;
    const TemporalSummary summary =
        phase_optimizer.Solve(*sub, initial_controls ? &warm : nullptr, &solution);
    if (summaries) summaries->push_back(summary);
    if (!summary.IsSolutionUsable()) {
      IlqrSummary failed = solution.inner_summary;
      failed.termination = IlqrTermination::kFailure;
      failed.message = "time optimization failed: " + summary.message;
      return failed;
    }
    *sub = solution.problem;
    *out = solution.solution;
    return solution.inner_summary;
  });
}

CurvatureReport AnalyzeCurvature(TemporalOptimizer& optimizer, const TemporalSolution& at,
                                 double relative_step, double stationary_tolerance) {
  const Vector tau = at.problem.durations();
  const int n = static_cast<int>(tau.size());
  CheckSize("curvature analysis: gradient at the point", at.gradient.duration.size(), n);
  const TemporalOptions& options = optimizer.options();
  const Controls warm = at.solution.trajectory.controls();
  GradientHessian H;
  std::string failed_at;
  const auto evaluate = [&](const Vector& shifted, TemporalSolution* probe) {
    IlqrSummary inner;
    return optimizer.Evaluate(at.problem, shifted, &warm, probe, &inner);
  };
  if (!HessianByGradientDifferences(at, relative_step, evaluate, &H, &failed_at)) {
    throw std::runtime_error("curvature analysis: inner solve failed at " + failed_at);
  }
  CurvatureReport report;
  report.hessian = H.hessian;
  report.hessian_error = H.error;
  const Matrix Z = FeasibleBasis(n, options.final_time);
  const CurvatureShape c = ShapeOf(Z.transpose() * H.hessian * Z, H.error);
  report.eigenvalues = c.eigenvalues;
  report.eigenvectors = Z * c.eigenvectors;
  const double J = at.solution.cost();
  report.gradient_norm = ProjectedGradient(options.final_time, options.lower_durations,
                                           options.upper_durations, tau, at.gradient.duration)
                             .cwiseAbs()
                             .maxCoeff();
  // A Newton step's predicted decrease against how well J* is known (see NewtonIteration).
  const Vector g_reduced = c.eigenvectors.transpose() * (Z.transpose() * at.gradient.duration);
  const Vector modified = c.eigenvalues.cwiseAbs().cwiseMax(std::max(c.threshold, 1e-300));
  report.newton_decrease = 0.5 * g_reduced.dot(g_reduced.cwiseQuotient(modified));
  report.stationary =
      report.gradient_norm <= stationary_tolerance * (1.0 + std::abs(J)) ||
      (c.shape == 0 && report.newton_decrease <= optimizer.CostAccuracy() * (1.0 + std::abs(J)));
  if (report.stationary) {
    const char* names[] = {"strict local minimum", "flat stretch", "saddle point"};
    report.classification = names[c.shape];
  } else {
    const char* names[] = {"positive definite", "has a flat direction", "indefinite"};
    report.classification =
        std::string("not stationary (descent continues); Hessian ") + names[c.shape];
  }
  return report;
}

}  // namespace multiphase
