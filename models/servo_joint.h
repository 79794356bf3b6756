// A stiff test problem of the project's own design (not from the paper): a load on a spring of
// variable stiffness, driven by a fast first-order position servo, in the spirit of the
// variable-stiffness actuators of the paper's brachiation and hopper models.
//   state (m, q, v): servo position, load position, load velocity; control u: servo command
//   m' = alpha (u - m),  q' = v,  v' = k_j (m - q) - c v
// Phase j = 0, 1 differs in the spring stiffness k_j. The servo bandwidth alpha sets the
// stiffness of a step: the fast eigenvalue is -alpha, so alpha h is what the explicit steps'
// stability bounds (euler 2, rk4 2.785) are measured against. Everything is linear and the
// costs are quadratic, so the exact zero-order-hold optimum is known (hybrid/lq_reference.h).
//   J = sum over phases of int (w_u u^2 + w_v v^2 + w_e k_j (m - q)^2) dt
//       + w_via (q(T_1-) - q_via)^2 + w_f ((q(T_f) - q_f)^2 + v(T_f)^2)
// All values are ASSUMED (chosen for a well-posed problem with an O(1) optimum).
#ifndef MULTIPHASE_MODELS_SERVO_JOINT_H_
#define MULTIPHASE_MODELS_SERVO_JOINT_H_

#include <array>
#include <memory>

#include "hybrid/problem.h"
#include "integrators/autodiff.h"

namespace multiphase {

struct ServoJointModel {
  double servo_bandwidth = 100.0;  // alpha [1/s]
  double stiffness = 25.0;         // k_j [1/s^2]
  double damping = 1.0;            // c [1/s]

  template <typename T>
  void operator()(const T* x, const T* u, T* xdot) const {
    xdot[0] = servo_bandwidth * (u[0] - x[0]);
    xdot[1] = x[2];
    xdot[2] = stiffness * (x[0] - x[1]) - damping * x[2];
  }
};
using ServoJoint = AutoDiffDynamics<ServoJointModel, 3, 1>;

struct ServoJointParameters {
  double servo_bandwidth = 100.0;                   // alpha [1/s]: the stiffness knob
  std::array<double, 2> stiffness = {25, 100};      // k_0, k_1 [1/s^2]
  double damping = 1.0;                             // c [1/s]
  double control_weight = 0.1;                      // w_u
  double velocity_weight = 0.01;                    // w_v
  double energy_weight = 0.1;                       // w_e (on k_j (m - q)^2)
  double via_target = 1.0, via_weight = 100.0;      // q_via, w_via
  double final_target = 0.0, final_weight = 100.0;  // q_f, w_f
  double phase_duration = 1.0;                      // tau_0 = tau_1 [s]
  int steps_per_phase = 100;                        // h = tau / steps

  // Throws std::invalid_argument naming the offending parameter.
  void Validate() const;
};

// Two modes (k_0, k_1) and the transition between them (no jump: the servo and the load keep
// their states), and the two-phase problem on it from rest at the origin.
HybridProblem MakeServoJointProblem(const ServoJointParameters& parameters = {});

}  // namespace multiphase

#endif  // MULTIPHASE_MODELS_SERVO_JOINT_H_
