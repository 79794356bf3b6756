// The exact gradient of the optimal cost with respect to the phase durations (docs/models.md
// Sec. 5; the paper does not say how it computes grad_beta J).
//
// At a converged inner solution the envelope theorem makes dJ*/dh_j equal to the partial
// derivative at fixed controls, which the discrete adjoint of the rollout actually used gives:
//   lambda_N = phi_x;   lambda_k = c_x,k + A_k' lambda_{k+1};   lambda- = psi_x + Gamma' lambda+,
//   dJ/dh_j = sum over the steps of phase j of (c_h,k + lambda_{k+1}' F_h,k),
//   dJ/dtau_j = dJ/dh_j / n_j + w_j        (h_j = tau_j / n_j; w_j the time cost).
// F_h and c_h come from the same integrator as the rollout (for CVODES, from the sensitivity
// solve), so the gradient is that of the discrete problem that was optimized.
// It rests on the modes being time-invariant (integrators/dynamics.h): a longer phase j shifts
// the later phases in time without changing their flows, so only phase j's steps change.
#ifndef MULTIPHASE_TEMPORAL_DURATION_GRADIENT_H_
#define MULTIPHASE_TEMPORAL_DURATION_GRADIENT_H_

#include "hybrid/problem.h"
#include "hybrid/rollout.h"

namespace multiphase {

struct DurationGradient {
  Vector step;      // dJ/dh_j
  Vector duration;  // dJ/dtau_j
};

// At a trajectory of `problem` with its linearization (e.g. IlqrSolution::linearization).
DurationGradient ComputeDurationGradient(const HybridProblem& problem,
                                         const Linearization& linearization);

}  // namespace multiphase

#endif  // MULTIPHASE_TEMPORAL_DURATION_GRADIENT_H_
