// Small nonlinear models for tests and benchmarks (not from the paper).
//   DampedPendulum (n = 2, m = 1):  th'' = -(g/l) sin th - c th' + u / (m l^2).
//   CoupledPendula (n = 8, m = 2):  four pendula in a row joined by torsion springs, torques on
//     the first and the last; the size of the brachiation model, for benchmarks.
#ifndef MULTIPHASE_MODELS_TEST_MODELS_H_
#define MULTIPHASE_MODELS_TEST_MODELS_H_

#include <cmath>

#include "integrators/autodiff.h"

namespace multiphase {

struct DampedPendulumModel {
  double gravity_over_length = 9.81;
  double damping = 0.1;
  double inverse_inertia = 1.0;

  template <typename T>
  void operator()(const T* x, const T* u, T* xdot) const {
    using std::sin;
    xdot[0] = x[1];
    xdot[1] = -gravity_over_length * sin(x[0]) - damping * x[1] + inverse_inertia * u[0];
  }
};
using DampedPendulum = AutoDiffDynamics<DampedPendulumModel, 2, 1>;

struct CoupledPendulaModel {
  double gravity_over_length = 9.81;
  double coupling = 4.0;
  double damping = 0.05;

  template <typename T>
  void operator()(const T* x, const T* u, T* xdot) const {
    using std::sin;
    constexpr int kPendula = 4;
    for (int i = 0; i < kPendula; ++i) {
      T acceleration = -gravity_over_length * sin(x[i]) - damping * x[kPendula + i];
      if (i > 0) acceleration += coupling * sin(x[i - 1] - x[i]);
      if (i + 1 < kPendula) acceleration += coupling * sin(x[i + 1] - x[i]);
      xdot[i] = x[kPendula + i];
      xdot[kPendula + i] = acceleration;
    }
    xdot[kPendula] += u[0];
    xdot[2 * kPendula - 1] += u[1];
  }
};
using CoupledPendula = AutoDiffDynamics<CoupledPendulaModel, 8, 2>;

}  // namespace multiphase

#endif  // MULTIPHASE_MODELS_TEST_MODELS_H_
