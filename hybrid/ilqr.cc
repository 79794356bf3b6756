#include "hybrid/ilqr.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "hybrid/box_qp.h"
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

Vector LowerBound(const Phase& phase, int m) {
  return phase.control_lower.size() ? phase.control_lower
                                    : Vector::Constant(m, -std::numeric_limits<double>::infinity());
}
Vector UpperBound(const Phase& phase, int m) {
  return phase.control_upper.size() ? phase.control_upper
                                    : Vector::Constant(m, std::numeric_limits<double>::infinity());
}

// Quu with negative eigenvalues clipped to zero, plus lambda times its (floored) diagonal.
Matrix RegularizedHessian(const Matrix& Quu, double lambda) {
  const Matrix symmetric = 0.5 * (Quu + Quu.transpose());
  Eigen::SelfAdjointEigenSolver<Matrix> eigen(symmetric);
  const Vector clipped = eigen.eigenvalues().cwiseMax(0.0);
  Matrix H = eigen.eigenvectors() * clipped.asDiagonal() * eigen.eigenvectors().transpose();
  if (lambda > 0.0) {
    const double largest = H.diagonal().maxCoeff();
    const double floor = largest > 0.0 ? 1e-12 * largest : 1.0;
    H.diagonal() += lambda * H.diagonal().cwiseMax(floor);
  }
  return H;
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

// Fills gains and feedforward; returns false if a step's Hessian is not positive definite.
bool BackwardPass(const HybridProblem& problem, const Trajectory& trajectory,
                  const Linearization& lin, double lambda,
                  std::vector<std::vector<Matrix>>* gains,
                  std::vector<std::vector<Vector>>* feedforward, BackwardPassResult* out) {
  *out = BackwardPassResult();
  Vector Vx = lin.terminal_gradient;
  Matrix Vxx = lin.terminal_hessian;
  for (int j = problem.phase_count() - 1; j >= 0; --j) {
    const Phase& phase = problem.phases[j];
    const int m = phase.dynamics->control_size();
    const bool bounded = HasBounds(phase);
    const Vector lower = LowerBound(phase, m), upper = UpperBound(phase, m);
    auto& L = (*gains)[j];
    auto& l = (*feedforward)[j];
    L.resize(phase.steps);
    l.resize(phase.steps, Vector::Zero(m));
    for (int k = phase.steps - 1; k >= 0; --k) {
      const StepResult& s = lin.steps[j][k];
      const Vector Qx = s.cost_x + s.A.transpose() * Vx;
      const Vector Qu = s.cost_u + s.B.transpose() * Vx;
      const Matrix VxxA = Vxx * s.A;
      const Matrix Qxx = s.cost_xx + s.A.transpose() * VxxA;
      const Matrix Quu = s.cost_uu + s.B.transpose() * Vxx * s.B;
      const Matrix Qux = s.cost_ux + s.B.transpose() * VxxA;
      const Matrix H = RegularizedHessian(Quu, lambda);
      const Vector& u = trajectory.phases[j].u[k];
      if (bounded) {
        BoxQpResult qp;
        const Vector warm = l[k].size() == m ? l[k] : Vector::Zero(m);
        if (!SolveBoxQp(H, Qu, lower - u, upper - u, warm, &qp)) return false;
        l[k] = qp.x;
        L[k].setZero(m, Qux.cols());
        if (qp.free.any()) {
          std::vector<int> idx;
          for (int i = 0; i < m; ++i)
            if (qp.free[i]) idx.push_back(i);
          Matrix Qux_free(idx.size(), Qux.cols());
          for (size_t a = 0; a < idx.size(); ++a) Qux_free.row(a) = Qux.row(idx[a]);
          const Matrix L_free = -qp.free_factor.solve(Qux_free);
          for (size_t a = 0; a < idx.size(); ++a) L[k].row(idx[a]) = L_free.row(a);
          for (int i : idx) out->gradient_norm = std::max(out->gradient_norm, std::abs(Qu[i]));
        }
      } else {
        const Eigen::LLT<Matrix> factor(H);
        if (factor.info() != Eigen::Success) return false;
        l[k] = -factor.solve(Qu);
        L[k] = -factor.solve(Qux);
        out->gradient_norm = std::max(out->gradient_norm, Qu.cwiseAbs().maxCoeff());
      }
      out->dV1 += l[k].dot(Qu);
      out->dV2 += 0.5 * l[k].dot(Quu * l[k]);
      const Matrix LtQuu = L[k].transpose() * Quu;
      Vx = Qx + LtQuu * l[k] + L[k].transpose() * Qu + Qux.transpose() * l[k];
      Vxx = Qxx + LtQuu * L[k] + L[k].transpose() * Qux + Qux.transpose() * L[k];
      Vxx = 0.5 * (Vxx + Vxx.transpose());
    }
    if (j > 0) {  // Through the jump into phase j, (23)-(24).
      const Matrix& Gamma = lin.jump_jacobians[j - 1];
      Vx = lin.via_gradients[j - 1] + Gamma.transpose() * Vx;
      Vxx = lin.via_hessians[j - 1] + Gamma.transpose() * Vxx * Gamma;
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
  if (!(initial_regularization >= 0))
    return fail("initial_regularization", initial_regularization, ">= 0");
  if (!(regularization_factor > 1)) return fail("regularization_factor", regularization_factor, "> 1");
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
  return true;
}

const char* ToString(IlqrTermination termination) {
  switch (termination) {
    case IlqrTermination::kConvergence: return "CONVERGENCE";
    case IlqrTermination::kNoConvergence: return "NO_CONVERGENCE";
    case IlqrTermination::kFailure: return "FAILURE";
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

Vector IlqrSolution::Control(const HybridProblem& problem, int phase, int step,
                             const Vector& x) const {
  const PhaseTrajectory& pt = trajectory.phases.at(phase);
  const int k = std::clamp(step, 0, static_cast<int>(pt.u.size()) - 1);
  return ClampToBounds(problem.phases[phase], pt.u[k] + gains[phase][k] * (x - pt.x[k]));
}

HybridIlqr::HybridIlqr(const Integrator& integrator, const IlqrOptions& options)
    : options_(options),
      evaluator_(integrator, [&options] {
        std::string error;
        if (!options.IsValid(&error)) throw std::invalid_argument("iLQR options: " + error);
        return options.num_threads;
      }()) {}

IlqrSummary HybridIlqr::Solve(const HybridProblem& problem, const Controls* initial_controls,
                              IlqrSolution* solution) {
  const auto start = Clock::now();
  problem.Validate();
  IlqrSummary summary;
  Controls controls = initial_controls ? *initial_controls : NominalControls(problem);
  CheckControls(problem, controls);
  for (int j = 0; j < problem.phase_count(); ++j)
    for (auto& u : controls[j]) u = ClampToBounds(problem.phases[j], u);

  std::string error;
  Trajectory current;
  ++summary.num_rollouts;
  if (!evaluator_.Rollout(problem, controls, &current, &error)) {
    summary.termination = IlqrTermination::kFailure;
    summary.message = "initial rollout failed: " + error;
    summary.num_failed_rollouts = 1;
    summary.total_time = Seconds(start);
    return summary;
  }
  summary.initial_cost = summary.final_cost = current.cost.total();
  solution->gains.assign(problem.phase_count(), {});
  solution->feedforward.assign(problem.phase_count(), {});
  auto lin = std::make_shared<Linearization>();
  Regularization lambda(options_);
  bool need_linearization = true, small_change = false;
  auto finish_iteration = [&](const IlqrIteration& record) {
    summary.iterations.push_back(record);
    if (options_.callback) options_.callback(record);
    if (options_.log_to_stderr) {
      std::fprintf(stderr,
                   "  iLQR %3d  J %.10g  dJ %.3e  expected %.3e  alpha %.3g  lambda %.1e  "
                   "|Qu| %.2e  %.2fs\n",
                   record.iteration, record.cost, record.cost_change, record.expected_reduction,
                   record.step_size, record.regularization, record.gradient_norm,
                   record.linearization_time + record.backward_time + record.forward_time);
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
                         &solution->feedforward, &backward)) {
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
      summary.message = "backward pass: non-finite expected reduction " +
                        FormatNumber(record.expected_reduction);
      break;
    }

    const double scale = 1.0 + std::abs(J);
    if (small_change || record.expected_reduction < options_.expected_reduction_tolerance * scale) {
      summary.termination = IlqrTermination::kConvergence;
      summary.message = small_change ? "function tolerance reached" : "expected reduction below tolerance";
      finish_iteration(record);
      break;
    }
    if (iteration >= options_.max_iterations) {
      summary.termination = IlqrTermination::kNoConvergence;
      summary.message = "max_iterations reached";
      finish_iteration(record);
      break;
    }

    // Forward pass with backtracking on alpha.
    t0 = Clock::now();
    Trajectory trial;
    bool accepted = false;
    int failed_trials = 0;
    for (double alpha = 1.0; alpha >= options_.min_step_size * (1 - 1e-12);
         alpha *= options_.step_size_factor) {
      ++record.line_search_trials;
      ++summary.num_rollouts;
      const auto& gains = solution->gains;
      const auto& ff = solution->feedforward;
      const ControlLaw law = [&](int j, int k, const Vector& x) -> Vector {
        const PhaseTrajectory& pt = current.phases[j];
        return pt.u[k] + alpha * ff[j][k] + gains[j][k] * (x - pt.x[k]);
      };
      if (!evaluator_.Rollout(problem, law, &trial, &error)) {
        ++summary.num_failed_rollouts;
        ++failed_trials;
        continue;
      }
      const double actual = J - trial.cost.total();
      const double expected = -(alpha * backward.dV1 + alpha * alpha * backward.dV2);
      if (expected > 0 ? actual >= options_.acceptance_ratio * expected : actual > 0) {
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
      finish_iteration(record);
      summary.termination = IlqrTermination::kFailure;
      summary.message = "line search: all " + std::to_string(failed_trials) +
                        " trial rollouts failed; last: " + error;
      break;
    }

    if (accepted) {
      current = std::move(trial);
      need_linearization = true;
      lambda.Decrease();
      small_change = record.cost_change < options_.function_tolerance * std::abs(J);
    } else {
      lambda.Increase();
      if (lambda.exhausted()) {
        finish_iteration(record);
        // No decrease is possible. The trajectory is the best found (J only ever decreased);
        // with an adaptive integrator this is usually J's own noise, a few tolerances of J.
        summary.termination = IlqrTermination::kNoConvergence;
        summary.message = "line search found no decrease at maximum regularization (expected "
                          "reduction " + FormatNumber(record.expected_reduction) +
                          ", relative " + FormatNumber(record.expected_reduction / scale) + ")";
        break;
      }
    }
    finish_iteration(record);
  }
  summary.final_cost = current.cost.total();
  solution->trajectory = std::move(current);
  solution->linearization = lin;
  summary.total_time = Seconds(start);
  if (options_.log_to_stderr) std::fprintf(stderr, "  %s\n", summary.BriefReport().c_str());
  return summary;
}

}  // namespace multiphase
