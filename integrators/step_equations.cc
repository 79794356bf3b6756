#include "integrators/step_equations.h"

#include "integrators/validation.h"

namespace multiphase {

StepEquations::StepEquations(const Dynamics& dynamics, const RunningCost* running_cost,
                             const Vector& u, double h)
    : dynamics_(dynamics),
      running_cost_(running_cost),
      u_(u),
      h_(h),
      n_(dynamics.state_size()),
      m_(dynamics.control_size()) {}

void StepEquations::StateRhs(const ConstVectorRef& x, Eigen::Ref<Vector> dx) const {
  SizeDynamicsOutput(n_, m_, &f_, nullptr, nullptr);  // preallocated: no-ops once sized
  dynamics_.Evaluate(x, u_, &f_, nullptr, nullptr);
  CheckDynamicsOutput(dynamics_, &f_, nullptr, nullptr);
  dx = h_ * f_;
}

double StepEquations::CostRhs(const ConstVectorRef& x) const {
  if (running_cost_ == nullptr) return 0.0;
  double l = 0.0;
  running_cost_->Evaluate(x, u_, &l, nullptr, nullptr, nullptr, nullptr, nullptr);
  return h_ * l;
}

void StepEquations::SensitivityRhs(const ConstVectorRef& x, const Matrix& S, Matrix* dS) const {
  SizeDynamicsOutput(n_, m_, &f_, &fx_, &fu_);
  dynamics_.Evaluate(x, u_, &f_, &fx_, &fu_);
  CheckDynamicsOutput(dynamics_, &f_, &fx_, &fu_);
  dS->noalias() = h_ * fx_ * S;
  dS->middleCols(n_, m_) += h_ * fu_;
  dS->col(n_ + m_) += f_;
}

void StepEquations::CostSensitivityRhs(const ConstVectorRef& x, const Matrix& S,
                                       Eigen::RowVectorXd* dqS) const {
  dqS->setZero(parameter_count());
  if (running_cost_ == nullptr) return;
  double l = 0.0;
  SizeRunningCostOutput(n_, m_, &lx_, &lu_, nullptr, nullptr, nullptr);
  running_cost_->Evaluate(x, u_, &l, &lx_, &lu_, nullptr, nullptr, nullptr);
  CheckRunningCostOutput(*running_cost_, &lx_, &lu_, nullptr, nullptr, nullptr);
  dqS->noalias() = h_ * lx_.transpose() * S;
  dqS->segment(n_, m_) += h_ * lu_.transpose();
  (*dqS)(n_ + m_) += l;
}

void StepEquations::RhsJacobian(const ConstVectorRef& x, Eigen::Ref<Matrix> jacobian) const {
  SizeDynamicsOutput(n_, m_, &f_, &fx_, nullptr);
  dynamics_.Evaluate(x, u_, &f_, &fx_, nullptr);
  CheckDynamicsOutput(dynamics_, &f_, &fx_, nullptr);
  jacobian = h_ * fx_;
}

Matrix StepEquations::InitialSensitivities() const {
  Matrix S = Matrix::Zero(n_, parameter_count());
  S.leftCols(n_).setIdentity();
  return S;
}

}  // namespace multiphase
