// The iterative linear-quadratic regulator (Li & Todorov 2004/2007) for hybrid systems with
// time-based switching, discrete state jumps and via-point costs (the paper's Sec. III-A).
//
// Notation (per step k of phase j; see rollout.h for A, B and the cost derivatives):
//   Qx  = cx  + A' Vx'          Qu  = cu  + B' Vx'
//   Qxx = cxx + A' Vxx' A       Quu = cuu + B' Vxx' B       Qux = cux + B' Vxx' A
// with V' the cost-to-go of step k + 1 (20). The step's control update is du = l + L dx (21),
// from a box-constrained QP in l (bounds u_min - u, u_max - u) and L = -Quu_ff^-1 Qux_f on
// the free controls (zero rows for clamped ones). At the end S_N = phi_xx, s_N = phi_x; at a
// switch, from the post-jump to the pre-jump cost-to-go (23)-(24):
//   Vxx- = psi_xx + Gamma' Vxx+ Gamma,    Vx- = psi_x + Gamma' Vx+.
// Regularization: Quu's negative eigenvalues are clipped to 0 (as in the Edinburgh group's
// code) and lambda * diag(Quu) is added (Marquardt scaling, so that lambda is dimensionless and
// controls of very different units, like the hopper's torque and stiffness, are treated alike).
// The eigendecomposition is computed only when the Cholesky factorization of Quu fails: on a
// positive definite Quu the clipping changes nothing (RegularizedHessian below).
// The forward pass u = u_bar + alpha l + L (x - x_bar) is accepted by a backtracking line
// search on the ratio of actual to expected cost reduction.
#ifndef MULTIPHASE_HYBRID_ILQR_H_
#define MULTIPHASE_HYBRID_ILQR_H_

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "hybrid/policy.h"
#include "hybrid/problem.h"
#include "hybrid/rollout.h"
#include "hybrid/trajectory.h"
#include "integrators/integrator.h"

namespace multiphase {

// Where a solver's progress lines go (IlqrOptions::log_sink, TemporalOptions::log_sink): one
// line at a time, without its newline.
using LogSink = std::function<void(const std::string& line)>;
// Writes `line` to `sink`, or to stderr (with a newline) if the sink is empty.
void WriteLogLine(const LogSink& sink, const std::string& line);

// What an iteration callback tells the solve (IlqrOptions::callback, TemporalOptions::callback;
// as Ceres's CallbackReturnType). kContinue is first: CallbackReturn() continues.
enum class CallbackReturn {
  kContinue,               // go on
  kAbort,                  // stop: the solve ends kUserAbort (not a usable solution)
  kTerminateSuccessfully,  // stop: the solve ends kUserSuccess with the current iterate
};
const char* ToString(CallbackReturn value);

// What a solve's iteration callback has asked for: it is called until it asks to stop, and the
// solve carries the stop out at its next check (HybridIlqr, TemporalOptimizer).
class CallbackStop {
 public:
  template <class Callback, class Record>
  void Call(const Callback& callback, const Record& record) {
    if (callback && !requested()) value_ = callback(record);
  }
  bool requested() const { return value_ != CallbackReturn::kContinue; }
  bool aborted() const { return value_ == CallbackReturn::kAbort; }
  // "the iteration callback returned ABORT at <iteration_name> <iteration>".
  std::string Message(const char* iteration_name, int iteration) const;

 private:
  CallbackReturn value_ = CallbackReturn::kContinue;
};

struct IlqrOptions {
  // Iterations (linearization + backward pass + line search); >= 1.
  int max_iterations = 200;
  // Converged when an accepted full step (alpha = 1) changes J by less than
  // function_tolerance * |J|; >= 0. A short step that changes J little says nothing about
  // optimality (it is what a poor model gives), so it does not count.
  double function_tolerance = 1e-10;
  // Converged when the expected reduction -(dV1 + dV2) of a full step is below
  // expected_reduction_tolerance * (1 + |J|); >= 0. With an adaptive integrator the bound is
  // at least its relative_accuracy() * (1 + |J|): J is known no better, and a reduction below
  // that is noise that only costs line searches.
  double expected_reduction_tolerance = 1e-12;
  // Converged when the controls are first-order optimal: max |Qu| over the free controls of
  // all steps (IlqrIteration::gradient_norm) <= gradient_tolerance * sqrt(1 + |J|); >= 0.
  // The square root: for a cost quadratic in the controls |Qu| grows like sqrt(J - J*), so a
  // bound growing like J would pass at any far-off first guess (docs/design.md, "Stopping
  // tests").
  double gradient_tolerance = 1e-10;
  // Regularization lambda (dimensionless, see the header): starts here (>= 0); on a failed
  // backward pass or line search it grows by a factor that itself grows by
  // regularization_factor (> 1) with each consecutive failure, and shrinks likewise on
  // success (Tassa's schedule); values below min_regularization become 0; above
  // max_regularization the solve stops.
  double initial_regularization = 0.0;
  double regularization_factor = 10.0;
  double min_regularization = 1e-8;
  double max_regularization = 1e10;
  // Line search: step sizes alpha = 1, f, f^2, ... down to min_step_size; f in (0, 1).
  double step_size_factor = 0.5;
  double min_step_size = 1e-4;
  // A step is accepted when actual / expected reduction >= acceptance_ratio (in (0, 1)).
  double acceptance_ratio = 1e-4;
  // Threads for the linearization; >= 1.
  int num_threads = 2;
  // One progress line per iteration (and the summary's BriefReport at the end): to log_sink
  // if set, otherwise to stderr.
  bool log_to_stderr = false;
  // Receives each progress line (without its newline) instead of stderr when log_to_stderr is
  // set; empty: stderr. The Python module sets it to write to sys.stderr, which a notebook
  // shows (the C++ stderr never reaches it).
  LogSink log_sink;
  // Called after every iteration with its record (may be empty); its return value can stop the
  // solve (CallbackReturn). The stop comes after the next linearization and backward pass, as
  // max_iterations does, so that the gains returned are those of the trajectory returned;
  // once it has asked to stop, it is not called again.
  std::function<CallbackReturn(const struct IlqrIteration&)> callback;
  // Before the first iteration, compare the derivatives the models and costs give at the first
  // iterate with central differences (CheckDerivatives in derivative_check.h: every step's
  // fx, fu, lx and lu, every jump's Jacobian and via cost's gradient, the terminal cost's
  // gradient); the first entry that disagrees ends the solve as kFailure, the message naming
  // it. Costs 2 (n + m) evaluations of each step's model and cost: a check for a new model,
  // not for production solves.
  bool check_derivatives = false;
  // The check's test: an entry a and its central difference d disagree when
  // |a - d| > derivative_check_tolerance * max(1, |a|, |d|); > 0.
  double derivative_check_tolerance = 1e-6;

  bool IsValid(std::string* error) const;
};

enum class IlqrTermination {
  kConvergence,    // a tolerance was met
  kNoConvergence,  // max_iterations reached, no decrease even at max regularization, or
                   // every trial rollout of a line search failed after J had decreased
                   // (failed_after_progress; the message names the cause): the best
                   // trajectory found is returned
  kFailure,        // numerical failure: the initial rollout or a linearization failed (a
                   // step, a non-finite or wrongly sized derivative, a model that threw), every
                   // trial rollout of a line search failed (the message carries the last one's
                   // error) before any step was accepted, the expected reduction is not
                   // finite, Quu is not positive definite at max regularization, or the
                   // derivative check (check_derivatives) found a wrong derivative
  kUserSuccess,    // the callback returned kTerminateSuccessfully: the current iterate is
                   // returned as a usable solution
  kUserAbort,      // the callback returned kAbort: the current iterate is returned, but the
                   // solve is not a usable solution
};
const char* ToString(IlqrTermination termination);

struct IlqrIteration {
  int iteration = 0;
  double cost = 0.0;                // J after the iteration
  double cost_change = 0.0;         // J_before - J_after (>= 0 for accepted steps)
  double expected_reduction = 0.0;  // -(dV1 + dV2) of a full step
  double step_size = 0.0;           // alpha accepted (0: rejected)
  double regularization = 0.0;      // lambda used by the accepted backward pass
  double gradient_norm = 0.0;       // max |Qu| over the free controls (and the clamped
                                    // ones not yet at their bound) of all steps
  int line_search_trials = 0;
  double linearization_time = 0.0, backward_time = 0.0, forward_time = 0.0;  // seconds
};

struct IlqrSummary {
  IlqrTermination termination = IlqrTermination::kFailure;
  std::string message;
  double initial_cost = 0.0;
  double final_cost = 0.0;
  std::vector<IlqrIteration> iterations;
  int num_rollouts = 0;
  int num_failed_rollouts = 0;
  int num_linearizations = 0;
  double total_time = 0.0;  // seconds
  // The solve ran into a numerical failure (every trial rollout of a line search failed, e.g.
  // a model that is NaN beyond some region) after J had decreased: NO_CONVERGENCE with the
  // last accepted iterate, not FAILURE, since that iterate is finite and the best found.
  bool failed_after_progress = false;

  bool IsSolutionUsable() const {
    return termination != IlqrTermination::kFailure && termination != IlqrTermination::kUserAbort;
  }
  std::string BriefReport() const;
};

struct IlqrSolution {
  Trajectory trajectory;                         // x_opt, u_opt and the cost parts
  std::vector<std::vector<Matrix>> gains;        // L_opt per phase per step (m x n)
  std::vector<std::vector<Vector>> feedforward;  // l of the last backward pass
  // The derivatives at `trajectory` (the last backward pass used them).
  std::shared_ptr<const Linearization> linearization;
  // The problem solved, as the solver saw it (set by HybridIlqr::Solve and the individual
  // driver; null in a solution built by hand), so that a policy cannot be made for another one.
  std::shared_ptr<const HybridProblem> problem;

  // The locally optimal feedback law u = u_opt + L_opt (x - x_opt), clamped into the bounds,
  // as a Policy of the problem solved. Throws std::invalid_argument as Policy's constructor, or
  // if `problem` is null.
  Policy MakePolicy(const PolicyOptions& options = {}) const;
  // The same law as a Policy of `target` (the problem solved, or one that differs from it only
  // where the policy does not look, e.g. its initial state).
  Policy MakePolicy(const HybridProblem& target, const PolicyOptions& options = {}) const;
  double cost() const { return trajectory.cost.total(); }
};

// The backward pass's regularized Quu: symmetrized, negative eigenvalues clipped to 0, plus
// lambda times its diagonal floored at 1e-12 of the largest entry (1 if none is positive). A
// positive definite Quu (its Cholesky factorization succeeds) is used as it is, without the
// eigendecomposition.
Matrix RegularizedHessian(const Matrix& Quu, double lambda);

class HybridIlqr {
 public:
  // Throws std::invalid_argument if !options.IsValid().
  HybridIlqr(const Integrator& integrator, const IlqrOptions& options = {});

  // Optimizes the controls of `problem` (validated first; throws std::invalid_argument on a
  // bad problem or bad initial controls). Starts from initial_controls if given (a warm start;
  // clamped into the bounds), otherwise from NominalControls(problem).
  IlqrSummary Solve(const HybridProblem& problem, const Controls* initial_controls,
                    IlqrSolution* solution);

  const IlqrOptions& options() const { return options_; }
  // New options for the next solves (e.g. tolerances tightened by an outer loop); throws
  // std::invalid_argument if !options.IsValid() or num_threads differs from the constructor's.
  void set_options(const IlqrOptions& options);
  TrajectoryEvaluator& evaluator() { return evaluator_; }

 private:
  IlqrOptions options_;
  TrajectoryEvaluator evaluator_;
  // Buffers kept from one solve to the next (no allocation on a problem of the same sizes).
  std::shared_ptr<Linearization> linearization_;
  Trajectory trial_;
};

}  // namespace multiphase

#endif  // MULTIPHASE_HYBRID_ILQR_H_
