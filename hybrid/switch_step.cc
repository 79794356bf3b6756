#include "hybrid/switch_step.h"

#include <exception>

#include "core/validation.h"

namespace multiphase {

bool EvaluatePointCost(const PointCost& cost, int which_switch, const Vector& x, double* value,
                       Vector* gradient, Matrix* hessian, std::string* error) {
  const int n = cost.state_size();
  if (gradient) gradient->resize(n);  // preallocated outputs: no-ops once sized
  if (hessian) hessian->resize(n, n);
  try {
    cost.Evaluate(x, value, gradient, hessian);
    if (gradient && gradient->size() != n) {
      CheckSize("PointCost::Evaluate: gradient", gradient->size(), n);
    }
    if (hessian && (hessian->rows() != n || hessian->cols() != n)) {
      CheckSize("PointCost::Evaluate: Hessian", *hessian, n, n);
    }
  } catch (const std::exception& e) {
    *error = (which_switch < 0 ? std::string("terminal cost")
                               : "switch " + std::to_string(which_switch) + " via cost") +
             ": " + e.what();
    return false;
  }
  return true;
}

namespace {

// x+ = Delta_j(x-), and Gamma_j when jacobian is not null.
bool Jump(const HybridProblem& problem, int j, const Vector& x_minus, Vector* x_plus,
          Matrix* jacobian, std::string* error) {
  const auto label = [j] { return "switch " + std::to_string(j) + " jump"; };
  problem.switches.at(j);  // std::out_of_range on a bad index
  const JumpMap* jump = problem.jump(j);
  if (!jump) {
    *x_plus = x_minus;
    if (jacobian) jacobian->setIdentity(x_minus.size(), x_minus.size());
    return true;
  }
  SizeJumpOutput(*jump, x_plus, jacobian);
  try {
    jump->Evaluate(x_minus, x_plus, jacobian);
    if (x_plus->size() != jump->output_size()) {
      CheckSize("JumpMap::Evaluate: x_plus", x_plus->size(), jump->output_size());
    }
    if (jacobian &&
        (jacobian->rows() != jump->output_size() || jacobian->cols() != jump->input_size())) {
      CheckSize("JumpMap::Evaluate: Jacobian", *jacobian, jump->output_size(), jump->input_size());
    }
  } catch (const std::exception& e) {
    *error = label() + ": " + e.what();
    return false;
  }
  if (!x_plus->allFinite()) {
    *error = label() + ": non-finite state after the jump " + FormatVector(*x_plus) +
             " from x- = " + FormatVector(x_minus);
    return false;
  }
  return true;
}

}  // namespace

bool StepThroughSwitch(const HybridProblem& problem, int j, const Vector& x_minus, Vector* x_plus,
                       double* via_cost, Matrix* jump_jacobian, Vector* via_gradient,
                       Matrix* via_hessian, std::string* error) {
  const PointCost* via = problem.switches.at(j).via_cost.get();
  const Eigen::Index n = x_minus.size();
  if (via) {
    if (via_cost || via_gradient || via_hessian) {
      double value = 0.0;
      if (!EvaluatePointCost(*via, j, x_minus, &value, via_gradient, via_hessian, error)) {
        return false;
      }
      if (via_cost) *via_cost = value;
    }
  } else {
    if (via_cost) *via_cost = 0.0;
    if (via_gradient) via_gradient->setZero(n);
    if (via_hessian) via_hessian->setZero(n, n);
  }
  return Jump(problem, j, x_minus, x_plus, jump_jacobian, error);
}

// The products are written as the backward pass always wrote them (psi first, then the
// product added without a temporary), so that every caller gets the same bits.
void SwitchCostToGoGradient(const Linearization& linearization, int j, const Vector& Vx_plus,
                            Vector* Vx_minus) {
  *Vx_minus = linearization.via_gradients[j];
  Vx_minus->noalias() += linearization.jump_jacobians[j].transpose() * Vx_plus;
}

void SwitchCostToGoHessian(const Linearization& linearization, int j, const Matrix& Vxx_plus,
                           Matrix* Vxx_minus, Matrix* scratch) {
  const Matrix& Gamma = linearization.jump_jacobians[j];
  scratch->noalias() = Gamma.transpose() * Vxx_plus;
  *Vxx_minus = linearization.via_hessians[j];
  Vxx_minus->noalias() += *scratch * Gamma;
}

void SwitchTangent(const Linearization& linearization, int j, const Matrix& dx_minus,
                   Matrix* dx_plus) {
  dx_plus->noalias() = linearization.jump_jacobians[j] * dx_minus;
}

}  // namespace multiphase
