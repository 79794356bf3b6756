// The step through a switch, written once for every solver: the forward map with its via-point
// cost (rollout, linearization, the individual driver), the cost-to-go carried back through it
// (the iLQR's backward pass, the duration gradient's adjoint, the periodic gains), and a
// deviation carried forward (the closed-loop cycle map).
//
// At switch j, between phases j and j + 1, with the pre-jump state x- = x(T_j-):
//   x+ = Delta_j(x-),   its cost psi_j(x-),   Gamma_j = dDelta_j/dx at x-   (the paper's (2),
//   (18)); V_x- = psi_x + Gamma' V_x+,   V_xx- = psi_xx + Gamma' V_xx+ Gamma       ((23)-(24)); dx+
//   = Gamma dx-.
// A switch without a jump is the identity, one without a via cost costs nothing.
#ifndef MULTIPHASE_HYBRID_SWITCH_STEP_H_
#define MULTIPHASE_HYBRID_SWITCH_STEP_H_

#include <string>

#include "hybrid/problem.h"
#include "hybrid/rollout.h"

namespace multiphase {

// Switch j of `problem` at x_minus: x+ into x_plus (required; not x_minus itself), and when
// the pointers are not null psi_j(x-) into via_cost, Gamma_j into jump_jacobian, psi_x into
// via_gradient and psi_xx into via_hessian. The via cost is evaluated before the jump. Jumps
// and via costs are user code: a throw, a result whose size is not the interface's, or a
// non-finite x+ returns false with *error naming the switch (e.g. "switch 1 jump: ..." or
// "switch 1 via cost: ..."). No heap allocation once the outputs have their sizes.
bool StepThroughSwitch(const HybridProblem& problem, int j, const Vector& x_minus, Vector* x_plus,
                       double* via_cost, Matrix* jump_jacobian, Vector* via_gradient,
                       Matrix* via_hessian, std::string* error);

// The cost-to-go's gradient before switch j from the one after it, with Gamma_j and psi_j,x of
// `linearization`: Vx_minus = psi_x + Gamma' Vx_plus (for the duration gradient, the adjoint
// lambda- from lambda+). Vx_minus must not be Vx_plus. No allocation once it has its size.
void SwitchCostToGoGradient(const Linearization& linearization, int j, const Vector& Vx_plus,
                            Vector* Vx_minus);
// Its Hessian: Vxx_minus = psi_xx + Gamma' Vxx_plus Gamma, with Gamma' Vxx_plus in `scratch`.
// Vxx_minus must not be Vxx_plus. No allocation once the outputs have their sizes.
void SwitchCostToGoHessian(const Linearization& linearization, int j, const Matrix& Vxx_plus,
                           Matrix* Vxx_minus, Matrix* scratch);
// Deviations before switch j (the columns of dx_minus) carried through it: dx_plus = Gamma dx-.
void SwitchTangent(const Linearization& linearization, int j, const Matrix& dx_minus,
                   Matrix* dx_plus);

// A point cost (a via cost, or with which_switch = -1 the terminal cost) called as user code:
// its value, and its gradient and Hessian when not null. A throw or a wrongly sized result
// returns false with *error naming it ("switch 1 via cost: ..." or "terminal cost: ..."; the
// message is built only on failure).
bool EvaluatePointCost(const PointCost& cost, int which_switch, const Vector& x, double* value,
                       Vector* gradient, Matrix* hessian, std::string* error);

}  // namespace multiphase

#endif  // MULTIPHASE_HYBRID_SWITCH_STEP_H_
