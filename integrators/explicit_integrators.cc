#include "integrators/explicit_integrators.h"

namespace multiphase {

std::unique_ptr<Integrator> EulerIntegrator::Clone() const {
  return std::make_unique<EulerIntegrator>();
}

bool EulerIntegrator::DoStep(const Dynamics& dynamics, const RunningCost* running_cost,
                             const Vector& x, const Vector& u, double h, StepOutput output,
                             StepResult* result) {
  if (output == StepOutput::kValue) {
    dynamics.Evaluate(x, u, &f_, nullptr, nullptr);
    result->x_next = x + h * f_;
    double l = 0.0;
    if (running_cost) {
      running_cost->Evaluate(x, u, &l, nullptr, nullptr, nullptr, nullptr, nullptr);
    }
    result->cost = h * l;
    return true;
  }
  dynamics.Evaluate(x, u, &f_, &fx_, &fu_);
  result->x_next = x + h * f_;
  result->A = h * fx_;
  result->A.diagonal().array() += 1.0;
  result->B = h * fu_;
  result->F_h = f_;
  if (running_cost) {
    double l = 0.0;
    running_cost->Evaluate(x, u, &l, &lx_, &lu_, &result->cost_xx, &result->cost_ux,
                           &result->cost_uu);
    result->cost = h * l;
    result->cost_x = h * lx_;
    result->cost_u = h * lu_;
    result->cost_h = l;
    result->cost_xx *= h;
    result->cost_ux *= h;
    result->cost_uu *= h;
  }  // else Integrator::Step zeroes the cost terms.
  return true;
}

std::unique_ptr<Integrator> Rk4Integrator::Clone() const {
  return std::make_unique<Rk4Integrator>();
}

bool Rk4Integrator::DoStep(const Dynamics& dynamics, const RunningCost* running_cost,
                           const Vector& x, const Vector& u, double h, StepOutput output,
                           StepResult* result) {
  const bool derivatives = output == StepOutput::kDerivatives;
  const int n = static_cast<int>(x.size()), m = static_cast<int>(u.size()), p = n + m + 1;
  // Odeint's classic RK4 tableau, with the step ds = 1 of the normalized step.
  constexpr double kB[4] = {1.0 / 6.0, 1.0 / 3.0, 1.0 / 3.0, 1.0 / 6.0};
  constexpr double kA[4] = {0.0, 0.5, 0.5, 1.0};  // stage i starts at x + kA[i] k_{i-1}

  double cost = 0.0;
  result->x_next = x;
  if (derivatives) {
    // sensitivity_ accumulates S(1) = [A | B | F_h]; S_ is the current stage's S_i.
    sensitivity_.setZero(n, p);
    sensitivity_.leftCols(n).setIdentity();
    S_ = sensitivity_;
    cost_sensitivity_.setZero(p);
  }
  for (int i = 0; i < 4; ++i) {
    const Vector& xi = i == 0 ? x : stage_x_;
    double l = 0.0;
    if (!derivatives) {
      dynamics.Evaluate(xi, u, &f_, nullptr, nullptr);
      if (running_cost) {
        running_cost->Evaluate(xi, u, &l, nullptr, nullptr, nullptr, nullptr, nullptr);
      }
    } else {
      dynamics.Evaluate(xi, u, &f_, &fx_, &fu_);
      if (running_cost) {
        // The cost Hessian of the backward pass is h times that of l at (x_k, u_k): stage 1.
        if (i == 0) {
          running_cost->Evaluate(xi, u, &l, &lx_, &lu_, &result->cost_xx, &result->cost_ux,
                                 &result->cost_uu);
          result->cost_xx *= h;
          result->cost_ux *= h;
          result->cost_uu *= h;
        } else {
          running_cost->Evaluate(xi, u, &l, &lx_, &lu_, nullptr, nullptr, nullptr);
        }
      }
      // K_i = dk_i/dp = h fx S_i + [0 | h fu | f]; at stage 1, S_1 = [I | 0 | 0].
      if (i == 0) {
        K_.resize(n, p);
        K_.leftCols(n) = h * fx_;
        K_.middleCols(n, m) = h * fu_;
        K_.col(n + m) = f_;
      } else {
        K_.noalias() = h * fx_ * S_;
        K_.middleCols(n, m) += h * fu_;
        K_.col(n + m) += f_;
      }
      if (running_cost) {
        stage_cost_sensitivity_.noalias() = h * S_.transpose() * lx_;
        stage_cost_sensitivity_.segment(n, m) += h * lu_;
        stage_cost_sensitivity_[n + m] += l;
        cost_sensitivity_ += kB[i] * stage_cost_sensitivity_;
      }
      sensitivity_ += kB[i] * K_;
      if (i < 3) {  // S_{i+1} = [I | 0 | 0] + a K_i
        S_ = kA[i + 1] * K_;
        S_.leftCols(n).diagonal().array() += 1.0;
      }
    }
    k_ = h * f_;
    result->x_next += kB[i] * k_;
    cost += kB[i] * (h * l);
    if (i < 3) stage_x_ = x + kA[i + 1] * k_;
  }
  result->cost = cost;
  if (derivatives) {
    result->A = sensitivity_.leftCols(n);
    result->B = sensitivity_.middleCols(n, m);
    result->F_h = sensitivity_.col(n + m);
    if (running_cost) {
      result->cost_x = cost_sensitivity_.head(n);
      result->cost_u = cost_sensitivity_.segment(n, m);
      result->cost_h = cost_sensitivity_[n + m];
    }
  }
  return true;
}

}  // namespace multiphase
