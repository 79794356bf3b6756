// The equations of one step on s in [0, 1] (see integrator.h), as CVODES integrates them
// (cvodes_integrator.cc) and the tests' Boost.Odeint reference does
// (tests/integrators/odeint_reference.h); euler, rk4 and the Radau IIA steps differentiate their
// own discrete maps in closed form instead (explicit_integrators.h, implicit_integrators.h):
//   dx/ds  = h f(x, u)                         x(0) = x_k
//   dq/ds  = h l(x, u)                         q(0) = 0       (q(1) = c_k)
// and their forward sensitivities to the parameters p = (x_k, u_k, h), P = n + m + 1:
//   dS/ds  = h fx S + [0 | h fu | f]           S(0) = [I | 0 | 0]   (n x P)
//   dqS/ds = h lx' S + [0 | h lu' | l]         qS(0) = 0            (1 x P)
// so that S(1) = [A | B | F_h] and qS(1) = [cost_x' | cost_u' | cost_h].
#ifndef MULTIPHASE_INTEGRATORS_STEP_EQUATIONS_H_
#define MULTIPHASE_INTEGRATORS_STEP_EQUATIONS_H_

#include "integrators/dynamics.h"

namespace multiphase {

class StepEquations {
 public:
  StepEquations(const Dynamics& dynamics, const RunningCost* running_cost, const Vector& u,
                double h);

  int state_size() const { return n_; }
  int control_size() const { return m_; }
  int parameter_count() const { return n_ + m_ + 1; }

  // The states are views (CVODES passes its own memory, without a copy) and so is dx/ds,
  // which is written in place.
  // dx/ds at x (dx has n entries).
  void StateRhs(const ConstVectorRef& x, Eigen::Ref<Vector> dx) const;
  // dq/ds at x.
  double CostRhs(const ConstVectorRef& x) const;
  // dS/ds at (x, S).
  void SensitivityRhs(const ConstVectorRef& x, const Matrix& S, Matrix* dS) const;
  // dqS/ds at (x, S).
  void CostSensitivityRhs(const ConstVectorRef& x, const Matrix& S, Eigen::RowVectorXd* dqS) const;
  // d(dx/ds)/dx = h fx, the Jacobian of Rhs for implicit methods (n x n, written in place).
  void RhsJacobian(const ConstVectorRef& x, Eigen::Ref<Matrix> jacobian) const;

  // Initial sensitivities [I | 0 | 0].
  Matrix InitialSensitivities() const;

 private:
  const Dynamics& dynamics_;
  const RunningCost* running_cost_;
  const Vector& u_;
  const double h_;
  const int n_, m_;
  // Scratch, reused across calls: the models' outputs, preallocated.
  mutable Vector f_, lx_, lu_;
  mutable Matrix fx_, fu_;
};

}  // namespace multiphase

#endif  // MULTIPHASE_INTEGRATORS_STEP_EQUATIONS_H_
