// The linear switching system of Nakanishi, Radulescu & Vijayakumar (IROS 2013), Sec. IV-A,
// eqs. (31)-(33), Table I, Fig. 2 [PAPER; fully specified, see shared/MODELS.md Sec. 1]:
//   xdot = A_i x + B u, A_i = [[0, 1], [-k_i, 0]], B = [0, 1]', k = (1, 2, 5) for modes 1..3;
//   jumps x+ = diag(1, 0.5) x- at T_1 and T_2.
#ifndef MULTIPHASE_MODELS_LINEAR_SWITCHING_H_
#define MULTIPHASE_MODELS_LINEAR_SWITCHING_H_

#include "integrators/autodiff.h"

namespace multiphase {

// One mode: x1' = x2, x2' = -k x1 + u.
struct LinearOscillatorModel {
  double stiffness = 1.0;  // k_i

  template <typename T>
  void operator()(const T* x, const T* u, T* xdot) const {
    xdot[0] = x[1];
    xdot[1] = -stiffness * x[0] + u[0];
  }
};
using LinearOscillator = AutoDiffDynamics<LinearOscillatorModel, 2, 1>;

// The closed-form flow of one mode over time t with u held constant (k > 0).
Vector LinearOscillatorFlow(double stiffness, const Vector& x0, double u, double t);

}  // namespace multiphase

#endif  // MULTIPHASE_MODELS_LINEAR_SWITCHING_H_
