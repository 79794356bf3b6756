// The linear switching system of Nakanishi, Radulescu & Vijayakumar (IROS 2013), Sec. IV-A,
// eqs. (31)-(33), Table I, Fig. 2 [PAPER; fully specified, see docs/models.md Sec. 1]:
//   xdot = A_i x + B u, A_i = [[0, 1], [-k_i, 0]], B = [0, 1]', k = (1, 2, 5) for modes 1..3;
//   jumps x+ = diag(1, 0.5) x- at T_1 and T_2;
//   J = (x(T_f) - xf*)' Q_Tf (x(T_f) - xf*) + sum_j Q_Tj (x1(T_j-) - x1j*)^2 + int R u^2 dt
//   (no factor 1/2), xf* = [-5, 0], x1j* = (2, 5), Q_Tf = diag(500, 500), Q_Tj = 500, R = 0.1,
//   x0 = 0, initial (T_1, T_2, T_f) = (1, 2, 3).
// The step length is not given in the paper; 0.01 s (ASSUMED) reproduces Table I's fixed-time
// rows with Euler (41.67 and 34.18 against the paper's 41.7 and 34.4).
#ifndef MULTIPHASE_MODELS_LINEAR_SWITCHING_H_
#define MULTIPHASE_MODELS_LINEAR_SWITCHING_H_

#include <array>

#include "hybrid/ilqr.h"
#include "hybrid/problem.h"
#include "integrators/autodiff.h"
#include "temporal/temporal_optimizer.h"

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

struct LinearSwitchingParameters {
  std::array<double, 3> stiffness = {1.0, 2.0, 5.0};          // k_1..k_3 [PAPER]
  std::array<double, 2> jump_diagonal = {1.0, 0.5};           // Gamma = diag(1, 0.5) [PAPER]
  Vector initial_state = Vector::Zero(2);                     // x0 [PAPER]
  std::array<double, 2> via_targets = {2.0, 5.0};             // x1,1*, x1,2* [PAPER]
  Vector final_target = (Vector(2) << -5.0, 0.0).finished();  // xf* [PAPER]
  double via_weight = 500.0;                                  // Q_Tj [PAPER]
  double final_weight = 500.0;                                // Q_Tf = diag(500, 500) [PAPER]
  double control_weight = 0.1;                                // R [PAPER]
  std::array<double, 3> durations = {1.0, 1.0, 1.0};          // (T_1, T_2, T_f) = (1, 2, 3) [PAPER]
  double step = 0.01;                                         // ASSUMED (not in the paper)

  // Throws std::invalid_argument naming the offending parameter.
  void Validate() const;
};

// The three-phase problem; each phase gets round(duration / step) steps (at least 1).
// The system: modes 1..3 (the oscillators k_1..k_3, indices 0..2), transitions 1 -> 2 and
// 2 -> 3 (indices 0, 1) with the jump Gamma and no guard (the paper switches at instants).
std::shared_ptr<const HybridSystem> MakeLinearSwitchingSystem(
    const LinearSwitchingParameters& parameters = {});
// The problem of Table I on that system: each mode once, in order, with the via points and the
// terminal target.
HybridProblem MakeLinearSwitchingProblem(const LinearSwitchingParameters& parameters = {});

// The solver settings of Table I (studies/table1_linear.cc, the convergence study's linear
// case, the tests, and Python through the bindings). Rows (2) and (4) are where the paper's
// descent stops, not optima, so its learning rate and stopping rule decide them; the paper
// gives neither (ASSUMED).
struct LinearSwitchingSolverSettings {
  LinearSwitchingSolverSettings();  // the values below

  // Every iLQR solve: the library's defaults.
  IlqrOptions ilqr;
  // The paper's descent (28): eta = 3e-3, stopped when an iteration lowers J by less than
  // 1e-6 J, at most 3000 iterations.
  TemporalOptions descent;
  // The Ceres L-BFGS refinement beside it: the library's defaults (at most 200 iterations; on
  // Euler it follows J* towards ever longer phases).
  TemporalOptions lbfgs;

  // `descent` (kGradientDescent) or `lbfgs` (kLbfgs) with `ilqr` as its inner iLQR (their own
  // `inner` is not read: set `ilqr`).
  TemporalOptions TimeOptimization(TemporalMethod method) const;
};

}  // namespace multiphase

#endif  // MULTIPHASE_MODELS_LINEAR_SWITCHING_H_
