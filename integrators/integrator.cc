#include "integrators/integrator.h"

#include <cmath>
#include <exception>
#include <stdexcept>
#include <string>

#include "integrators/validation.h"

namespace multiphase {

bool IntegratorOptions::IsValid(std::string* error) const {
  // CVODES stops with CV_TOO_MUCH_ACC once rtol nears the unit roundoff (2.2e-16); 1e-15
  // leaves it a margin of a few roundoffs.
  if (!(rtol >= kMinRelativeTolerance && rtol < 1.0)) {
    *error = "rtol = " + FormatNumber(rtol) + ": must be in [" +
             FormatNumber(kMinRelativeTolerance) + ", 1)";
    return false;
  }
  if (!(atol > 0.0) || !std::isfinite(atol)) {
    *error = "atol = " + FormatNumber(atol) + ": must be > 0 and finite";
    return false;
  }
  if (max_internal_steps <= 0) {
    *error = "max_internal_steps = " + std::to_string(max_internal_steps) + ": must be > 0";
    return false;
  }
  if (substeps < 1) {
    *error = "substeps = " + std::to_string(substeps) + ": must be >= 1";
    return false;
  }
  if (!(substep_growth >= 1.0) || !std::isfinite(std::pow(substep_growth, substeps))) {
    *error = "substep_growth = " + FormatNumber(substep_growth) +
             ": must be >= 1, with substep_growth^substeps finite (substeps = " +
             std::to_string(substeps) + ")";
    return false;
  }
  return true;
}

Integrator::Integrator(int substeps, double substep_growth)
    : substeps_(substeps), substep_growth_(substep_growth) {
  IntegratorOptions options;
  options.substeps = substeps;
  options.substep_growth = substep_growth;
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument(error);
  // Sub-step j: h r^j (r - 1) / (r^k - 1), written as r^j / sum_i r^i (also for r = 1).
  double sum = 0.0;
  for (int j = 0; j < substeps; ++j) sum += std::pow(substep_growth, j);
  substep_fractions_.resize(substeps);
  for (int j = 0; j < substeps; ++j) substep_fractions_[j] = std::pow(substep_growth, j) / sum;
}

IntegratorOptions Integrator::SubstepOptions() const {
  IntegratorOptions options;
  options.substeps = substeps_;
  options.substep_growth = substep_growth_;
  return options;
}

namespace {

// Every entry of A finite: a * 0 is 0 for finite a and NaN for an infinite or NaN one, so the
// sum is 0 exactly when all are. A vectorized sum, where Eigen's allFinite() compares entry by
// entry, for the large outputs; the smaller ones keep allFinite(), cheaper than a sum for a few
// entries (docs/performance.md).
bool AllFinite(const StepResult& r, StepOutput output) {
  if (!std::isfinite(r.cost) || !r.x_next.allFinite()) return false;
  if (output == StepOutput::kValue) return true;
  return (r.A.array() * 0.0).sum() == 0.0 && r.B.allFinite() && r.F_h.allFinite() &&
         r.cost_x.allFinite() && r.cost_u.allFinite() && std::isfinite(r.cost_h);
}

}  // namespace

bool Integrator::Step(const Dynamics& dynamics, const RunningCost* running_cost, const Vector& x,
                      const Vector& u, double h, StepOutput output, StepResult* result) {
  const int n = dynamics.state_size();
  const int m = dynamics.control_size();
  // Cheap tests first: the messages (strings) are built only when a check fails, since this
  // runs on every step of every rollout.
  if (x.size() != n) CheckSize("state x", x.size(), n);
  if (u.size() != m) CheckSize("control u", u.size(), m);
  if (running_cost != nullptr &&
      (running_cost->state_size() != n || running_cost->control_size() != m)) {
    CheckSize("running cost state size", running_cost->state_size(), n);
    CheckSize("running cost control size", running_cost->control_size(), m);
  }
  if (!x.allFinite()) CheckFinite("state x", x);
  if (!u.allFinite()) CheckFinite("control u", u);
  if (!(h > 0.0) || !std::isfinite(h)) CheckPositive("step length h", h);
  if (substeps_ == 1) return StepOnce(dynamics, running_cost, x, u, h, output, result);
  return StepComposed(dynamics, running_cost, x, u, h, output, result);
}

bool Integrator::StepOnce(const Dynamics& dynamics, const RunningCost* running_cost,
                          const Vector& x, const Vector& u, double h, StepOutput output,
                          StepResult* result) {
  const int n = dynamics.state_size();
  const int m = dynamics.control_size();
  result->ok = true;
  result->message.clear();
  // The one place where an exception from the model (dynamics or running cost, a wrongly sized
  // output included) becomes a failed step with its message, as CVODES's callbacks already do,
  // so that a solve ends with FAILURE on every integrator (and no exception leaves a thread).
  bool ok = false;
  try {
    ok = DoStep(dynamics, running_cost, x, u, h, output, result);
  } catch (const std::exception& e) {
    result->ok = false;
    result->message = name() + ": " + e.what();
    return false;
  }
  if (!ok) {
    result->ok = false;
    if (result->message.empty()) result->message = name() + ": step failed";
    // A NaN in the model's own output at the step's start is the likely cause: name it.
    const std::string model = DescribeNonFiniteDynamics(dynamics, x, u);
    if (!model.empty()) result->message += "; " + model;
    return false;
  }
  if (!AllFinite(*result, output)) {
    result->ok = false;
    result->message = name() + ": non-finite result of a step of length " + FormatNumber(h) +
                      " from x = " + FormatVector(x) + ", u = " + FormatVector(u);
    const std::string model = DescribeNonFiniteDynamics(dynamics, x, u);
    if (!model.empty()) result->message += "; " + model;
    return false;
  }
  if (running_cost == nullptr) {  // Exactly zero, whatever an adaptive quadrature returned.
    result->cost = 0.0;
    if (output == StepOutput::kDerivatives) {
      result->cost_x.setZero(n);
      result->cost_u.setZero(m);
      result->cost_h = 0.0;
    }
  }
  if (output == StepOutput::kDerivatives) {
    if (running_cost != nullptr && !fills_cost_hessians()) {
      double l = 0.0;
      try {
        SizeRunningCostOutput(n, m, nullptr, nullptr, &result->cost_xx, &result->cost_ux,
                              &result->cost_uu);
        running_cost->Evaluate(x, u, &l, nullptr, nullptr, &result->cost_xx, &result->cost_ux,
                               &result->cost_uu);
        CheckRunningCostOutput(*running_cost, nullptr, nullptr, &result->cost_xx, &result->cost_ux,
                               &result->cost_uu);
      } catch (const std::exception& e) {
        result->ok = false;
        result->message = name() + ": " + e.what();
        return false;
      }
      result->cost_xx *= h;
      result->cost_ux *= h;
      result->cost_uu *= h;
    } else if (running_cost == nullptr) {
      result->cost_xx.setZero(n, n);
      result->cost_ux.setZero(m, n);
      result->cost_uu.setZero(m, m);
    }
  }
  return true;
}

bool Integrator::StepComposed(const Dynamics& dynamics, const RunningCost* running_cost,
                              const Vector& x, const Vector& u, double h, StepOutput output,
                              StepResult* result) {
  const int n = dynamics.state_size(), m = dynamics.control_size(), k = substeps_;
  const bool derivatives = output == StepOutput::kDerivatives;
  // Sub-step j maps x_j to x_{j+1} = F(x_j, u, w_j h), w_j = substep_fractions_[j].
  // S = dx_j/d(x, u, h) (n x (n + m + 1)) follows S <- A_j S + [0 | B_j | w_j F_h,j]; the cost's
  // gradient gains c_j's along S, and its Gauss-Newton Hessian T' H_j T with T = d(x_j, u)/d(x, u)
  // = [S_x S_u; 0 I]: the composition of exact models is exact (affine sub-steps compose to an
  // affine step).
  sub_x_ = x;
  double cost = 0.0;
  if (derivatives) {
    sensitivity_.setZero(n, n + m + 1);
    sensitivity_.leftCols(n).setIdentity();
    cost_gradient_.setZero(n + m + 1);
    cost_hessian_.setZero(n + m, n + m);
    chain_.setZero(n + m, n + m);
    chain_.bottomRightCorner(m, m).setIdentity();
    chain_hessian_.resize(n + m, n + m);
    next_sensitivity_.resize(n, n + m + 1);
  }
  // Equal sub-steps as h / k (not (1 / k) h): the same numbers to the bit as before growth.
  const bool equal = substep_growth_ == 1.0;
  for (int j = 0; j < k; ++j) {
    const double w = substep_fractions_[j];
    const double sub_h = equal ? h / k : w * h;
    if (!StepOnce(dynamics, running_cost, sub_x_, u, sub_h, output, &sub_step_)) {
      result->ok = false;
      result->message = "sub-step " + std::to_string(j + 1) + " of " + std::to_string(k) + ": " +
                        sub_step_.message;
      return false;
    }
    cost += sub_step_.cost;
    if (derivatives) {
      const StepResult& r = sub_step_;
      cost_gradient_.noalias() += sensitivity_.topRows(n).transpose() * r.cost_x;
      cost_gradient_.segment(n, m) += r.cost_u;
      cost_gradient_[n + m] += equal ? r.cost_h / k : w * r.cost_h;
      chain_.topRows(n) = sensitivity_.leftCols(n + m);
      chain_hessian_.topLeftCorner(n, n) = r.cost_xx;
      chain_hessian_.bottomLeftCorner(m, n) = r.cost_ux;
      chain_hessian_.topRightCorner(n, m) = r.cost_ux.transpose();
      chain_hessian_.bottomRightCorner(m, m) = r.cost_uu;
      cost_hessian_.noalias() += chain_.transpose() * chain_hessian_ * chain_;
      // S's update last: the cost terms above use S at the sub-step's start.
      next_sensitivity_.leftCols(n + m).noalias() = r.A * sensitivity_.leftCols(n + m);
      next_sensitivity_.col(n + m).noalias() = r.A * sensitivity_.col(n + m);
      if (equal) {
        next_sensitivity_.col(n + m) += r.F_h / k;
      } else {
        next_sensitivity_.col(n + m) += w * r.F_h;
      }
      sensitivity_.swap(next_sensitivity_);
      sensitivity_.middleCols(n, m) += r.B;
    }
    sub_x_.swap(sub_step_.x_next);
  }
  result->ok = true;
  result->message.clear();
  result->x_next = sub_x_;
  result->cost = cost;
  if (derivatives) {
    result->A = sensitivity_.leftCols(n);
    result->B = sensitivity_.middleCols(n, m);
    result->F_h = sensitivity_.col(n + m);
    result->cost_x = cost_gradient_.head(n);
    result->cost_u = cost_gradient_.segment(n, m);
    result->cost_h = cost_gradient_[n + m];
    result->cost_xx = cost_hessian_.topLeftCorner(n, n);
    result->cost_ux = cost_hessian_.bottomLeftCorner(m, n);
    result->cost_uu = cost_hessian_.bottomRightCorner(m, m);
  }
  if (!AllFinite(*result, output)) {
    result->ok = false;
    result->message = name() + ": non-finite result of " + std::to_string(k) +
                      " sub-steps of a step of length " + FormatNumber(h) +
                      " from x = " + FormatVector(x) + ", u = " + FormatVector(u);
    return false;
  }
  return true;
}

}  // namespace multiphase
