// Optimization of the switch instants and the final time (the paper's Sec. III-B, Algorithm 1),
// alternating with the inner hybrid iLQR on the controls.
//
// Two outer methods:
//   kLbfgs (default): Ceres's GradientProblemSolver (L-BFGS with a Wolfe line search) on the
//     unconstrained duration parameters z of durations.h; every function evaluation is an inner
//     iLQR solve warm-started from the previous one, and its gradient is the exact dJ*/dtau of
//     duration_gradient.h mapped to z.
//   kGradientDescent: the paper's update beta <- beta - eta grad_beta J (28), with the inner
//     iLQR run to convergence in between. A step that would make a beta non-positive or raise J
//     is retried with eta halved (the paper does not say what it does; without this safeguard a
//     fixed eta either crawls or diverges).
#ifndef MULTIPHASE_TEMPORAL_TEMPORAL_OPTIMIZER_H_
#define MULTIPHASE_TEMPORAL_TEMPORAL_OPTIMIZER_H_

#include <functional>
#include <string>
#include <vector>

#include "hybrid/ilqr.h"
#include "hybrid/individual.h"
#include "hybrid/problem.h"
#include "temporal/duration_gradient.h"
#include "temporal/durations.h"

namespace multiphase {

enum class TemporalMethod {
  kLbfgs,            // Ceres's L-BFGS on the duration parameters, with a Newton endgame
  kGradientDescent,  // the paper's beta <- beta - eta grad_beta J (28)
};
const char* ToString(TemporalMethod method);

// The record of one outer iteration (TemporalSummary::iterations; the callback's argument).
struct TemporalIteration {
  int iteration = 0;           // 0: the starting point
  Vector durations;            // tau after the iteration
  double cost = 0.0;           // J*(tau)
  double gradient_norm = 0.0;  // max |projected dJ/dtau| (ProjectedGradient, J per second)
  int inner_solves = 0;        // iLQR solves in this iteration (line-search trials included)
  int inner_iterations = 0;    // their iLQR iterations
  double time = 0.0;           // seconds since the start
};

struct TemporalOptions {
  // The outer method (see the header): kLbfgs (the default) or the paper's kGradientDescent.
  TemporalMethod method = TemporalMethod::kLbfgs;
  // Whether the final time is optimized with the switch instants (kFree) or held (kFixed).
  FinalTime final_time = FinalTime::kFree;
  // Per phase, or empty: (0, +inf). See DurationParametrization for the rules.
  Vector lower_durations, upper_durations;
  // Outer iterations; >= 1.
  int max_iterations = 200;
  // Converged when max_j |dJ/dtau_j| <= gradient_tolerance * (1 + |J|) (the scale of every
  // test here and in the iLQR: a J* near 0, e.g. a flight phase that only has to land, would
  // otherwise ask for a gradient far below its error floor), with dJ/dtau the projected
  // gradient (DurationParametrization::ProjectedGradient: the gradient itself, in J per
  // second, on sum(dtau) = 0 for a fixed final time, with the components pushing into a bound
  // the duration sits on removed), and never at a point whose inner solve stopped on a
  // failure (IlqrSummary::failed_after_progress); >= 0. kLbfgs also converges when its Newton
  // endgame finds J* at a minimum to the accuracy J* is known (see CostAccuracy). The gradient
  // has an error floor (tests/temporal/gradient_accuracy_test.cc): tiny on euler and rk4, on
  // cvodes_bdf large enough at the default rtol that the Newton test decides there.
  // On an adaptive integrator the solve also converges "to the integrator's accuracy" when the
  // projected gradient is below TemporalOptimizer::GradientFloor() (1 + |J|) = 1e3 rtol (1 + |J|),
  // and no inner solve is asked for a gradient more accurate than that floor
  // (OuterState::GradientAccuracy). L-BFGS also hands over to the Newton endgame there once an
  // accepted step lowers J by less than J* is known (CostAccuracy() (1 + |J|)): its curvature
  // pairs are noise from then on. Neither rule can act on euler or rk4 (floor 0). The floors
  // measured and what the rules save: docs/performance.md.
  double gradient_tolerance = 1e-6;
  // Stop when an outer iteration changes J by less than function_tolerance * |J| (>= 0):
  // converged for kGradientDescent (the paper's rule); for kLbfgs only a stop (the gradient
  // test above decides convergence), hence the small default.
  double function_tolerance = 1e-15;
  // kLbfgs: how far its first trial step may move a duration, relative (in (0, 1]). Ceres's
  // first step is at most 1 in its variables; they are the parameters z of durations.h divided
  // by this, so that the first trial changes no duration by more than about this fraction (an
  // adaptive inner solve at a far-off trial costs much and tells little).
  double initial_step_limit = 0.1;
  // kGradientDescent: the learning rate eta of (28), > 0, and the floor below which halving
  // stops (> 0).
  double learning_rate = 0.01;
  double min_learning_rate = 1e-12;
  // The inner iLQR. Its callback sees every inner iteration; a stop it asks for ends that inner
  // solve only: kAbort makes it a failed evaluation of J*(tau), kTerminateSuccessfully an
  // evaluation at the controls reached (the outer callback stops the time optimization).
  IlqrOptions inner;
  // One progress line per outer iteration (and the BriefReport at the end): to log_sink if
  // set, otherwise to stderr. The inner iLQR logs by inner.log_to_stderr.
  bool log_to_stderr = false;
  // Receives each progress line instead of stderr when log_to_stderr is set (IlqrOptions's).
  LogSink log_sink;
  // Called with the record of each outer iteration, the starting point (iteration 0)
  // included, once it is accepted; its return value can stop the solve there
  // (CallbackReturn). Empty: none.
  std::function<CallbackReturn(const TemporalIteration&)> callback;

  bool IsValid(std::string* error) const;
};

// How a time optimization ended. A solve that made progress and then ran into failing inner
// solves ends kNoConvergence with its last accepted iterate and the failures named, as the
// iLQR does (IlqrSummary::failed_after_progress).
enum class TemporalTermination {
  kConvergence,    // a tolerance was met (TemporalOptions::gradient_tolerance, the Newton
                   // test, or function_tolerance for kGradientDescent)
  kNoConvergence,  // max_iterations reached or no further progress: the last accepted
                   // iterate is returned
  kFailure,        // no inner solve succeeded at the start
  kUserSuccess,    // the callback returned kTerminateSuccessfully: the iterate it saw is
                   // returned as the answer
  kUserAbort,      // the callback returned kAbort: the iterate it saw is returned, but the
                   // solve is not usable (as Ceres's USER_FAILURE)
};
const char* ToString(TemporalTermination termination);

struct TemporalSummary {
  TemporalMethod method = TemporalMethod::kLbfgs;
  TemporalTermination termination = TemporalTermination::kFailure;
  std::string message;
  double initial_cost = 0.0, final_cost = 0.0;
  Vector initial_durations, final_durations;
  double final_gradient_norm = 0.0;
  std::vector<TemporalIteration> iterations;
  int num_inner_solves = 0;
  int num_inner_iterations = 0;
  int num_failed_inner_solves = 0;
  int num_cached_evaluations = 0;  // points asked for again, answered without an inner solve
  std::string last_inner_failure;  // BriefReport of the last failed inner solve
  int num_restarts = 0;            // kLbfgs: runs of L-BFGS after the first (fresh memory)
  int num_newton_steps = 0;        // kLbfgs: accepted steps of the Newton endgame
  double total_time = 0.0;         // seconds

  bool IsSolutionUsable() const {
    return termination != TemporalTermination::kFailure &&
           termination != TemporalTermination::kUserAbort;
  }
  std::string BriefReport() const;
};

struct TemporalSolution {
  HybridProblem problem;      // with the optimized durations
  IlqrSolution solution;      // the inner solution at them
  IlqrSummary inner_summary;  // of that inner solve
  DurationGradient gradient;  // dJ*/dtau there

  // The inner solution's feedback law as a Policy of `problem` (IlqrSolution::MakePolicy).
  Policy MakePolicy(const PolicyOptions& options = {}) const {
    return solution.MakePolicy(problem, options);
  }
};

class TemporalOptimizer {
 public:
  // Throws std::invalid_argument if !options.IsValid().
  TemporalOptimizer(const Integrator& integrator, const TemporalOptions& options = {});

  // Optimizes the durations of `problem`, starting from its durations and, if given, from
  // initial_controls. Throws std::invalid_argument on a bad problem or bounds.
  TemporalSummary Solve(const HybridProblem& problem, const Controls* initial_controls,
                        TemporalSolution* solution);

  // J*(tau) and dJ*/dtau: the inner iLQR at `durations`, warm-started from `warm` (may be
  // null). Returns false if the inner solve fails or makes no iteration.
  //
  // gradient_accuracy > 0 asks for dJ*/dtau to that absolute accuracy: the envelope gradient
  // at controls a Newton step short of optimal is off by about 10 sqrt(expected reduction)
  // (measured on the pendulum and Table I problems; tests/temporal/gradient_accuracy_test.cc),
  // so the inner tolerances are tightened to expected reduction <= (accuracy / 10)^2, down to
  // 1e-16 (1 + |J|), J's round-off. 0 keeps options().inner as it is. An adaptive integrator
  // adds its own error on top (its floor, in the same test).
  bool Evaluate(const HybridProblem& problem, const Vector& durations, const Controls* warm,
                TemporalSolution* at, IlqrSummary* inner, double gradient_accuracy = 0.0);

  const TemporalOptions& options() const { return options_; }
  HybridIlqr& inner_solver() { return inner_; }
  // How well J* is known, relative to 1 + |J|: the integrator's relative_accuracy() plus the
  // expected_reduction_tolerance of the last inner solve (as tightened by Evaluate).
  double CostAccuracy() const;
  // How well dJ*/dtau can be known, relative to 1 + |J|: kGradientErrorPerRelativeAccuracy
  // times the integrator's relative_accuracy() (0 on euler and rk4, whose gradient is exact to
  // the inner solve's accuracy). See TemporalOptions::gradient_tolerance for its two uses.
  double GradientFloor() const;
  static constexpr double kGradientErrorPerRelativeAccuracy = 1e3;

 private:
  TemporalOptions options_;
  HybridIlqr inner_;
  double integrator_accuracy_;
  double last_cost_ = 0.0;  // J of the last usable inner solve (the scale of the tightening)
  double last_expected_reduction_tolerance_;  // of the last inner solve
};

// The individual (sequential) optimization with each phase's duration optimized when that
// phase is optimized (Table I, row 2; the hopper's individual case). summaries, if not null,
// receives the temporal summary of each phase; initial_controls, if not null, holds a warm start
// per phase of `problem` (e.g. the individual solution at fixed durations).
IndividualSolution SolveIndividuallyWithTimeOptimization(
    const HybridProblem& problem, TemporalOptimizer& optimizer,
    std::vector<TemporalSummary>* summaries = nullptr, const Controls* initial_controls = nullptr);

// How J*(tau) curves at a point: the Hessian by central differences of the exact gradient
// (step `relative_step` * tau_j), its error estimated by the asymmetry of the differences, and
// what the point is. It is stationary when the projected max |dJ/dtau| <=
// stationary_tolerance * (1 + |J|), or when the Hessian is positive definite and a Newton step
// would lower J by no more than J* is known (TemporalOptimizer::CostAccuracy). An eigenvalue within
// the Hessian's error of 0 is a flat direction; a positive definite Hessian, however badly
// conditioned, makes a strict local minimum.
struct CurvatureReport {
  Matrix hessian;                // d2J*/dtau2 (symmetrized)
  double hessian_error = 0.0;    // max |H - H'| of the raw differences
  Vector eigenvalues;            // ascending (on sum(dtau) = 0 for a fixed final time)
  Matrix eigenvectors;           // their directions in tau (columns, unit length)
  double gradient_norm = 0.0;    // max |projected dJ/dtau|
  double newton_decrease = 0.0;  // 0.5 g' |H|^-1 g on the feasible directions
  bool stationary = false;
  // Stationary: "strict local minimum", "flat stretch" or "saddle point". Otherwise
  // "not stationary (descent continues); Hessian positive definite", "... has a flat
  // direction" or "... indefinite".
  std::string classification;
};
CurvatureReport AnalyzeCurvature(TemporalOptimizer& optimizer, const TemporalSolution& at,
                                 double relative_step = 1e-3, double stationary_tolerance = 1e-5);

}  // namespace multiphase

#endif  // MULTIPHASE_TEMPORAL_TEMPORAL_OPTIMIZER_H_
