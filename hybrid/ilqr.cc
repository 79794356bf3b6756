#include "hybrid/ilqr.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "hybrid/box_qp.h"
#include "hybrid/derivative_check.h"
#include "hybrid/switch_step.h"
#include "integrators/validation.h"

namespace multiphase {
namespace {

using Clock = std::chrono::steady_clock;
double Seconds(Clock::time_point since) {
  return std::chrono::duration<double>(Clock::now() - since).count();
}

bool HasBounds(const Phase& phase) {
  auto finite = [](const Vector& v) { return v.size() > 0 && v.array().isFinite().any(); };
  return finite(phase.control_lower) || finite(phase.control_upper);
}

void SetLowerBound(const Phase& phase, int m, Vector* lower) {
  if (phase.control_lower.size()) {
    *lower = phase.control_lower;
  } else {
    lower->setConstant(m, -std::numeric_limits<double>::infinity());
  }
}
void SetUpperBound(const Phase& phase, int m, Vector* upper) {
  if (phase.control_upper.size()) {
    *upper = phase.control_upper;
  } else {
    upper->setConstant(m, std::numeric_limits<double>::infinity());
  }
}

// Tassa's schedule (Tassa, Erez & Todorov, IROS 2012): consecutive increases multiply the
// factor itself, so lambda reaches its maximum in a handful of failures instead of one decade
// per iteration; each success divides it back.
class Regularization {
 public:
  explicit Regularization(const IlqrOptions& o) : o_(o), lambda_(o.initial_regularization) {}
  double value() const { return lambda_; }
  bool exhausted() const { return lambda_ > o_.max_regularization; }
  void Increase() {
    step_ = std::max(step_ * o_.regularization_factor, o_.regularization_factor);
    lambda_ = std::max(lambda_ * step_, o_.min_regularization);
  }
  void Decrease() {
    step_ = std::min(step_ / o_.regularization_factor, 1.0 / o_.regularization_factor);
    lambda_ *= step_;
    if (lambda_ < o_.min_regularization) lambda_ = 0.0;
  }

 private:
  const IlqrOptions& o_;
  double lambda_;
  double step_ = 1.0;
};

struct BackwardPassResult {
  double dV1 = 0.0, dV2 = 0.0;  // expected change of J for step size alpha: alpha dV1 + alpha^2 dV2
  double gradient_norm = 0.0;
};

// H: Quu (symmetrized) with its negative eigenvalues clipped to zero, plus lambda times its
// diagonal floored at 1e-12 of the largest entry (1 if that is not positive). When the Cholesky
// factorization of the symmetrized Quu succeeds, Quu is positive definite and the clipping leaves
// it unchanged, so the eigendecomposition is skipped and H = Quu + lambda diag (the same matrix
// up to rounding: the reconstruction V max(D, 0) V' of a positive definite matrix only adds
// rounding errors). Only an indefinite or singular Quu pays for the eigendecomposition. The
// factor, solver and vector are the caller's buffers (no allocation once sized).
template <class MatrixType, class VectorType>
void RegularizeQuu(const MatrixType& Quu, double lambda, Eigen::LLT<MatrixType>* factor,
                   Eigen::SelfAdjointEigenSolver<MatrixType>* eigen, VectorType* clipped,
                   MatrixType* H) {
  *H = 0.5 * (Quu + Quu.transpose());
  if (H->rows() == 1) {
    (*H)(0, 0) = std::max((*H)(0, 0), 0.0);  // its eigenvalue; NaN stays NaN
  } else {
    factor->compute(*H);
    if (factor->info() != Eigen::Success) {
      eigen->compute(*H);
      *clipped = eigen->eigenvalues().cwiseMax(0.0);
      *H = eigen->eigenvectors() * clipped->asDiagonal() * eigen->eigenvectors().transpose();
    }
  }
  if (lambda > 0.0) {
    const double largest = H->diagonal().maxCoeff();
    const double floor = largest > 0.0 ? 1e-12 * largest : 1.0;
    H->diagonal() += lambda * H->diagonal().cwiseMax(floor);
  }
}

// One step of the backward pass, with the numbers of states N and controls M fixed at compile
// time (the common model sizes, so that Eigen works on registers and unrolled loops: the pass on
// Table I's 2-state, 1-control problem takes a fraction of the dynamic-size time) or Eigen::Dynamic
// (any size). Every buffer is a member, sized at the first step and reused, so that the pass
// allocates nothing; bounded phases go through the box QP's reused buffers.
template <int N, int M>
class BackwardKernel {
 public:
  using VectorN = Eigen::Matrix<double, N, 1>;
  using VectorM = Eigen::Matrix<double, M, 1>;
  using MatrixNN = Eigen::Matrix<double, N, N>;
  using MatrixMM = Eigen::Matrix<double, M, M>;
  using MatrixMN = Eigen::Matrix<double, M, N>;
  using MatrixNM = Eigen::Matrix<double, N, M>;

  // The cost-to-go entering the phase's last step, and leaving its first.
  void Load(const Vector& Vx, const Matrix& Vxx) {
    Vx_ = Vx;
    Vxx_ = Vxx;
  }
  void Store(Vector* Vx, Matrix* Vxx) const {
    *Vx = Vx_;
    *Vxx = Vxx_;
  }

  // Step k: l and L (sized m and m x n) from the step's derivatives and V' = (Vx_, Vxx_), then
  // V of the step. lower_u, upper_u are the bounds minus u (null: unbounded). Returns false if
  // the regularized Quu is not positive definite (on the free set).
  bool Step(const StepResult& s, double lambda, const Vector* lower_u, const Vector* upper_u,
            Vector* l, Matrix* L, BackwardPassResult* out) {
    const Eigen::Index n = s.A.rows(), m = s.B.cols();
    const Eigen::Map<const MatrixNN> A(s.A.data(), n, n);
    const Eigen::Map<const MatrixNM> B(s.B.data(), n, m);
    const Eigen::Map<const VectorN> cx(s.cost_x.data(), n);
    const Eigen::Map<const VectorM> cu(s.cost_u.data(), m);
    const Eigen::Map<const MatrixNN> cxx(s.cost_xx.data(), n, n);
    const Eigen::Map<const MatrixMN> cux(s.cost_ux.data(), m, n);
    const Eigen::Map<const MatrixMM> cuu(s.cost_uu.data(), m, m);
    Qx_ = cx;
    Qx_.noalias() += A.transpose() * Vx_;
    Qu_ = cu;
    Qu_.noalias() += B.transpose() * Vx_;
    VxxA_.noalias() = Vxx_ * A;
    Qxx_ = cxx;
    Qxx_.noalias() += A.transpose() * VxxA_;
    BtVxx_.noalias() = B.transpose() * Vxx_;
    Quu_ = cuu;
    Quu_.noalias() += BtVxx_ * B;
    Qux_ = cux;
    Qux_.noalias() += B.transpose() * VxxA_;
    Regularize(lambda);
    if (l->size() != m) l->setZero(m);
    if (L->rows() != m || L->cols() != n) L->resize(m, n);
    Eigen::Map<VectorM> lk(l->data(), m);
    Eigen::Map<MatrixMN> Lk(L->data(), m, n);
    if (lower_u != nullptr) {
      H_dynamic_ = H_;
      Qu_dynamic_ = Qu_;
      warm_ = *l;  // the previous pass's l at this step (zero at the first)
      if (!SolveBoxQp(H_dynamic_, Qu_dynamic_, *lower_u, *upper_u, warm_, &qp_)) return false;
      lk = qp_.x;
      Lk.setZero();
      if (qp_.free.any()) {
        Qux_dynamic_ = Qux_;
        qp_.free_factor.Solve(Qux_dynamic_, &L_dynamic_);
        Lk = -L_dynamic_;
      }
      // Free controls, and clamped ones still away from their bound, are not optimal while
      // their |Qu| is large.
      for (Eigen::Index i = 0; i < m; ++i) {
        if (qp_.free[i] || lk[i] != 0.0) {
          out->gradient_norm = std::max(out->gradient_norm, std::abs(Qu_[i]));
        }
      }
    } else {
      factor_.compute(H_);
      if (factor_.info() != Eigen::Success) return false;
      lk = factor_.solve(Qu_);
      lk = -lk;
      Lk = factor_.solve(Qux_);
      Lk = -Lk;
      out->gradient_norm = std::max(out->gradient_norm, Qu_.cwiseAbs().maxCoeff());
    }
    out->dV1 += lk.dot(Qu_);
    t_.noalias() = Quu_ * lk;
    out->dV2 += 0.5 * lk.dot(t_);
    LtQuu_.noalias() = Lk.transpose() * Quu_;
    Vx_ = Qx_;
    Vx_.noalias() += LtQuu_ * lk;
    Vx_.noalias() += Lk.transpose() * Qu_;
    Vx_.noalias() += Qux_.transpose() * lk;
    Vxx_ = Qxx_;
    Vxx_.noalias() += LtQuu_ * Lk;
    Vxx_.noalias() += Lk.transpose() * Qux_;
    Vxx_.noalias() += Qux_.transpose() * Lk;
    Vxx_ = 0.5 * (Vxx_ + Vxx_.transpose());  // in place, as the earlier version wrote it
    return true;
  }

 private:
  void Regularize(double lambda) { RegularizeQuu(Quu_, lambda, &factor_, &eigen_, &clipped_, &H_); }

  VectorN Vx_, Qx_;
  MatrixNN Vxx_, VxxA_, Qxx_;
  VectorM Qu_, t_, clipped_;
  MatrixMM Quu_, H_;
  MatrixMN Qux_, BtVxx_;
  MatrixNM LtQuu_;
  Eigen::LLT<MatrixMM> factor_;
  Eigen::SelfAdjointEigenSolver<MatrixMM> eigen_;
  // For the box QP, which works on dynamic sizes.
  Matrix H_dynamic_, Qux_dynamic_, L_dynamic_;
  Vector Qu_dynamic_, warm_;
  BoxQpResult qp_;
};

// The kernels of the sizes with a fixed-size path (the models of the project: the linear
// switching system and the pendulum 2 x 1, the brachiation model and the coupled pendula 8 x 2)
// and the general one, and what the pass needs around them. Reused from pass to pass.
struct BackwardWorkspace {
  BackwardKernel<2, 1> kernel_2x1;
  BackwardKernel<8, 2> kernel_8x2;
  BackwardKernel<Eigen::Dynamic, Eigen::Dynamic> kernel_dynamic;
  Vector Vx, Vx_next;
  Matrix Vxx, GtVxx, Vxx_next;
  Vector lower, upper, lower_u, upper_u;
};

template <int N, int M>
bool BackwardPhase(const Phase& phase, const PhaseTrajectory& trajectory,
                   const std::vector<StepResult>& steps, double lambda, bool bounded,
                   BackwardWorkspace* w, BackwardKernel<N, M>* kernel, std::vector<Matrix>* L,
                   std::vector<Vector>* l, BackwardPassResult* out) {
  kernel->Load(w->Vx, w->Vxx);
  for (int k = phase.steps - 1; k >= 0; --k) {
    if (bounded) {
      w->lower_u = w->lower - trajectory.u[k];
      w->upper_u = w->upper - trajectory.u[k];
    }
    if (!kernel->Step(steps[k], lambda, bounded ? &w->lower_u : nullptr,
                      bounded ? &w->upper_u : nullptr, &(*l)[k], &(*L)[k], out)) {
      return false;
    }
  }
  kernel->Store(&w->Vx, &w->Vxx);
  return true;
}

// Fills gains and feedforward; returns false if a step's Hessian is not positive definite.
bool BackwardPass(const HybridProblem& problem, const Trajectory& trajectory,
                  const Linearization& lin, double lambda, std::vector<std::vector<Matrix>>* gains,
                  std::vector<std::vector<Vector>>* feedforward, BackwardWorkspace* w,
                  BackwardPassResult* out) {
  *out = BackwardPassResult();
  w->Vx = lin.terminal_gradient;
  w->Vxx = lin.terminal_hessian;
  for (int j = problem.phase_count() - 1; j >= 0; --j) {
    const Phase& phase = problem.phases[j];
    const int n = problem.dynamics(j).state_size();
    const int m = problem.dynamics(j).control_size();
    const bool bounded = HasBounds(phase);
    if (bounded) {
      SetLowerBound(phase, m, &w->lower);
      SetUpperBound(phase, m, &w->upper);
    }
    auto& L = (*gains)[j];
    auto& l = (*feedforward)[j];
    if (static_cast<int>(L.size()) != phase.steps) L.resize(phase.steps);
    if (static_cast<int>(l.size()) != phase.steps) l.resize(phase.steps);
    const PhaseTrajectory& pt = trajectory.phases[j];
    const std::vector<StepResult>& steps = lin.steps[j];
    bool ok;
    if (n == 2 && m == 1) {
      ok = BackwardPhase(phase, pt, steps, lambda, bounded, w, &w->kernel_2x1, &L, &l, out);
    } else if (n == 8 && m == 2) {
      ok = BackwardPhase(phase, pt, steps, lambda, bounded, w, &w->kernel_8x2, &L, &l, out);
    } else {
      ok = BackwardPhase(phase, pt, steps, lambda, bounded, w, &w->kernel_dynamic, &L, &l, out);
    }
    if (!ok) return false;
    if (j > 0) {  // Through the jump into phase j, (23)-(24).
      SwitchCostToGoGradient(lin, j - 1, w->Vx, &w->Vx_next);
      w->Vx.swap(w->Vx_next);
      SwitchCostToGoHessian(lin, j - 1, w->Vxx, &w->Vxx_next, &w->GtVxx);
      w->Vxx.swap(w->Vxx_next);
    }
  }
  return true;
}

}  // namespace

bool IlqrOptions::IsValid(std::string* error) const {
  auto fail = [error](const std::string& what, double value, const std::string& rule) {
    *error = what + " = " + FormatNumber(value) + ": must be " + rule;
    return false;
  };
  if (max_iterations < 1) return fail("max_iterations", max_iterations, ">= 1");
  if (!(function_tolerance >= 0)) return fail("function_tolerance", function_tolerance, ">= 0");
  if (!(expected_reduction_tolerance >= 0))
    return fail("expected_reduction_tolerance", expected_reduction_tolerance, ">= 0");
  if (!(gradient_tolerance >= 0)) return fail("gradient_tolerance", gradient_tolerance, ">= 0");
  if (!(initial_regularization >= 0))
    return fail("initial_regularization", initial_regularization, ">= 0");
  if (!(regularization_factor > 1))
    return fail("regularization_factor", regularization_factor, "> 1");
  if (!(min_regularization > 0)) return fail("min_regularization", min_regularization, "> 0");
  if (!(max_regularization > min_regularization))
    return fail("max_regularization", max_regularization, "> min_regularization");
  if (!(step_size_factor > 0 && step_size_factor < 1))
    return fail("step_size_factor", step_size_factor, "in (0, 1)");
  if (!(min_step_size > 0 && min_step_size <= 1))
    return fail("min_step_size", min_step_size, "in (0, 1]");
  if (!(acceptance_ratio > 0 && acceptance_ratio < 1))
    return fail("acceptance_ratio", acceptance_ratio, "in (0, 1)");
  if (num_threads < 1) return fail("num_threads", num_threads, ">= 1");
  if (!(derivative_check_tolerance > 0))
    return fail("derivative_check_tolerance", derivative_check_tolerance, "> 0");
  return true;
}

void WriteLogLine(const LogSink& sink, const std::string& line) {
  if (sink) {
    sink(line);
  } else {
    std::fprintf(stderr, "%s\n", line.c_str());
  }
}

const char* ToString(CallbackReturn value) {
  switch (value) {
    case CallbackReturn::kContinue:
      return "CONTINUE";
    case CallbackReturn::kAbort:
      return "ABORT";
    case CallbackReturn::kTerminateSuccessfully:
      return "TERMINATE_SUCCESSFULLY";
  }
  return "UNKNOWN";
}

std::string CallbackStop::Message(const char* iteration_name, int iteration) const {
  return std::string("the iteration callback returned ") + ToString(value_) + " at " +
         iteration_name + " " + std::to_string(iteration);
}

const char* ToString(IlqrTermination termination) {
  switch (termination) {
    case IlqrTermination::kConvergence:
      return "CONVERGENCE";
    case IlqrTermination::kNoConvergence:
      return "NO_CONVERGENCE";
    case IlqrTermination::kFailure:
      return "FAILURE";
    case IlqrTermination::kUserSuccess:
      return "USER_SUCCESS";
    case IlqrTermination::kUserAbort:
      return "USER_ABORT";
  }
  return "UNKNOWN";
}

std::string IlqrSummary::BriefReport() const {
  std::ostringstream out;
  out.precision(10);
  out << "iLQR: " << ToString(termination) << ", J " << initial_cost << " -> " << final_cost
      << " in " << iterations.size() << " iterations (" << num_rollouts << " rollouts, "
      << num_failed_rollouts << " failed), " << total_time << " s: " << message;
  return out.str();
}

Matrix RegularizedHessian(const Matrix& Quu, double lambda) {
  Eigen::LLT<Matrix> factor;
  Eigen::SelfAdjointEigenSolver<Matrix> eigen;
  Vector clipped;
  Matrix H;
  RegularizeQuu(Quu, lambda, &factor, &eigen, &clipped, &H);
  return H;
}

Policy IlqrSolution::MakePolicy(const HybridProblem& target, const PolicyOptions& options) const {
  return Policy(target, trajectory, gains, options);
}

Policy IlqrSolution::MakePolicy(const PolicyOptions& options) const {
  if (!problem) {
    throw std::invalid_argument(
        "IlqrSolution::MakePolicy: the solution has no problem (not from a solver): pass the "
        "problem solved");
  }
  return MakePolicy(*problem, options);
}

HybridIlqr::HybridIlqr(const Integrator& integrator, const IlqrOptions& options)
    : options_(options), evaluator_(integrator, [&options] {
        std::string error;
        if (!options.IsValid(&error)) throw std::invalid_argument("iLQR options: " + error);
        return options.num_threads;
      }()) {}

void HybridIlqr::set_options(const IlqrOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument("iLQR options: " + error);
  if (options.num_threads != evaluator_.num_threads()) {
    throw std::invalid_argument(
        "iLQR options: num_threads = " + std::to_string(options.num_threads) + ": must stay " +
        std::to_string(evaluator_.num_threads()) + " (set at construction)");
  }
  options_ = options;
}

IlqrSummary HybridIlqr::Solve(const HybridProblem& problem, const Controls* initial_controls,
                              IlqrSolution* solution) {
  const auto start = Clock::now();
  // Everything is validated here, once; the loops below trust their own buffers.
  problem.Validate();
  solution->problem = std::make_shared<const HybridProblem>(problem);
  IlqrSummary summary;
  // Records up to a bound reserved at once, so that iterations do not reallocate.
  summary.iterations.reserve(std::min(options_.max_iterations, 1000));
  Controls controls = initial_controls ? *initial_controls : NominalControls(problem);
  CheckControls(problem, controls);
  for (int j = 0; j < problem.phase_count(); ++j)
    for (auto& u : controls[j]) u = ClampToBounds(problem.phases[j], u);

  std::string error;
  Trajectory current;  // the accepted trajectory; trial_ is the line search's candidate
  Trajectory& trial = trial_;
  ++summary.num_rollouts;
  if (!evaluator_.RolloutUnchecked(problem, controls, &current, &error)) {
    summary.termination = IlqrTermination::kFailure;
    summary.message = "initial rollout failed: " + error;
    summary.num_failed_rollouts = 1;
    summary.total_time = Seconds(start);
    return summary;
  }
  if (trial.phases.size() != current.phases.size()) trial = current;  // sizes its buffers
  summary.initial_cost = summary.final_cost = current.cost.total();
  if (options_.check_derivatives) {
    // A failure, not a warning: with a wrong derivative the solve would stop at a point that
    // is not optimal and call it usable, which is what a user who asks for the check must not
    // get. The first iterate is returned, for a look at where the check ran.
    std::string found;
    try {
      if (const auto mismatch =
              CheckDerivatives(problem, current, options_.derivative_check_tolerance)) {
        found = mismatch->Message();
      }
    } catch (const std::exception& e) {
      found = std::string("a model or cost threw at a perturbed input: ") + e.what();
    }
    if (!found.empty()) {
      summary.termination = IlqrTermination::kFailure;
      summary.message = "derivative check at the first iterate: " + found;
      solution->trajectory = std::move(current);
      summary.total_time = Seconds(start);
      if (options_.log_to_stderr) WriteLogLine(options_.log_sink, "  " + summary.BriefReport());
      return summary;
    }
    if (options_.log_to_stderr) {
      WriteLogLine(options_.log_sink,
                   "  iLQR derivative check at the first iterate: every derivative agrees with "
                   "its central difference");
    }
  }
  solution->gains.assign(problem.phase_count(), {});
  solution->feedforward.assign(problem.phase_count(), {});
  // The linearization of the previous solve is reused (its buffers have the sizes already)
  // unless its solution still holds it.
  if (!linearization_ || linearization_.use_count() > 1) {
    linearization_ = std::make_shared<Linearization>();
  }
  std::shared_ptr<Linearization> lin = linearization_;
  BackwardWorkspace workspace;
  Regularization lambda(options_);
  // How well an adaptive integrator knows J, relative to 1 + |J| (0 for fixed-step ones).
  const double noise_floor = evaluator_.integrator().relative_accuracy();
  bool need_linearization = true, small_change = false;
  double previous_expected = std::numeric_limits<double>::infinity();
  // A stop the callback asks for is carried out at the next iteration's max_iterations check.
  CallbackStop user_stop;
  auto finish_iteration = [&](const IlqrIteration& record) {
    summary.iterations.push_back(record);
    user_stop.Call(options_.callback, record);
    if (options_.log_to_stderr) {
      char line[256];
      std::snprintf(line, sizeof(line),
                    "  iLQR %3d  J %.10g  dJ %.3e  expected %.3e  alpha %.3g  lambda %.1e  "
                    "|Qu| %.2e  %.2fs",
                    record.iteration, record.cost, record.cost_change, record.expected_reduction,
                    record.step_size, record.regularization, record.gradient_norm,
                    record.linearization_time + record.backward_time + record.forward_time);
      WriteLogLine(options_.log_sink, line);
    }
  };

  for (int iteration = 1;; ++iteration) {
    IlqrIteration record;
    record.iteration = iteration;
    const double J = current.cost.total();
    auto t0 = Clock::now();
    if (need_linearization) {
      ++summary.num_linearizations;
      if (!evaluator_.Linearize(problem, current, lin.get(), &error)) {
        summary.termination = IlqrTermination::kFailure;
        summary.message = "linearization failed: " + error;
        break;
      }
      need_linearization = false;
    }
    record.linearization_time = Seconds(t0);

    t0 = Clock::now();
    BackwardPassResult backward;
    while (!BackwardPass(problem, current, *lin, lambda.value(), &solution->gains,
                         &solution->feedforward, &workspace, &backward)) {
      lambda.Increase();
      if (lambda.exhausted()) break;
    }
    record.backward_time = Seconds(t0);
    if (lambda.exhausted()) {
      summary.termination = IlqrTermination::kFailure;
      summary.message = "backward pass: Quu not positive definite at maximum regularization";
      break;
    }
    record.regularization = lambda.value();
    record.gradient_norm = backward.gradient_norm;
    record.expected_reduction = -(backward.dV1 + backward.dV2);
    record.cost = J;
    if (!std::isfinite(record.expected_reduction)) {  // would pass or fail every test below
      summary.termination = IlqrTermination::kFailure;
      summary.message =
          "backward pass: non-finite expected reduction " + FormatNumber(record.expected_reduction);
      break;
    }

    const double scale = 1.0 + std::abs(J);
    const char* converged = nullptr;
    if (small_change) {
      converged = "function tolerance reached by a full step";
    } else if (record.gradient_norm <= options_.gradient_tolerance * std::sqrt(scale)) {
      converged =
          "gradient tolerance reached (max |Qu| over the free controls <= "
          "gradient_tolerance sqrt(1 + |J|))";
    } else if (record.expected_reduction < options_.expected_reduction_tolerance * scale) {
      converged = "expected reduction below tolerance";
    } else if (record.expected_reduction < noise_floor * scale &&
               record.expected_reduction > 0.5 * previous_expected) {
      // Below J's noise the line search cannot tell steps apart, and the model no longer
      // improves: what is left is the integrator's error, not the controls'.
      converged =
          "expected reduction below the integrator's accuracy (relative_accuracy (1 + |J|)) "
          "and no longer falling";
    }
    previous_expected = record.expected_reduction;
    if (converged) {
      summary.termination = IlqrTermination::kConvergence;
      finish_iteration(record);  // before the message, which allocates: the callback sees none
      summary.message = converged;
      break;
    }
    if (user_stop.requested()) {
      summary.termination =
          user_stop.aborted() ? IlqrTermination::kUserAbort : IlqrTermination::kUserSuccess;
      finish_iteration(record);
      summary.message = user_stop.Message("iteration", iteration - 1);
      break;
    }
    if (iteration >= options_.max_iterations) {
      summary.termination = IlqrTermination::kNoConvergence;
      finish_iteration(record);
      summary.message = "max_iterations reached";
      break;
    }

    // Forward pass with backtracking on alpha.
    t0 = Clock::now();
    bool accepted = false;
    int failed_trials = 0;
    for (double alpha = 1.0; alpha >= options_.min_step_size * (1 - 1e-12);
         alpha *= options_.step_size_factor) {
      ++record.line_search_trials;
      ++summary.num_rollouts;
      if (!evaluator_.RolloutFeedback(problem, current, solution->feedforward, solution->gains,
                                      alpha, &trial, &error)) {
        ++summary.num_failed_rollouts;
        ++failed_trials;
        continue;
      }
      const double actual = J - trial.cost.total();
      const double expected = -(alpha * backward.dV1 + alpha * alpha * backward.dV2);
      // Below the integrator's accuracy a decrease cannot be verified: a step that does not
      // raise J by more than J's noise is taken (rejecting it would only raise lambda).
      const double noise = noise_floor * scale;
      const bool acceptable =
          expected > 0 ? actual >= options_.acceptance_ratio * expected : actual > 0;
      if (acceptable || (expected < noise && actual >= -noise && alpha == 1.0)) {
        accepted = true;
        record.step_size = alpha;
        record.cost = trial.cost.total();
        record.cost_change = actual;
        break;
      }
    }
    record.forward_time = Seconds(t0);
    if (failed_trials == record.line_search_trials) {
      // Not even the smallest step could be simulated: more regularization only shortens the
      // step further, so this is the integrator's or the model's failure, not a lack of decrease.
      // After accepted steps the current iterate is finite and the best found (e.g. at the edge
      // of a region where the model is NaN): it is returned as NO_CONVERGENCE, with the cause.
      finish_iteration(record);
      summary.message = "line search: all " + std::to_string(failed_trials) +
                        " trial rollouts failed; last: " + error;
      if (J < summary.initial_cost) {
        summary.termination = IlqrTermination::kNoConvergence;
        summary.failed_after_progress = true;
        summary.message += " (after J fell from " + FormatNumber(summary.initial_cost) + " to " +
                           FormatNumber(J) + "; the last accepted iterate is returned)";
      } else {
        summary.termination = IlqrTermination::kFailure;
      }
      break;
    }

    if (accepted) {
      std::swap(current, trial);  // the old trajectory's buffers serve the next line search
      need_linearization = true;
      lambda.Decrease();
      // A change within J's noise (adaptive integrators) says nothing either.
      small_change = record.step_size == 1.0 &&
                     std::abs(record.cost_change) < options_.function_tolerance * std::abs(J) &&
                     noise_floor * scale < options_.function_tolerance * std::abs(J);
    } else {
      lambda.Increase();
      if (lambda.exhausted()) {
        finish_iteration(record);
        // No decrease is possible. The trajectory is the best found (J only ever decreased);
        // with an adaptive integrator this is usually J's own noise, a few tolerances of J.
        summary.termination = IlqrTermination::kNoConvergence;
        summary.message =
            "line search found no decrease at maximum regularization (expected "
            "reduction " +
            FormatNumber(record.expected_reduction) + ", relative " +
            FormatNumber(record.expected_reduction / scale) + ")";
        break;
      }
    }
    finish_iteration(record);
  }
  summary.final_cost = current.cost.total();
  solution->trajectory = std::move(current);
  solution->linearization = lin;
  summary.total_time = Seconds(start);
  if (options_.log_to_stderr) WriteLogLine(options_.log_sink, "  " + summary.BriefReport());
  return summary;
}

}  // namespace multiphase
