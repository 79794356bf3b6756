// The exact optimum of a linear-quadratic hybrid problem, by a Riccati recursion on closed-form
// step maps: the reference against which the iLQR and every integrator's answer are measured on
// the stiff test problems (models/servo_joint.h).
//
// The problem must be LQ: every phase's dynamics affine (f = A x + B u + c), every running cost
// quadratic in (x, u), every jump affine, every via-point and the terminal cost quadratic, no
// control bounds. Each is read off at the origin (value, gradient, Hessian) and checked at a
// second point; a part that is not affine or quadratic there throws std::invalid_argument.
//
// The step maps: with no integrator, the exact zero-order-hold discretization of the flow over
// h (the matrix exponential of the affine system) and of the running-cost integral (Van Loan's
// block exponential, Van Loan 1978, "Computing integrals involving the matrix exponential",
// IEEE TAC 23(3)); with an integrator, that integrator's own step map, read from one step with
// derivatives at the origin (an affine map for a fixed-step integrator on affine dynamics, and
// its cost exactly quadratic with the Hessian the integrator reports).
#ifndef MULTIPHASE_HYBRID_LQ_REFERENCE_H_
#define MULTIPHASE_HYBRID_LQ_REFERENCE_H_

#include <vector>

#include "hybrid/problem.h"
#include "hybrid/trajectory.h"
#include "integrators/integrator.h"

namespace multiphase {

struct LqReference {
  double cost = 0.0;  // J* (time costs w_j tau_j included)
  Controls controls;  // the optimal controls, per phase per step
};

// The exact discrete optimum: of the exact zero-order-hold problem when integrator is null, of
// integrator's discrete map otherwise. Throws std::invalid_argument if the problem is invalid,
// is not LQ (naming the part), has control bounds, or the Riccati recursion meets a Quu that is
// not positive definite (naming the phase and step).
LqReference SolveLqExactly(const HybridProblem& problem, Integrator* integrator = nullptr);

}  // namespace multiphase

#endif  // MULTIPHASE_HYBRID_LQ_REFERENCE_H_
