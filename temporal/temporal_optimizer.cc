#include "temporal/temporal_optimizer.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>

#include <ceres/gradient_problem.h>
#include <ceres/gradient_problem_solver.h>
#include <ceres/iteration_callback.h>

#include "integrators/validation.h"

namespace multiphase {
namespace {

using Clock = std::chrono::steady_clock;
double Seconds(Clock::time_point since) {
  return std::chrono::duration<double>(Clock::now() - since).count();
}

// The gradient that matters for convergence: in the fixed-final-time mode only directions with
// sum(dtau) = 0 are feasible.
double GradientNorm(const Vector& gradient, FinalTime final_time) {
  if (final_time == FinalTime::kFixed) {
    return (gradient.array() - gradient.mean()).abs().maxCoeff();
  }
  return gradient.cwiseAbs().maxCoeff();
}

// What every outer method keeps track of: counts, the best point, and the records.
struct OuterState {
  TemporalOptimizer* optimizer;
  const HybridProblem* problem;
  FinalTime final_time;
  TemporalSummary* summary;
  Clock::time_point start;
  TemporalSolution current;  // the warm start: the last accepted iterate
  bool have_current = false;
  int solves_since_record = 0, iterations_since_record = 0;

  // Evaluates J* and its gradient at tau, warm-started from the latest solution.
  bool Evaluate(const Vector& tau, TemporalSolution* at) {
    IlqrSummary inner;
    const Controls warm = have_current ? current.solution.trajectory.controls()
                                       : Controls();
    const bool ok = optimizer->Evaluate(*problem, tau, have_current ? &warm : nullptr, at, &inner);
    ++summary->num_inner_solves;
    ++solves_since_record;
    summary->num_inner_iterations += static_cast<int>(inner.iterations.size());
    iterations_since_record += static_cast<int>(inner.iterations.size());
    if (!ok) {
      ++summary->num_failed_inner_solves;
      return false;
    }
    return true;
  }

  void Record(const TemporalSolution& at, bool log) {
    TemporalIteration it;
    it.iteration = static_cast<int>(summary->iterations.size());
    it.durations = at.problem.durations();
    it.cost = at.solution.cost();
    it.gradient_norm = GradientNorm(at.gradient.duration, final_time);
    it.inner_solves = solves_since_record;
    it.inner_iterations = iterations_since_record;
    it.time = Seconds(start);
    solves_since_record = iterations_since_record = 0;
    if (log) {
      std::string tau;
      for (int j = 0; j < it.durations.size(); ++j) tau += (j ? ", " : "") + FormatNumber(it.durations[j]);
      std::fprintf(stderr, "  time-opt %3d  J %.10g  |dJ/dtau| %.3e  tau (%s)  inner %d/%d  %.1fs\n",
                   it.iteration, it.cost, it.gradient_norm, tau.c_str(), it.inner_solves,
                   it.inner_iterations, it.time);
    }
    summary->iterations.push_back(std::move(it));
  }
};

class DurationCost : public ceres::FirstOrderFunction {
 public:
  // Ceres's variables are z / scale (see TemporalOptions::initial_step_limit).
  DurationCost(OuterState* state, const DurationParametrization* parametrization,
               std::vector<TemporalSolution>* evaluations, double scale)
      : state_(state), parametrization_(parametrization), evaluations_(evaluations), scale_(scale) {}

  bool Evaluate(const double* parameters, double* cost, double* gradient) const override {
    const Vector z = scale_ * Eigen::Map<const Vector>(parameters, NumParameters());
    const Vector tau = parametrization_->Durations(z);
    TemporalSolution at;
    if (!state_->Evaluate(tau, &at)) return false;
    *cost = at.solution.cost();
    if (gradient != nullptr) {
      Eigen::Map<Vector>(gradient, NumParameters()) =
          scale_ * parametrization_->Jacobian(z).transpose() * at.gradient.duration;
    }
    evaluations_->push_back(std::move(at));
    if (evaluations_->size() > 16) evaluations_->erase(evaluations_->begin());
    return true;
  }
  int NumParameters() const override { return parametrization_->parameter_count(); }

 private:
  OuterState* state_;
  const DurationParametrization* parametrization_;
  std::vector<TemporalSolution>* evaluations_;
  const double scale_;
};

// Records each accepted L-BFGS iterate and stops on the relative gradient test.
class LbfgsMonitor : public ceres::IterationCallback {
 public:
  LbfgsMonitor(OuterState* state, const std::vector<TemporalSolution>* evaluations,
               const TemporalOptions& options)
      : state_(state), evaluations_(evaluations), options_(options) {}

  ceres::CallbackReturnType operator()(const ceres::IterationSummary& s) override {
    const TemporalSolution* at = nullptr;
    for (auto it = evaluations_->rbegin(); it != evaluations_->rend(); ++it) {
      if (it->solution.cost() == s.cost) {
        at = &*it;
        break;
      }
    }
    if (at == nullptr) return ceres::SOLVER_CONTINUE;
    state_->Record(*at, options_.log_to_stderr);
    accepted = *at;
    // Line-search trials warm-start from the last accepted iterate, not from whichever trial
    // ran last: on a non-convex inner problem that would make J*(tau) depend on the order of
    // evaluation.
    state_->current = *at;
    state_->have_current = true;
    const double J = std::abs(at->solution.cost());
    if (state_->summary->iterations.back().gradient_norm <= options_.gradient_tolerance * J) {
      return ceres::SOLVER_TERMINATE_SUCCESSFULLY;
    }
    return ceres::SOLVER_CONTINUE;
  }

  TemporalSolution accepted;

 private:
  OuterState* state_;
  const std::vector<TemporalSolution>* evaluations_;
  const TemporalOptions& options_;
};

void SolveLbfgs(const TemporalOptions& options, const DurationParametrization& parametrization,
                OuterState* state, TemporalSolution* solution) {
  TemporalSummary& summary = *state->summary;
  std::vector<TemporalSolution> evaluations;
  const double scale = options.initial_step_limit;
  ceres::GradientProblem gradient_problem(
      new DurationCost(state, &parametrization, &evaluations, scale));
  LbfgsMonitor monitor(state, &evaluations, options);
  ceres::GradientProblemSolver::Options ceres_options;
  ceres_options.line_search_direction_type = ceres::LBFGS;
  ceres_options.max_num_iterations = options.max_iterations;
  ceres_options.function_tolerance = options.function_tolerance;
  ceres_options.gradient_tolerance = 0.0;  // the monitor applies the relative test
  ceres_options.parameter_tolerance = 1e-14;
  // z is a log-duration: Ceres's default expansion (10) lets one line search try e^10 times a
  // duration, which costs an adaptive integrator dearly for nothing; 3 still grows fast.
  ceres_options.max_line_search_step_expansion = 3.0;
  ceres_options.logging_type = ceres::SILENT;
  ceres_options.callbacks.push_back(&monitor);
  Vector z = parametrization.Parameters(state->problem->durations()) / scale;
  ceres::GradientProblemSolver::Summary ceres_summary;
  ceres::Solve(ceres_options, gradient_problem, z.data(), &ceres_summary);

  if (summary.iterations.empty()) {
    summary.termination = TemporalTermination::kFailure;
    summary.message = "Ceres: " + ceres_summary.message + " (no successful inner solve)";
    return;
  }
  *solution = monitor.accepted;
  // Converged only if the relative gradient test holds: Ceres also stops on a zero step or a
  // failed line search (then the last accepted iterate stands, not converged).
  const double gradient = GradientNorm(solution->gradient.duration, options.final_time);
  const double limit = options.gradient_tolerance * std::abs(solution->solution.cost());
  summary.termination = gradient <= limit ? TemporalTermination::kConvergence
                                          : TemporalTermination::kNoConvergence;
  summary.message = "Ceres L-BFGS: " + ceres_summary.message;
  if (gradient > limit) {
    summary.message += "; |dJ/dtau| = " + FormatNumber(gradient) + " is above the tolerance " +
                       FormatNumber(limit);
  }
}

void SolveGradientDescent(const TemporalOptions& options, OuterState* state,
                          TemporalSolution* solution) {
  TemporalSummary& summary = *state->summary;
  const Vector nominal = state->problem->durations();
  TemporalSolution at;
  if (!state->Evaluate(nominal, &at)) {
    summary.termination = TemporalTermination::kFailure;
    summary.message = "inner iLQR failed at the initial durations";
    return;
  }
  state->current = at;
  state->have_current = true;
  state->Record(at, options.log_to_stderr);
  Vector beta = Vector::Ones(nominal.size());
  double eta = options.learning_rate;
  summary.termination = TemporalTermination::kNoConvergence;
  summary.message = "max_iterations reached";
  for (int iteration = 1; iteration <= options.max_iterations; ++iteration) {
    const double J = at.solution.cost();
    if (GradientNorm(at.gradient.duration, FinalTime::kFree) <= options.gradient_tolerance * std::abs(J)) {
      summary.termination = TemporalTermination::kConvergence;
      summary.message = "gradient tolerance reached";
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
    state->Record(at, options.log_to_stderr);
    if (J - at.solution.cost() < options.function_tolerance * std::abs(J)) {
      summary.termination = TemporalTermination::kConvergence;
      summary.message = "function tolerance reached";
      break;
    }
  }
  *solution = at;
}

}  // namespace

const char* ToString(TemporalMethod method) {
  return method == TemporalMethod::kLbfgs ? "lbfgs" : "gradient_descent";
}

const char* ToString(TemporalTermination termination) {
  switch (termination) {
    case TemporalTermination::kConvergence: return "CONVERGENCE";
    case TemporalTermination::kNoConvergence: return "NO_CONVERGENCE";
    case TemporalTermination::kFailure: return "FAILURE";
  }
  return "UNKNOWN";
}

bool TemporalOptions::IsValid(std::string* error) const {
  auto fail = [error](const std::string& message) {
    *error = message;
    return false;
  };
  if (max_iterations < 1) return fail("max_iterations = " + std::to_string(max_iterations) + ": must be >= 1");
  if (!(gradient_tolerance >= 0)) return fail("gradient_tolerance = " + FormatNumber(gradient_tolerance) + ": must be >= 0");
  if (!(function_tolerance >= 0)) return fail("function_tolerance = " + FormatNumber(function_tolerance) + ": must be >= 0");
  if (!(learning_rate > 0) || !std::isfinite(learning_rate))
    return fail("learning_rate = " + FormatNumber(learning_rate) + ": must be > 0");
  if (!(min_learning_rate > 0)) return fail("min_learning_rate = " + FormatNumber(min_learning_rate) + ": must be > 0");
  if (!(initial_step_limit > 0 && initial_step_limit <= 1))
    return fail("initial_step_limit = " + FormatNumber(initial_step_limit) + ": must be in (0, 1]");
  if (method == TemporalMethod::kGradientDescent) {
    if (final_time != FinalTime::kFree) return fail("gradient descent supports only a free final time");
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
      << ", durations " << FormatVector(initial_durations) << " -> " << FormatVector(final_durations)
      << " in " << (iterations.empty() ? 0 : iterations.size() - 1) << " iterations ("
      << num_inner_solves << " inner solves, " << num_inner_iterations << " iLQR iterations), "
      << total_time << " s: " << message;
  return out.str();
}

TemporalOptimizer::TemporalOptimizer(const Integrator& integrator, const TemporalOptions& options)
    : options_(options), inner_(integrator, [&options] {
        std::string error;
        if (!options.IsValid(&error)) throw std::invalid_argument("temporal options: " + error);
        return options.inner;
      }()) {}

bool TemporalOptimizer::Evaluate(const HybridProblem& problem, const Vector& durations,
                                 const Controls* warm, TemporalSolution* at, IlqrSummary* inner) {
  at->problem = problem;
  at->problem.set_durations(durations);
  *inner = inner_.Solve(at->problem, warm, &at->solution);
  at->inner_summary = *inner;
  if (!inner->IsSolutionUsable() || !at->solution.linearization) return false;
  at->gradient = ComputeDurationGradient(at->problem, *at->solution.linearization);
  return true;
}

TemporalSummary TemporalOptimizer::Solve(const HybridProblem& problem,
                                         const Controls* initial_controls,
                                         TemporalSolution* solution) {
  problem.Validate();
  if (initial_controls) CheckControls(problem, *initial_controls);
  const DurationParametrization parametrization(options_.final_time, problem.durations(),
                                                options_.lower_durations,
                                                options_.upper_durations);
  TemporalSummary summary;
  summary.method = options_.method;
  summary.initial_durations = problem.durations();
  OuterState state{this, &problem, options_.final_time, &summary, Clock::now(), {}, false, 0, 0};
  if (initial_controls) {  // Seed the warm start.
    state.current.solution.trajectory.phases.resize(problem.phase_count());
    for (int j = 0; j < problem.phase_count(); ++j)
      state.current.solution.trajectory.phases[j].u = (*initial_controls)[j];
    state.have_current = true;
  }
  if (options_.method == TemporalMethod::kLbfgs) {
    SolveLbfgs(options_, parametrization, &state, solution);
  } else {
    SolveGradientDescent(options_, &state, solution);
  }
  if (!summary.iterations.empty()) {
    summary.initial_cost = summary.iterations.front().cost;
    summary.final_cost = solution->solution.cost();
    summary.final_durations = solution->problem.durations();
    summary.final_gradient_norm = GradientNorm(solution->gradient.duration, options_.final_time);
  }
  summary.total_time = Seconds(state.start);
  if (options_.log_to_stderr) std::fprintf(stderr, "  %s\n", summary.BriefReport().c_str());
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
    if (full.lower_durations.size()) options.lower_durations = full.lower_durations.segment(phase, 1);
    if (full.upper_durations.size()) options.upper_durations = full.upper_durations.segment(phase, 1);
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
  const Controls warm = at.solution.trajectory.controls();
  CurvatureReport report;
  report.hessian.resize(n, n);
  for (int j = 0; j < n; ++j) {
    const double delta = relative_step * tau[j];
    Vector gradients[2];
    for (int side = 0; side < 2; ++side) {
      Vector shifted = tau;
      shifted[j] += side == 0 ? delta : -delta;
      TemporalSolution probe;
      IlqrSummary inner;
      if (!optimizer.Evaluate(at.problem, shifted, &warm, &probe, &inner)) {
        throw std::runtime_error("curvature analysis: inner solve failed at " + FormatVector(shifted));
      }
      gradients[side] = probe.gradient.duration;
    }
    report.hessian.col(j) = (gradients[0] - gradients[1]) / (2.0 * delta);
  }
  report.hessian = 0.5 * (report.hessian + report.hessian.transpose());
  Matrix reduced = report.hessian;
  if (optimizer.options().final_time == FinalTime::kFixed) {  // on sum(dtau) = 0
    const Matrix P = Matrix::Identity(n, n) - Matrix::Constant(n, n, 1.0 / n);
    reduced = P * report.hessian * P;
  }
  Eigen::SelfAdjointEigenSolver<Matrix> eigen(reduced);
  report.eigenvalues = eigen.eigenvalues();
  if (optimizer.options().final_time == FinalTime::kFixed) {
    // Drop the zero eigenvalue of the removed direction (the one closest to 0).
    Eigen::Index drop;
    report.eigenvalues.cwiseAbs().minCoeff(&drop);
    Vector kept(n - 1);
    for (int i = 0, k = 0; i < n; ++i)
      if (i != drop) kept[k++] = report.eigenvalues[i];
    report.eigenvalues = kept;
  }
  const double largest = report.eigenvalues.cwiseAbs().maxCoeff();
  const double smallest = report.eigenvalues.minCoeff();
  const int shape = smallest > 1e-3 * largest ? 0 : (smallest < -1e-3 * largest ? 2 : 1);
  report.stationary = GradientNorm(at.gradient.duration, optimizer.options().final_time) <=
                      stationary_tolerance * std::abs(at.solution.cost());
  if (report.stationary) {
    const char* names[] = {"strict local minimum", "flat stretch", "saddle point"};
    report.classification = names[shape];
  } else {
    const char* names[] = {"positive definite", "has a flat direction", "indefinite"};
    report.classification = std::string("not stationary (descent continues); Hessian ") + names[shape];
  }
  return report;
}

}  // namespace multiphase
