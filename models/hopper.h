// One-legged hopper with a variable-stiffness hip and leg: Nakanishi, Radulescu & Vijayakumar,
// "Spatio-temporal Optimization of Multi-phase Movements" (IROS 2013), Sec. IV-C, eqs.
// (40)-(46), Table II; equations, derivations and parameters as in docs/models.md Sec. 3.
//
// Notation. q = [x, y, th, phi, r]: hip = centre of mass (x, y), leg angle th from the downward
// vertical (the foot is at (x + r sin th, y - r cos th), so th > 0 puts the foot ahead), body
// pitch phi, leg length r; the state is x = [q; qd] = [x, y, th, phi, r, xd, yd, thd, phid, rd]
// (n = 10) in both modes; u = [u1 hip torque (N m), u2 leg force (N), u3 hip stiffness
// (N m/rad), u4 leg stiffness (N/m)] (m = 4). c = cos th, s = sin th, M = m_b + m_l.
//   tau_hip = u1 - u3 (phi - th)   (41),   tau_leg = u2 - u4 (r - r0)   (42).
// Flight (leg locked at r = r0):
//   M xdd = F_x;  M ydd = -M g;  I_l thdd = -tau_hip;  I_b phidd = tau_hip;  rd = 0.
// Stance (foot pinned at (x_f, 0), x = x_f - r s, y = r c):
//   (M r^2 + I_l) thdd + 2 M r rd thd - M g r s = -tau_hip + Q_th;  I_b phidd = tau_hip;
//   M rdd - M r thd^2 + M g c = tau_leg + Q_r;
//   xdd = -rdd s - 2 rd thd c - r thdd c + r thd^2 s;
//   ydd = rdd c - 2 rd thd s - r thdd s - r thd^2 c;
//   a horizontal push F_x on the centre of mass: Q_th = -F_x r c, Q_r = -F_x s.
// Touchdown (43), when y_foot = y - r0 c falls through 0 [DERIVED: massless foot, impulse
// normal to the leg, foot at rest after the impact]: q+ = q-; with mu = xd c + yd s + r0 thd
// (46), k_td = I_l / (I_l + M r0^2), l_td = M r0 / (I_l + M r0^2):
//   xd+ = xd - k_td c mu,  yd+ = yd - k_td s mu,  thd+ = thd - l_td mu,  phid+ = phid,
//   rd+ = -s xd + c yd;   energy lost = 0.5 mu^2 M I_l / (I_l + M r0^2).
// Lift-off when r rises through r0: rd = 0 (lossless).
//
// Where docs/models.md and the paper differ, docs/models.md is followed:
//   - The paper takes the dynamics from its refs. [26] (Ahmadi & Buehler 1997) and [27], which
//     carry a leg mass below the hip; its (46) (mu as the foot's velocity normal to the leg,
//     with no energy lost when mu = 0) only holds if the whole centre of mass is at the hip and
//     the foot is massless, so the model puts M = m_b + m_l at the hip [DERIVED].
//   - The paper's (45) weighs mu with "Q_T2,2" and its Sec. IV-C-a prints J_ind = 0.490; these
//     are typos for Q_T1,2 and J_ind = 1.686.
// Every numerical parameter of [26], the weights, bounds and dt are not in the paper: the
// values below are ASSUMED (docs/models.md Sec. 3), tuned so that the unpowered model reproduces
// the paper's timings (flight 0.410 s, stance 0.080 s at 2 m/s) and runs a few dozen hops.
#ifndef MULTIPHASE_MODELS_HOPPER_H_
#define MULTIPHASE_MODELS_HOPPER_H_

#include <cmath>
#include <memory>
#include <optional>

#include "hybrid/event_simulator.h"
#include "hybrid/guard.h"
#include "hybrid/hybrid_system.h"
#include "hybrid/ilqr.h"
#include "hybrid/jumps.h"
#include "hybrid/problem.h"
#include "integrators/autodiff.h"
#include "temporal/temporal_optimizer.h"

namespace multiphase {

// Mode indices, in the optimization's phase order and the event simulator's mode order.
enum HopperMode : int { kHopperFlight = 0, kHopperStance = 1 };

// Indices into the state and control vectors.
namespace hopper {
constexpr double kPi = 3.14159265358979323846;
constexpr int kStates = 10, kControls = 4;
constexpr int kX = 0, kY = 1, kTh = 2, kPhi = 3, kR = 4;
constexpr int kXd = 5, kYd = 6, kThd = 7, kPhid = 8, kRd = 9;
constexpr int kHipTorque = 0, kLegForce = 1, kHipStiffness = 2, kLegStiffness = 3;
}  // namespace hopper

struct HopperParameters {
  double m_b = 15.0;  // Body mass (kg). ASSUMED.
  double m_l = 1.5;   // Leg mass (kg), lumped at the hip with the body's. ASSUMED.
  double I_b = 0.6;   // Body inertia about the hip (kg m^2). ASSUMED.
  double I_l = 0.2;   // Leg inertia about the hip (kg m^2). ASSUMED.
  double r0 = 0.75;   // Leg rest length (m). ASSUMED.
  double g = 9.81;    // Gravity (m/s^2). ASSUMED (the value docs/models.md tuned with).
  // Nominal (passive) stiffnesses, ASSUMED: docs/models.md's values. They are the k_r search's
  // first guess; the problem and the passive runs use what ComputePassiveInitialCondition
  // returns. With the default task it gives k_h = 24.6274 and k_r = 26964 N/m (its criterion,
  // th = th0 at lift-off, met to 1e-10 rad); 27069 misses it by 4.6e-4 rad, and that small
  // departure from the passive orbit decides when the unpowered gait falls: after 28 lift-offs
  // (29 touchdowns, docs/models.md's "about 29 hops") with (24.63, 27069), after 52 with the
  // computed pair.
  double k_h_nominal = 24.63;  // Hip stiffness (N m/rad).
  double k_r_nominal = 27069;  // Leg stiffness (N/m).

  double total_mass() const { return m_b + m_l; }
  // Throws std::invalid_argument unless every value is finite and > 0.
  void Validate() const;
};

struct HopperTaskParameters {
  double xd0 = 2.0;                       // Lift-off forward speed (m/s). [PAPER]
  double th0 = -6.0 * hopper::kPi / 180;  // Lift-off leg angle (rad), in (-pi/2, 0). [PAPER]
  // Passive flight time the initial condition is built for (s); > 0. ASSUMED: the paper's
  // optimized T_1 = 0.410 s, which the passive gait is tuned to.
  double passive_flight_time = 0.410;
  // Terminal weight Q_Tf (diagonal) over [x, y, th, phi, r, xd, yd, thd, phid, rd]; >= 0, and
  // the x entry must be 0 (x advances each cycle). ASSUMED.
  Eigen::Matrix<double, 10, 1> Q_Tf =
      (Eigen::Matrix<double, 10, 1>() << 0, 100, 100, 100, 0, 10, 10, 10, 10, 0).finished();
  double Q_T1_1 = 1e4;  // Touchdown via-point weight on y_foot^2; >= 0. ASSUMED.
  double Q_T1_2 = 10;   // Touchdown via-point weight on mu^2; >= 0. ASSUMED.
  // Running cost u' R u, R diagonal; > 0 (the paper: R positive definite). ASSUMED.
  Eigen::Vector4d R = Eigen::Vector4d(1e-3, 1e-5, 1e-7, 1e-9);
  // Control bounds; lower <= upper. ASSUMED.
  Eigen::Vector4d u_lower = Eigen::Vector4d(-30, -300, 0, 0);
  Eigen::Vector4d u_upper = Eigen::Vector4d(30, 300, 100, 5e4);
  double dt = 1e-3;  // Nominal step (s); > 0. ASSUMED.
  // Phase durations (s), > 0; unset: the passive flight and stance times (about 0.410 / 0.080).
  std::optional<double> flight_duration;
  std::optional<double> stance_duration;

  // Throws std::invalid_argument naming the offending value.
  void Validate() const;
};

// Hip torque (41) and leg force (42) of the parallel elastic actuators.
template <typename T>
T HopperHipTorque(const T* x, const T* u) {
  return u[0] - u[2] * (x[hopper::kPhi] - x[hopper::kTh]);
}
template <typename T>
T HopperLegForce(const HopperParameters& p, const T* x, const T* u) {
  return u[1] - u[3] * (x[hopper::kR] - p.r0);
}

// Foot position (x + r s, y - r c) at the current leg length.
template <typename T>
void HopperFootPosition(const T* x, T* foot) {
  using std::cos;
  using std::sin;
  foot[0] = x[hopper::kX] + x[hopper::kR] * sin(x[hopper::kTh]);
  foot[1] = x[hopper::kY] - x[hopper::kR] * cos(x[hopper::kTh]);
}
// Foot velocity, d/dt of HopperFootPosition (zero in stance for a consistent state).
template <typename T>
void HopperFootVelocity(const T* x, T* foot_velocity) {
  using std::cos;
  using std::sin;
  const T c = cos(x[hopper::kTh]), s = sin(x[hopper::kTh]);
  const T& r = x[hopper::kR];
  const T& rd = x[hopper::kRd];
  const T& thd = x[hopper::kThd];
  foot_velocity[0] = x[hopper::kXd] + rd * s + r * c * thd;
  foot_velocity[1] = x[hopper::kYd] - rd * c + r * s * thd;
}
// y_foot = y - r0 cos th: the touchdown guard and the via-point residual of (45).
template <typename T>
T HopperFootHeight(const HopperParameters& p, const T* x) {
  using std::cos;
  return x[hopper::kY] - p.r0 * cos(x[hopper::kTh]);
}
// mu = xd c + yd s + r0 thd (46): the foot's velocity normal to the leg in flight.
template <typename T>
T HopperMu(const HopperParameters& p, const T* x) {
  using std::cos;
  using std::sin;
  return x[hopper::kXd] * cos(x[hopper::kTh]) + x[hopper::kYd] * sin(x[hopper::kTh]) +
         p.r0 * x[hopper::kThd];
}
// Total energy with constant stiffnesses k_h, k_r: 0.5 M (xd^2 + yd^2) + 0.5 I_l thd^2 +
// 0.5 I_b phid^2 + M g y + 0.5 k_h (phi - th)^2 + 0.5 k_r (r - r0)^2. The same expression holds
// in both modes (in stance xd^2 + yd^2 = rd^2 + r^2 thd^2 for a consistent state).
template <typename T>
T HopperEnergy(const HopperParameters& p, const T* x, double k_h, double k_r) {
  using namespace hopper;
  const double M = p.total_mass();
  const T spring_hip = x[kPhi] - x[kTh];
  const T spring_leg = x[kR] - p.r0;
  return 0.5 * M * (x[kXd] * x[kXd] + x[kYd] * x[kYd]) + 0.5 * p.I_l * x[kThd] * x[kThd] +
         0.5 * p.I_b * x[kPhid] * x[kPhid] + M * p.g * x[kY] + 0.5 * k_h * spring_hip * spring_hip +
         0.5 * k_r * spring_leg * spring_leg;
}

// Accelerations of the stance equations under the hip torque tau_hip (on phi, its reaction on
// th) and the generalized forces q_th, q_r (the leg force tau_leg, a push); writes
// [xdd, ydd, thdd, phidd, rdd] into a[0..4].
template <typename T>
void HopperStanceAccelerations(const HopperParameters& p, const T* x, const T& tau_hip,
                               const T& q_th, const T& q_r, T* a) {
  using namespace hopper;
  using std::cos;
  using std::sin;
  const double M = p.total_mass();
  const T c = cos(x[kTh]), s = sin(x[kTh]);
  const T& r = x[kR];
  const T& rd = x[kRd];
  const T& thd = x[kThd];
  const T thdd = (-tau_hip + q_th - 2.0 * M * r * rd * thd + M * p.g * r * s) / (M * r * r + p.I_l);
  const T rdd = (q_r + M * r * thd * thd - M * p.g * c) / M;
  a[0] = -rdd * s - 2.0 * rd * thd * c - r * thdd * c + r * thd * thd * s;
  a[1] = rdd * c - 2.0 * rd * thd * s - r * thdd * s - r * thd * thd * c;
  a[2] = thdd;
  a[3] = tau_hip / p.I_b;
  a[4] = rdd;
}

// Flight dynamics. The leg is locked: r and rd do not change (rd is 0 after lift-off). Keeping
// rd' = r' = 0, rather than r' = rd, leaves r exactly at r0 even when a time-based rollout
// enters flight with rd != 0.
struct HopperFlightModel {
  HopperParameters params;

  template <typename T>
  void operator()(const T* x, const T* u, T* xdot) const {
    using namespace hopper;
    const T tau_hip = HopperHipTorque(x, u);
    xdot[kX] = x[kXd];
    xdot[kY] = x[kYd];
    xdot[kTh] = x[kThd];
    xdot[kPhi] = x[kPhid];
    xdot[kR] = T(0.0);
    xdot[kXd] = T(0.0);
    xdot[kYd] = T(-params.g);
    xdot[kThd] = -tau_hip / params.I_l;
    xdot[kPhid] = tau_hip / params.I_b;
    xdot[kRd] = T(0.0);
  }
};

// Stance dynamics, foot pinned; x and y follow from the stance kinematics' accelerations.
struct HopperStanceModel {
  HopperParameters params;

  template <typename T>
  void operator()(const T* x, const T* u, T* xdot) const {
    using namespace hopper;
    const T tau_hip = HopperHipTorque(x, u);
    const T tau_leg = HopperLegForce(params, x, u);
    T a[5];
    HopperStanceAccelerations(params, x, tau_hip, T(0.0), tau_leg, a);
    for (int i = 0; i < 5; ++i) xdot[i] = x[5 + i];
    for (int i = 0; i < 5; ++i) xdot[5 + i] = a[i];
  }
};

using HopperFlight = AutoDiffDynamics<HopperFlightModel, hopper::kStates, hopper::kControls>;
using HopperStance = AutoDiffDynamics<HopperStanceModel, hopper::kStates, hopper::kControls>;

// The additive xdot term of a horizontal push F_x on the centre of mass (zero in the position
// rows). Flight: xdd += F_x / M. Stance: Q_th = -F_x r c, Q_r = -F_x s through the stance
// equations, with the x, y accelerations they imply.
template <typename T>
void HopperPushTerm(const HopperParameters& p, int mode, const T* x, const T& force_x,
                    T* xdot_term) {
  using namespace hopper;
  using std::cos;
  using std::sin;
  for (int i = 0; i < kStates; ++i) xdot_term[i] = T(0.0);
  if (mode == kHopperFlight) {
    xdot_term[kXd] = force_x / p.total_mass();
    return;
  }
  // The stance equations are affine in the generalized forces, with a diagonal mass matrix
  // in (th, phi, r): the push's share is its own accelerations.
  const double M = p.total_mass();
  const T c = cos(x[kTh]), s = sin(x[kTh]);
  const T& r = x[kR];
  const T thdd = -force_x * r * c / (M * r * r + p.I_l);
  const T rdd = -force_x * s / M;
  xdot_term[kXd] = -rdd * s - r * thdd * c;
  xdot_term[kYd] = rdd * c - r * thdd * s;
  xdot_term[kThd] = thdd;
  xdot_term[kRd] = rdd;
}
// The same for doubles; throws std::invalid_argument on a bad mode or state size.
Vector HopperPushTerm(const HopperParameters& p, int mode, const Vector& x, double force_x);

// The touchdown map (43) with docs/models.md's derived velocities; the Jacobian (exact, by
// automatic differentiation) has a non-zero theta column in its lower-left block.
struct HopperTouchdownMap {
  HopperParameters params;

  template <typename T>
  void operator()(const T* x_minus, T* x_plus) const {
    using namespace hopper;
    using std::cos;
    using std::sin;
    const double M = params.total_mass();
    const double denominator = params.I_l + M * params.r0 * params.r0;
    const double k_td = params.I_l / denominator;
    const double l_td = M * params.r0 / denominator;
    const T c = cos(x_minus[kTh]), s = sin(x_minus[kTh]);
    const T mu = HopperMu(params, x_minus);
    for (int i = 0; i < 5; ++i) x_plus[i] = x_minus[i];
    x_plus[kXd] = x_minus[kXd] - k_td * c * mu;
    x_plus[kYd] = x_minus[kYd] - k_td * s * mu;
    x_plus[kThd] = x_minus[kThd] - l_td * mu;
    x_plus[kPhid] = x_minus[kPhid];
    x_plus[kRd] = -s * x_minus[kXd] + c * x_minus[kYd];
  }
};
using HopperTouchdownJump = AutoDiffJump<HopperTouchdownMap, hopper::kStates>;

// Residuals of the costs (44)-(45): [y_foot, mu] for the touchdown via point (weights
// Q_T1,1, Q_T1,2), and u for the running cost u' R u.
struct HopperTouchdownResidual {
  HopperParameters params;
  template <typename T>
  void operator()(const T* x, T* residual) const {
    residual[0] = HopperFootHeight(params, x);
    residual[1] = HopperMu(params, x);
  }
};
struct HopperControlResidual {
  template <typename T>
  void operator()(const T*, const T* u, T* residual) const {
    for (int i = 0; i < hopper::kControls; ++i) residual[i] = u[i];
  }
};

// Energy the touchdown map removes: 0.5 mu^2 M I_l / (I_l + M r0^2).
double HopperTouchdownEnergyLoss(const HopperParameters& p, double mu);

// Lift-off reset: rd = 0, everything else unchanged (lossless).
template <typename T>
void HopperLiftoffReset(const T* x_minus, T* x_plus) {
  for (int i = 0; i < hopper::kStates; ++i) x_plus[i] = x_minus[i];
  x_plus[hopper::kRd] = T(0.0);
}
Vector HopperLiftoffReset(const Vector& x_minus);
// The lift-off reset as a jump (affine: identity with the rd row zeroed).
std::shared_ptr<const JumpMap> MakeHopperLiftoffJump();

// Guards. Touchdown: y_foot falls through 0. Lift-off: r - r0 rises through 0 (so rd > 0).
template <typename T>
T HopperTouchdownGuard(const HopperParameters& p, const T* x) {
  return HopperFootHeight(p, x);
}
template <typename T>
T HopperLiftoffGuard(const HopperParameters& p, const T* x) {
  return x[hopper::kR] - p.r0;
}
// The two guards as Guard objects (exact gradients by automatic differentiation).
std::shared_ptr<const Guard> MakeHopperTouchdownGuard(const HopperParameters& params);
std::shared_ptr<const Guard> MakeHopperLiftoffGuard(const HopperParameters& params);

struct HopperInitialCondition {
  Vector state;                      // The lift-off state x0 (flight mode).
  double k_h = 0.0;                  // Passive hip stiffness (N m/rad).
  double k_r = 0.0;                  // Passive leg stiffness (N/m).
  double flight_time = 0.0;          // Passive flight, lift-off to touchdown (s).
  double stance_time = 0.0;          // Passive stance, touchdown to lift-off (s).
  double liftoff_angle_error = 0.0;  // th at the passive lift-off minus th0 (rad).
  int k_r_iterations = 0;            // Evaluations of the 1-D search on k_r.

  Vector nominal_control() const;  // [0, 0, k_h, k_r]
};

// docs/models.md's passive-running initial condition [DERIVED, ASSUMED procedure]: r = r0,
// y0 = r0 cos th0, yd0 = g T_fl / 2, thd0 = -(xd0 cos th0 + yd0 sin th0) / r0 (no foot slip,
// mu = 0), phi0 = -(I_l/I_b) th0, phid0 = -(I_l/I_b) thd0 (no angular momentum); k_h from the
// hip oscillation omega_h = sqrt(k_h (1/I_b + 1/I_l)), omega_h T_fl / 2 = pi -
// atan(|th0| omega_h / |thd0|) (the leg swings from th0 to -th0 in T_fl); k_r by a 1-D search
// so that the passive stance (simulated on the event simulator from the simulated touchdown)
// returns to r = r0 at th = th0. Throws std::invalid_argument on invalid parameters, on a
// lift-off state the formula does not cover (th0 and thd0 must be < 0), or if the search finds
// no bracket.
HopperInitialCondition ComputePassiveInitialCondition(const HopperParameters& params,
                                                      const HopperTaskParameters& task);

// One cycle on MakeHopperSystem(params): phase 0 flight (0..T_1), phase 1 stance (T_1..T_f),
// switch 0 the touchdown with via cost Q_T1,1 y_foot^2 + Q_T1,2 mu^2 on the pre-jump state;
// terminal cost (x(T_f) - x0)' Q_Tf (x(T_f) - x0); running cost u' R u; bounds; nominal control
// [0, 0, k_h, k_r]; steps = round(duration / dt) (at least 1). Validated before returning.
HybridProblem MakeHopperProblem(const HopperParameters& params, const HopperTaskParameters& task,
                                const HopperInitialCondition& initial);
// The same from ComputePassiveInitialCondition(params, task).
HybridProblem MakeHopperProblem(const HopperParameters& params = {},
                                const HopperTaskParameters& task = {});

// The solver settings of the hopper's one-cycle optimizations: its study (studies/hopper.cc),
// the uncertainty sweep (studies/sweep_models/, through the bindings) and the tests.
struct HopperSolverSettings {
  HopperSolverSettings();  // the values below

  // iLQR: the library's defaults but the function and expected-reduction tolerances, 1e-7:
  // below it CVODES's J (rtol 1e-8) is noise, and the iLQR would spend its last iterations on
  // line searches that cannot succeed.
  IlqrOptions ilqr;
  // The time optimization: Ceres L-BFGS with the library's defaults; for kGradientDescent (the
  // paper's descent (28)) eta = 1e-4. Its `inner` is not read: set `ilqr`.
  TemporalOptions temporal;

  // `temporal` with `ilqr` as its inner iLQR.
  TemporalOptions TimeOptimization() const;
};

// The hopper as a hybrid system, the one description the problem and the event simulator
// share: modes {flight, stance} (HopperMode); transitions touchdown (flight -> stance, y_foot
// falling, the touchdown map) and lift-off (stance -> flight, r - r0 rising, rd = 0, completes
// a cycle), at the indices kHopperTouchdown, kHopperLiftoff.
enum HopperTransition : int { kHopperTouchdown = 0, kHopperLiftoff = 1 };
std::shared_ptr<const HybridSystem> MakeHopperSystem(const HopperParameters& params = {});
// EventSimulator(MakeHopperSystem(params), options).
EventSimulator MakeHopperSimulator(const HopperParameters& params,
                                   const EventSimulatorOptions& options = {});

// The running cost u' R u (R diagonal, entries > 0, else std::invalid_argument).
std::shared_ptr<const RunningCost> MakeHopperControlCost(const Eigen::Vector4d& R);
// Bryson's rule (Bryson & Ho, Applied Optimal Control, 1975) for control weights: R_i = 1 /
// u_i,max^2 with u_i,max the larger |bound| of control i, so every control costs 1 at its largest
// value. Throws std::invalid_argument if a control's bounds are both 0 or infinite.
Eigen::Vector4d HopperBrysonWeights(const HopperTaskParameters& task);

// Fall detection. ASSUMED thresholds (not in the paper).
struct HopperFallLimits {
  double min_hip_height = 0.4;                     // y below this (m) is a fall.
  double max_leg_angle = 60 * hopper::kPi / 180;   // |th| above this (rad) is a fall.
  double max_body_angle = 90 * hopper::kPi / 180;  // |phi| above this (rad) is a fall.
};
FallPredicate MakeHopperFallPredicate(const HopperFallLimits& limits = {});

// Maps a push pulse's value [F_x] to its xdot term in each mode (for MakePulseDisturbance).
ForceInputMap MakeHopperPushInputMap(const HopperParameters& params);

}  // namespace multiphase

#endif  // MULTIPHASE_MODELS_HOPPER_H_
