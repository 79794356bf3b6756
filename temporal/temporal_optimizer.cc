// TemporalOptimizer: the solve, its evaluation of J*(tau), the paper's gradient descent and the
// individual optimization with time optimization. L-BFGS with the Newton endgame is in
// lbfgs_newton.cc, the curvature analysis in curvature.cc.
#include "temporal/temporal_optimizer.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

#include "integrators/validation.h"
#include "temporal/outer_state.h"

namespace multiphase {

using internal::Clock;
using internal::OuterState;
using internal::Seconds;

namespace {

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
    summary.termination = state.user_stop.aborted() ? TemporalTermination::kUserAbort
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

}  // namespace multiphase
