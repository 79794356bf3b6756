// The two-link brachiating robot with a MACCEPA variable-stiffness actuator at the elbow, of
// Nakanishi, Radulescu & Vijayakumar (IROS 2013), Sec. IV-B, eqs. (34)-(39), Figs. 3-5; the
// model of Nakanishi & Vijayakumar (R:SS 2012) [6]; MACCEPA after Van Ham et al. (2007) [25].
// Every value and equation is from docs/models.md Sec. 2 and tagged there:
//   [PAPER] the IROS 2013 text; [NAK] J. Nakanishi's 2012 MATLAB model files (public repository
//   cambyse/PO-LGP, usr/MT/brachiation); ASSUMED: published nowhere, a reasoned choice that a
//   user can change (every such value is a plain struct field below).
//
// Notation. State x = [q1, q2, q1d, q2d, qm1, qm2, qm1d, qm2d] (n = 8), command
// u = [qm1 cmd, qm2 cmd] (m = 2).
//   q1: absolute angle of link 1 from the downward vertical, counter-clockwise positive;
//   q2: elbow angle (link 2 relative to link 1); joint 1 is at the current handhold (origin),
//   x to the right, y up. qm1: MACCEPA lever (equilibrium) angle; qm2: pretension servo.
//   m_i, l_i, lc_i, I_i: mass, length, joint-to-centre-of-mass distance and inertia about the
//   centre of mass of link i (link 1 holds the bar).
//   MACCEPA: kappa spring constant, B lever length, C distance from the joint to the spring's
//   pin, r_d pretension drum radius, l0 spring rest length.
// Dynamics (34), (7) [PAPER; terms from NAK]:
//   M(q) qdd + C(q,qd) qd + g(q) + D qd = [0; tau],  qm_dd + 2 alpha qm_d + alpha^2 qm = alpha^2 u,
//   a = qm1 - q2, gamma = sqrt(B^2 + C^2 - 2 B C cos a), l = gamma + r_d qm2,
//   F = kappa (l - l0) (36), tau = (B C sin a / gamma) F (35), K = -dtau/dq2 (9).
// The state-space form follows docs/models.md, not the paper's (11), which has two typos: the
// damping term there reads D xdot_2 (it is D x_2 = D qd) and x_3 is written qd_m (it is q_m). The
// mode switches at each grasp (links swap roles), sequence 1, 2, 1, 2, with the affine jump
// (37)-(38) x+ = Gamma x- + gamma.
#ifndef MULTIPHASE_MODELS_BRACHIATION_H_
#define MULTIPHASE_MODELS_BRACHIATION_H_

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "hybrid/ilqr.h"
#include "hybrid/jumps.h"
#include "hybrid/point_costs.h"
#include "hybrid/problem.h"
#include "hybrid/trajectory.h"
#include "integrators/autodiff.h"
#include "temporal/temporal_optimizer.h"

namespace multiphase {

// The links of one mode. Defaults: mode 1, link 1 (the heavier) holds the bar [NAK].
struct BrachiationLinkParameters {
  double m1 = 0.42;           // kg [NAK]
  double m2 = 0.23;           // kg [NAK]
  double l1 = 0.25;           // m [NAK]
  double l2 = 0.25;           // m [NAK]
  double lc1 = 0.135;         // m [NAK]
  double lc2 = 0.0983478261;  // m [NAK]
  double I1 = 2.184448e-3;    // kg m^2 [NAK]
  double I2 = 1.7791702e-3;   // kg m^2 [NAK]; includes 8.2712e-4 reflected motor inertia

  // Throws std::invalid_argument naming `what`.field unless masses, lengths and inertias are
  // > 0 and finite and 0 <= lc_i (finite).
  void Validate(const std::string& what) const;
};

// Mode 2: the links swapped after a grasp; lc measured from the new joints, the motor inertia
// moved to the second link [NAK].
inline BrachiationLinkParameters DefaultBrachiationMode2Links() {
  BrachiationLinkParameters p;
  p.m1 = 0.23;         // [NAK]
  p.m2 = 0.42;         // [NAK]
  p.l1 = 0.25;         // [NAK]
  p.l2 = 0.25;         // [NAK]
  p.lc1 = 0.1516522;   // [NAK] = l2 - lc2 of mode 1
  p.lc2 = 0.115;       // [NAK] = l1 - lc1 of mode 1
  p.I1 = 9.520502e-4;  // [NAK] = I2 of mode 1 minus the motor inertia
  p.I2 = 3.011568e-3;  // [NAK] = I1 of mode 1 plus the motor inertia
  return p;
}

struct MaccepaParameters {
  double kappa = 771.0;  // N/m [NAK]
  double B = 0.03;       // m [NAK]
  double C = 0.125;      // m [NAK]
  double r_d = 0.01;     // m [NAK]
  // l0 = C - B [NAK]: the spring is just slack at a = 0, qm2 = 0. Not updated automatically:
  // keep it <= C - B when changing B or C (Validate checks it).
  double l0 = 0.125 - 0.03;

  // Throws std::invalid_argument naming `what`.field unless kappa >= 0, B > 0, C > B, r_d >= 0
  // and 0 <= l0 <= C - B (so that gamma > 0 and F >= 0 whenever qm2 >= 0).
  void Validate(const std::string& what) const;
};

struct BrachiationParameters {
  BrachiationLinkParameters mode1;                                   // [NAK]
  BrachiationLinkParameters mode2 = DefaultBrachiationMode2Links();  // [NAK]
  Eigen::Vector2d damping = Eigen::Vector2d(0.01, 0.01);  // D, N m s/rad, both modes [NAK]
  double gravity = 9.80665;                               // m/s^2 [NAK]
  MaccepaParameters maccepa;                              // both modes [NAK]
  // alpha, rad/s [NAK] for mode 1; ASSUMED the same in mode 2 (the servos do not change).
  Eigen::Vector2d servo_bandwidth = Eigen::Vector2d(50.0, 50.0);
  // Command bounds [NAK, inferred from where the saved optimal commands saturate].
  Eigen::Vector2d command_lower = Eigen::Vector2d(-M_PI / 2, 0.0);
  Eigen::Vector2d command_upper = Eigen::Vector2d(M_PI / 2, M_PI / 2);

  // The links of mode 1 or 2; throws std::invalid_argument for any other mode.
  const BrachiationLinkParameters& links(int mode) const;
  // Throws std::invalid_argument naming the field ("BrachiationParameters.mode1.m1 = -1: ...").
  void Validate() const;
};

// The task (39): swing up to the first bar, then on to the next ones.
struct BrachiationTaskParameters {
  // d_j, m, each from the current handhold at the same height [PAPER]; one phase per bar.
  std::vector<double> bar_distances = {0.45, 0.40, 0.42, 0.44};
  // Phase durations, s: switch instants (2.0, 2.6, 3.1, 3.75) [PAPER, the fixed-time case].
  std::vector<double> durations = {2.0, 0.6, 0.5, 0.65};
  double step = 1e-3;  // nominal step, s; steps_j = round(duration_j / step) [ASSUMED]
  // Running cost u' R1 u + R2 F^2: R1 = diag(R1) [ASSUMED], R2 [ASSUMED].
  Eigen::Vector2d R1 = Eigen::Vector2d(1e-4, 1e-4);
  double R2 = 0.01;
  // diag(Q_Tj) on y = [r, rdot], the same at every switch [ASSUMED]; diag(Q_Tf) [ASSUMED].
  Eigen::Vector4d via_weights = Eigen::Vector4d(700.0, 700.0, 1.0, 1.0);
  Eigen::Vector4d terminal_weights = Eigen::Vector4d(700.0, 700.0, 1.0, 1.0);
  double time_weight = 1.0;  // w_T on T_1 (the swing-up's duration, T_0 = 0) [ASSUMED]
  // Hanging at rest, an equilibrium for u = 0 [ASSUMED].
  Vector initial_state = Vector::Zero(8);

  // Throws std::invalid_argument naming the field ("BrachiationTaskParameters.durations[1]").
  void Validate() const;
};

// ---- MACCEPA (35)-(36), templated so that ceres::Jet passes through ----

// gamma: distance from the lever tip to the spring's pin.
template <typename T>
T MaccepaGamma(const MaccepaParameters& p, const T& q2, const T& qm1) {
  using std::cos;
  using std::sqrt;
  return sqrt(p.B * p.B + p.C * p.C - 2.0 * p.B * p.C * cos(qm1 - q2));
}

// Spring tension F = kappa (gamma + r_d qm2 - l0).
template <typename T>
T MaccepaTension(const MaccepaParameters& p, const T& q2, const T& qm1, const T& qm2) {
  return p.kappa * (MaccepaGamma(p, q2, qm1) + p.r_d * qm2 - p.l0);
}

// Joint torque tau = (B C sin a / gamma) F, a = qm1 - q2.
template <typename T>
T MaccepaTorque(const MaccepaParameters& p, const T& q2, const T& qm1, const T& qm2) {
  using std::sin;
  return p.B * p.C * sin(qm1 - q2) / MaccepaGamma(p, q2, qm1) * MaccepaTension(p, q2, qm1, qm2);
}

// Joint stiffness K = -dtau/dq2 = dtau/da in closed form:
// K = B C cos(a) F / gamma + (B C sin a / gamma)^2 (kappa - F / gamma).
template <typename T>
T MaccepaStiffness(const MaccepaParameters& p, const T& q2, const T& qm1, const T& qm2) {
  using std::cos;
  using std::sin;
  const T a = qm1 - q2;
  const T gamma = MaccepaGamma(p, q2, qm1);
  const T F = MaccepaTension(p, q2, qm1, qm2);
  const T arm = p.B * p.C * sin(a) / gamma;  // dgamma/da, the moment arm
  return p.B * p.C * cos(a) * F / gamma + arm * arm * (p.kappa - F / gamma);
}

// 0.5 kappa (l - l0)^2; tau = -d/dq2 of it at fixed qm.
template <typename T>
T MaccepaSpringEnergy(const MaccepaParameters& p, const T& q2, const T& qm1, const T& qm2) {
  const T stretch = MaccepaGamma(p, q2, qm1) + p.r_d * qm2 - p.l0;
  return 0.5 * p.kappa * stretch * stretch;
}

// ---- Kinematics and energy of one mode ----

// Gripper (free end of link 2) relative to the handhold: r = (l1 s1 + l2 s12, -l1 c1 - l2 c12).
template <typename T>
void GripperPosition(const BrachiationLinkParameters& p, const T* q, T* r) {
  using std::cos;
  using std::sin;
  r[0] = p.l1 * sin(q[0]) + p.l2 * sin(q[0] + q[1]);
  r[1] = -p.l1 * cos(q[0]) - p.l2 * cos(q[0] + q[1]);
}

// rdot = J(q) qd.
template <typename T>
void GripperVelocity(const BrachiationLinkParameters& p, const T* q, const T* qd, T* rdot) {
  using std::cos;
  using std::sin;
  const T c1 = p.l1 * cos(q[0]), c12 = p.l2 * cos(q[0] + q[1]);
  const T s1 = p.l1 * sin(q[0]), s12 = p.l2 * sin(q[0] + q[1]);
  rdot[0] = (c1 + c12) * qd[0] + c12 * qd[1];
  rdot[1] = (s1 + s12) * qd[0] + s12 * qd[1];
}

// The inertia matrix M(q) [NAK]: entries M11, M12 = M21, M22.
template <typename T>
void BrachiationMassMatrix(const BrachiationLinkParameters& p, const T& q2, T* m11, T* m12,
                           T* m22) {
  using std::cos;
  const T coupling = p.m2 * p.l1 * p.lc2 * cos(q2);
  *m22 = T(p.I2 + p.m2 * p.lc2 * p.lc2);
  *m12 = *m22 + coupling;
  *m11 =
      T(p.I1 + p.I2 + p.m1 * p.lc1 * p.lc1 + p.m2 * (p.l1 * p.l1 + p.lc2 * p.lc2)) + 2.0 * coupling;
}

// Kinetic energy of the links 0.5 qd' M qd plus their potential energy in gravity (zero with
// both centres of mass at the handhold's height) plus the MACCEPA spring energy. The servos'
// own energy is not included: with the servos at rest this is conserved when D = 0.
template <typename T>
T BrachiationEnergy(const BrachiationLinkParameters& p, const MaccepaParameters& maccepa,
                    double gravity, const T* x) {
  using std::cos;
  T m11, m12, m22;
  BrachiationMassMatrix(p, x[1], &m11, &m12, &m22);
  const T kinetic = 0.5 * (m11 * x[2] * x[2] + 2.0 * m12 * x[2] * x[3] + m22 * x[3] * x[3]);
  const T potential =
      -gravity * (p.m1 * p.lc1 * cos(x[0]) + p.m2 * (p.l1 * cos(x[0]) + p.lc2 * cos(x[0] + x[1])));
  return kinetic + potential + MaccepaSpringEnergy(maccepa, x[1], x[4], x[5]);
}

// ---- Dynamics of one mode ----

class BrachiationModel {
 public:
  // Validates the parameters; mode is 1 or 2. Throws std::invalid_argument.
  BrachiationModel(const BrachiationParameters& parameters, int mode);

  int mode() const { return mode_; }
  const BrachiationLinkParameters& links() const { return links_; }
  const BrachiationParameters& parameters() const { return parameters_; }

  template <typename T>
  void operator()(const T* x, const T* u, T* xdot) const {
    using std::cos;
    using std::sin;
    const BrachiationLinkParameters& p = links_;
    const double g = parameters_.gravity;
    const T &q1 = x[0], &q2 = x[1], &q1d = x[2], &q2d = x[3];
    const T s2 = sin(q2), s1 = sin(q1), s12 = sin(q1 + q2);
    const T h = p.m2 * p.l1 * p.lc2 * s2;
    // b = [0; tau] - C qd - g - D qd.
    const T tau = MaccepaTorque(parameters_.maccepa, q2, x[4], x[5]);
    const T b1 = h * (2.0 * q1d * q2d + q2d * q2d) -
                 g * (p.m1 * p.lc1 * s1 + p.m2 * (p.l1 * s1 + p.lc2 * s12)) -
                 parameters_.damping[0] * q1d;
    const T b2 = tau - h * q1d * q1d - g * p.m2 * p.lc2 * s12 - parameters_.damping[1] * q2d;
    T m11, m12, m22;
    BrachiationMassMatrix(p, q2, &m11, &m12, &m22);
    const T det = m11 * m22 - m12 * m12;  // > 0: M is positive definite
    xdot[0] = q1d;
    xdot[1] = q2d;
    xdot[2] = (m22 * b1 - m12 * b2) / det;
    xdot[3] = (m11 * b2 - m12 * b1) / det;
    for (int i = 0; i < 2; ++i) {
      const double alpha = parameters_.servo_bandwidth[i];
      xdot[4 + i] = x[6 + i];
      xdot[6 + i] = alpha * alpha * (u[i] - x[4 + i]) - 2.0 * alpha * x[6 + i];
    }
  }

 private:
  BrachiationParameters parameters_;
  BrachiationLinkParameters links_;
  int mode_;
};
using BrachiationDynamics = AutoDiffDynamics<BrachiationModel, 8, 2>;

// The dynamics of mode 1 or 2. Throws std::invalid_argument on invalid parameters or mode.
std::shared_ptr<const BrachiationDynamics> MakeBrachiationDynamics(
    const BrachiationParameters& parameters, int mode);

// ---- The grasp (37)-(38) [PAPER] ----
// q1+ = q1 + q2 - pi, q2+ = -q2 (coordinates about the new handhold), qd+ = 0 (the grasp stops
// the links), qm1+ = -qm1, qm1d+ = -qm1d (the elbow angle's sign flips), qm2 unchanged.
// The same map for 1 -> 2 and 2 -> 1.
Matrix BrachiationJumpMatrix();  // Gamma
Vector BrachiationJumpOffset();  // gamma = [-pi, 0, ..., 0]
std::shared_ptr<const AffineJump> MakeBrachiationGraspJump();

// ---- Costs of (39) ----

// Running-cost residuals [u1, u2, F]: with weights [R1_11, R1_22, R2], u' R1 u + R2 F^2.
struct BrachiationEffortResidual {
  MaccepaParameters maccepa;

  template <typename T>
  void operator()(const T* x, const T* u, T* r) const {
    r[0] = u[0];
    r[1] = u[1];
    r[2] = MaccepaTension(maccepa, x[1], x[4], x[5]);
  }
};
using BrachiationEffortCost = WeightedResidualCost<BrachiationEffortResidual, 8, 2, 3>;

// Via/terminal residuals y - y* with y = [r, rdot] of the gripper, y* = [d, 0, 0, 0].
struct GripperTargetResidual {
  BrachiationLinkParameters links;  // of the mode active before the switch
  double distance = 0.0;            // d_j

  template <typename T>
  void operator()(const T* x, T* r) const {
    GripperPosition(links, x, r);
    GripperVelocity(links, x, x + 2, r + 2);
    r[0] -= distance;
  }
};
using GripperTargetCost = WeightedResidualPointCost<GripperTargetResidual, 8, 4>;

// Running cost with weights [R1_11, R1_22, R2]. Throws std::invalid_argument.
std::shared_ptr<const BrachiationEffortCost> MakeBrachiationEffortCost(
    const BrachiationParameters& parameters, const BrachiationTaskParameters& task);
// (y - y*)' diag(weights) (y - y*). Throws std::invalid_argument.
std::shared_ptr<const GripperTargetCost> MakeGripperTargetCost(
    const BrachiationLinkParameters& links, double distance, const Eigen::Vector4d& weights);

// The system: modes 1 and 2 (indices 0, 1: which link holds the bar), and the grasp from each
// to the other (transition i leaves mode i + 1) with the grasp jump; no guards (the swings
// end at their instants).
std::shared_ptr<const HybridSystem> MakeBrachiationSystem(const BrachiationParameters& parameters);

// The multi-swing task (39): one phase per bar, modes 1, 2, 1, 2, ... (the links swap after
// each grasp), a grasp jump and a via cost at every switch, the terminal cost at the last bar,
// w_T on the first phase's duration, the command bounds in every phase, nominal control zero
// clamped into the bounds. Throws std::invalid_argument on invalid parameters.
HybridProblem MakeBrachiationProblem(const BrachiationParameters& parameters = {},
                                     const BrachiationTaskParameters& task = {});

// What the task asks at each bar: the gripper's distance (m) to bar j at the end of phase j
// (the pre-grasp state), with the links of the phase's mode (1, 2, 1, ...). Throws
// std::invalid_argument if the trajectory has more phases than the task has bars.
std::vector<double> BrachiationBarErrors(const BrachiationParameters& parameters,
                                         const BrachiationTaskParameters& task,
                                         const Trajectory& trajectory);

// A deterministic first guess for the commands (ASSUMED). Hanging at rest with zero commands is
// an equilibrium where J's gradient in u is exactly zero, so iLQR cannot start there. The
// swing-up pumps the lever just below the pendulum frequency (about 5.8 rad/s):
// qm1 = A sin(omega t), qm2 = c; each later swing turns the lever from its post-grasp angle to
// the mirrored one, qm1 = qm1(0+) cos(pi t / tau), with the pretension held at qm2(0+).
struct BrachiationFirstGuess {
  double pump_amplitude = 1.0;   // A, rad
  double pump_frequency = 5.5;   // omega, rad/s
  double pump_pretension = 0.8;  // c, rad
};

// The guess for phase `index` of a multi-swing problem, from the phase's start (post-jump)
// state; clamped into the phase's bounds.
std::vector<Vector> BrachiationGuessControls(const Phase& phase, int index, const Vector& start,
                                             const BrachiationFirstGuess& guess = {});

// The solver settings of the brachiation task: its study (studies/brachiation.cc), the
// convergence study's brachiation case (with its own stopping tolerances), the uncertainty
// sweep (studies/sweep_models/, through the bindings) and the tests. Chosen on this task
// (the measurements: studies/brachiation.cc's header).
struct BrachiationSolverSettings {
  BrachiationSolverSettings();  // the values below

  // iLQR: the line search tries alpha = 1, 0.3, 0.09, then the regularization doubles, from
  // 1e-3 (min_regularization: it never falls back to 0); at most 300 iterations; stop when an
  // accepted step changes J by less than 3e-6 J or the expected reduction is below
  // 1e-9 (1 + |J|). The library's defaults (alpha halved down to 1e-4, lambda from 1e-8) spent
  // most of their rollouts on tiny steps here.
  IlqrOptions ilqr;
  // The time optimization: the paper's descent (28), eta = 5e-3, at most 40 iterations, stopped
  // at |dJ/dtau| <= 0.01 (1 + |J|) (about 0.15 ms from the optimum at J = 4.3 and the curvature
  // along tau_2, about 370 /s^2) or when an iteration lowers J by less than 1e-6 J. Its `inner` is
  // not read: set `ilqr`.
  TemporalOptions temporal;
  // kLbfgs only: the lower bound on every duration, s (the paper's descent takes no bounds).
  double min_duration = 0.2;

  // `temporal` with `ilqr` as its inner iLQR and, for kLbfgs, the lower bound min_duration on
  // each of `phase_count` durations.
  TemporalOptions TimeOptimization(int phase_count) const;
};

}  // namespace multiphase

#endif  // MULTIPHASE_MODELS_BRACHIATION_H_
