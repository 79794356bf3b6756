// L-BFGS (Ceres) on the durations' parametrization, with a Newton endgame on the exact
// gradient: the default method of TemporalOptimizer::Solve.
#include <ceres/gradient_problem.h>
#include <ceres/gradient_problem_solver.h>
#include <ceres/iteration_callback.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "integrators/validation.h"
#include "temporal/curvature.h"
#include "temporal/outer_state.h"

namespace multiphase {
namespace internal {
namespace {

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

}  // namespace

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

}  // namespace internal
}  // namespace multiphase
