#include "models/hopper.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "hybrid/point_costs.h"
#include "integrators/validation.h"

namespace multiphase {
namespace {

using namespace hopper;

void CheckNonNegative(const std::string& what, double value) {
  CheckFinite(what, value);
  if (value < 0) {
    throw std::invalid_argument(what + " = " + FormatNumber(value) + ": must be >= 0");
  }
}

int StepsFor(double duration, double dt) {
  return std::max(1, static_cast<int>(std::lround(duration / dt)));
}

// The passive control: no torque or force, constant stiffnesses.
EventControlLaw ConstantLaw(const Vector& u) {
  return [u](int, double, const Vector&) { return u; };
}

// Tight tolerances for the initial-condition procedure: its k_r search differentiates
// nothing, but the lift-off angle it drives to th0 should not carry the solver's error.
EventSimulatorOptions PassiveRunOptions(double horizon) {
  EventSimulatorOptions options;
  options.rtol = 1e-12;
  options.atol = 1e-13;
  options.max_time = horizon;
  options.control_interval = horizon;  // The law is constant: one hold over the whole run.
  options.max_events = 1;
  return options;
}

// The guards as functors for AutoDiffGuard.
struct TouchdownGuardFunction {
  HopperParameters params;
  template <typename T>
  T operator()(const T* x) const {
    return HopperTouchdownGuard(params, x);
  }
};
struct LiftoffGuardFunction {
  HopperParameters params;
  template <typename T>
  T operator()(const T* x) const {
    return HopperLiftoffGuard(params, x);
  }
};

}  // namespace

std::shared_ptr<const Guard> MakeHopperTouchdownGuard(const HopperParameters& params) {
  params.Validate();
  return std::make_shared<AutoDiffGuard<TouchdownGuardFunction, kStates>>(
      TouchdownGuardFunction{params});
}

std::shared_ptr<const Guard> MakeHopperLiftoffGuard(const HopperParameters& params) {
  params.Validate();
  return std::make_shared<AutoDiffGuard<LiftoffGuardFunction, kStates>>(
      LiftoffGuardFunction{params});
}

void HopperParameters::Validate() const {
  CheckPositive("hopper m_b", m_b);
  CheckPositive("hopper m_l", m_l);
  CheckPositive("hopper I_b", I_b);
  CheckPositive("hopper I_l", I_l);
  CheckPositive("hopper r0", r0);
  CheckPositive("hopper g", g);
  CheckPositive("hopper k_h_nominal", k_h_nominal);
  CheckPositive("hopper k_r_nominal", k_r_nominal);
}

void HopperTaskParameters::Validate() const {
  CheckFinite("hopper task xd0", xd0);
  CheckFinite("hopper task th0", th0);
  if (!(std::abs(th0) < kPi / 2)) {
    throw std::invalid_argument("hopper task th0 = " + FormatNumber(th0) +
                                ": must be in (-pi/2, pi/2)");
  }
  CheckPositive("hopper task passive_flight_time", passive_flight_time);
  for (int i = 0; i < kStates; ++i) {
    CheckNonNegative("hopper task Q_Tf[" + std::to_string(i) + "]", Q_Tf[i]);
  }
  if (Q_Tf[kX] != 0.0) {
    throw std::invalid_argument("hopper task Q_Tf[0] = " + FormatNumber(Q_Tf[kX]) +
                                ": must be 0 (x advances each cycle)");
  }
  CheckNonNegative("hopper task Q_T1_1", Q_T1_1);
  CheckNonNegative("hopper task Q_T1_2", Q_T1_2);
  for (int i = 0; i < kControls; ++i) {
    const std::string index = "[" + std::to_string(i) + "]";
    CheckPositive("hopper task R" + index, R[i]);
    if (std::isnan(u_lower[i]) || std::isnan(u_upper[i]) || u_lower[i] > u_upper[i]) {
      throw std::invalid_argument(
          "hopper task bounds" + index + ": u_lower = " + FormatNumber(u_lower[i]) +
          ", u_upper = " + FormatNumber(u_upper[i]) + ": expected u_lower <= u_upper");
    }
  }
  CheckPositive("hopper task dt", dt);
  if (flight_duration) CheckPositive("hopper task flight_duration", *flight_duration);
  if (stance_duration) CheckPositive("hopper task stance_duration", *stance_duration);
}

Vector HopperPushTerm(const HopperParameters& p, int mode, const Vector& x, double force_x) {
  if (mode != kHopperFlight && mode != kHopperStance) {
    throw std::invalid_argument("hopper mode = " + std::to_string(mode) +
                                ": expected 0 (flight) or 1 (stance)");
  }
  CheckSize("hopper state x", x.size(), kStates);
  Vector term(kStates);
  HopperPushTerm(p, mode, x.data(), force_x, term.data());
  return term;
}

double HopperTouchdownEnergyLoss(const HopperParameters& p, double mu) {
  const double M = p.total_mass();
  return 0.5 * mu * mu * M * p.I_l / (p.I_l + M * p.r0 * p.r0);
}

Vector HopperLiftoffReset(const Vector& x_minus) {
  CheckSize("hopper state x_minus", x_minus.size(), kStates);
  Vector x_plus(kStates);
  HopperLiftoffReset(x_minus.data(), x_plus.data());
  return x_plus;
}

std::shared_ptr<const JumpMap> MakeHopperLiftoffJump() {
  Matrix Gamma = Matrix::Identity(kStates, kStates);
  Gamma(kRd, kRd) = 0.0;
  return std::make_shared<AffineJump>(Gamma, Vector::Zero(kStates));
}

Vector HopperInitialCondition::nominal_control() const {
  Vector u(kControls);
  u << 0.0, 0.0, k_h, k_r;
  return u;
}

HopperInitialCondition ComputePassiveInitialCondition(const HopperParameters& params,
                                                      const HopperTaskParameters& task) {
  params.Validate();
  task.Validate();
  const double th0 = task.th0, xd0 = task.xd0, T_fl = task.passive_flight_time;
  const double r0 = params.r0;

  // Lift-off state: symmetric ballistic flight of duration T_fl, no foot slip (mu = 0),
  // no angular momentum and I_l th + I_b phi = 0 (so that phi follows th in flight).
  const double y0 = r0 * std::cos(th0);
  const double yd0 = params.g * T_fl / 2;
  const double thd0 = -(xd0 * std::cos(th0) + yd0 * std::sin(th0)) / r0;
  if (!(th0 < 0.0) || !(thd0 < 0.0)) {
    throw std::invalid_argument("hopper task (xd0 = " + FormatNumber(xd0) + ", th0 = " +
                                FormatNumber(th0) + ") gives thd0 = " + FormatNumber(thd0) +
                                ": the passive initial condition needs th0 < 0 and thd0 < 0");
  }
  const double ratio = params.I_l / params.I_b;
  const double phi0 = -ratio * th0, phid0 = -ratio * thd0;

  // In flight th obeys thdd = -omega_h^2 th; it reaches 0 at T_fl / 2 (and -th0 at T_fl) if
  // omega_h T_fl / 2 = pi - atan(|th0| omega_h / |thd0|). The left side minus the right
  // increases in omega_h, from -pi at 0 to > 0 at 2 pi / T_fl: bisection.
  const double a = std::abs(th0) / std::abs(thd0);
  auto hip_residual = [&](double w) { return w * T_fl / 2 - kPi + std::atan(a * w); };
  double w_lo = 0.0, w_hi = 2 * kPi / T_fl;
  for (int i = 0; i < 200 && w_hi - w_lo > 1e-15 * w_hi; ++i) {
    const double w = 0.5 * (w_lo + w_hi);
    (hip_residual(w) < 0 ? w_lo : w_hi) = w;
  }
  const double omega_h = 0.5 * (w_lo + w_hi);

  HopperInitialCondition ic;
  ic.k_h = omega_h * omega_h / (1.0 / params.I_b + 1.0 / params.I_l);
  ic.state = Vector::Zero(kStates);
  ic.state << 0.0, y0, th0, phi0, r0, xd0, yd0, thd0, phid0, 0.0;

  // The passive flight (it does not depend on k_r), on the event simulator.
  const EventSimulator flight_sim = MakeHopperSimulator(params, PassiveRunOptions(10 * T_fl));
  Vector u(kControls);
  u << 0.0, 0.0, ic.k_h, params.k_r_nominal;
  const SimulationResult flight = flight_sim.Simulate(kHopperFlight, ic.state, ConstantLaw(u));
  if (flight.events.size() != 1 || flight.events[0].transition != kHopperTouchdown) {
    throw std::invalid_argument("hopper passive flight did not touch down: " +
                                flight.BriefReport());
  }
  ic.flight_time = flight.events[0].time;
  const Vector x_touchdown = flight.events[0].state_after;

  // The passive stance for a given k_r: th at lift-off minus th0, and the stance time. A
  // stance that never lifts off (a leg too soft to return) counts as rotating too far.
  const double stance_horizon = 1.0;
  const EventSimulator stance_sim = MakeHopperSimulator(params, PassiveRunOptions(stance_horizon));
  const FallPredicate collapsed = [&params](int, double, const Vector& x) {
    return x[kY] < 0.0 || std::abs(x[kTh]) > kPi / 2 || x[kR] < 0.05 * params.r0;
  };
  struct StanceOutcome {
    double error;
    double time;
  };
  auto stance = [&](double k_r) {
    ++ic.k_r_iterations;
    u[kLegStiffness] = k_r;
    const SimulationResult run =
        stance_sim.Simulate(kHopperStance, x_touchdown, ConstantLaw(u), {}, collapsed);
    if (run.events.size() == 1 && run.events[0].transition == kHopperLiftoff) {
      return StanceOutcome{run.events[0].state_before[kTh] - th0, run.events[0].time};
    }
    return StanceOutcome{-kPi, stance_horizon};
  };

  // Stiffer legs shorten the stance, so the leg rotates less: the error increases with k_r.
  // Bracket by factors of 1.5 from the nominal value, then bisect on log k_r.
  double k_lo = params.k_r_nominal, k_hi = params.k_r_nominal;
  double e_lo = stance(k_lo).error, e_hi = e_lo;
  for (int i = 0; i < 60 && !(e_lo <= 0.0 && e_hi >= 0.0); ++i) {
    if (e_hi < 0.0) {
      k_lo = k_hi;
      e_lo = e_hi;
      k_hi *= 1.5;
      e_hi = stance(k_hi).error;
    } else {
      k_hi = k_lo;
      e_hi = e_lo;
      k_lo /= 1.5;
      e_lo = stance(k_lo).error;
    }
  }
  if (!(e_lo <= 0.0 && e_hi >= 0.0)) {
    throw std::invalid_argument("hopper passive stance: no leg stiffness in [" +
                                FormatNumber(k_lo) + ", " + FormatNumber(k_hi) +
                                "] returns the leg to r0 at th0 = " + FormatNumber(th0));
  }
  for (int i = 0; i < 100 && k_hi - k_lo > 1e-13 * k_hi; ++i) {
    const double k = std::sqrt(k_lo * k_hi);
    const double e = stance(k).error;
    if (e == 0.0) {
      k_lo = k_hi = k;
    } else if (e < 0.0) {
      k_lo = k;
    } else {
      k_hi = k;
    }
  }
  ic.k_r = std::sqrt(k_lo * k_hi);
  const StanceOutcome final_stance = stance(ic.k_r);
  ic.stance_time = final_stance.time;
  ic.liftoff_angle_error = final_stance.error;
  return ic;
}

HybridProblem MakeHopperProblem(const HopperParameters& params, const HopperTaskParameters& task,
                                const HopperInitialCondition& initial) {
  params.Validate();
  task.Validate();
  CheckSize("hopper initial state", initial.state.size(), kStates);
  CheckFinite("hopper initial state", initial.state);
  CheckNonNegative("hopper initial k_h", initial.k_h);
  CheckNonNegative("hopper initial k_r", initial.k_r);
  const double flight_duration = task.flight_duration.value_or(initial.flight_time);
  const double stance_duration = task.stance_duration.value_or(initial.stance_time);

  const auto running_cost = MakeHopperControlCost(task.R);
  auto make_phase = [&](const std::string& name, int mode, double duration) {
    Phase phase;
    phase.name = name;
    phase.mode = mode;
    phase.running_cost = running_cost;
    phase.duration = duration;
    phase.steps = StepsFor(duration, task.dt);
    phase.control_lower = task.u_lower;
    phase.control_upper = task.u_upper;
    phase.nominal_control = initial.nominal_control();
    return phase;
  };

  HybridProblem problem;
  problem.system = MakeHopperSystem(params);
  problem.initial_state = initial.state;
  problem.initial_time = 0.0;
  problem.phases.push_back(make_phase("flight", kHopperFlight, flight_duration));
  problem.phases.push_back(make_phase("stance", kHopperStance, stance_duration));

  Switch touchdown;
  touchdown.transition = kHopperTouchdown;
  touchdown.via_cost =
      std::make_shared<WeightedResidualPointCost<HopperTouchdownResidual, kStates, 2>>(
          HopperTouchdownResidual{params}, Eigen::Vector2d(task.Q_T1_1, task.Q_T1_2));
  problem.switches.push_back(touchdown);

  const Matrix Q = task.Q_Tf.asDiagonal();
  problem.terminal_cost = std::make_shared<QuadraticPointCost>(Q, initial.state);
  problem.Validate();
  return problem;
}

HybridProblem MakeHopperProblem(const HopperParameters& params, const HopperTaskParameters& task) {
  return MakeHopperProblem(params, task, ComputePassiveInitialCondition(params, task));
}

std::shared_ptr<const HybridSystem> MakeHopperSystem(const HopperParameters& params) {
  params.Validate();
  auto system = std::make_shared<HybridSystem>();
  system->modes.resize(2);
  system->modes[kHopperFlight] = {"flight",
                                  std::make_shared<HopperFlight>(HopperFlightModel{params})};
  system->modes[kHopperStance] = {"stance",
                                  std::make_shared<HopperStance>(HopperStanceModel{params})};

  system->transitions.resize(2);
  Transition& touchdown = system->transitions[kHopperTouchdown];
  touchdown.name = "touchdown";
  touchdown.from_mode = kHopperFlight;
  touchdown.to_mode = kHopperStance;
  touchdown.guard = MakeHopperTouchdownGuard(params);
  touchdown.direction = CrossingDirection::kFalling;
  touchdown.jump = std::make_shared<HopperTouchdownJump>(HopperTouchdownMap{params});

  Transition& liftoff = system->transitions[kHopperLiftoff];
  liftoff.name = "lift-off";
  liftoff.from_mode = kHopperStance;
  liftoff.to_mode = kHopperFlight;
  liftoff.guard = MakeHopperLiftoffGuard(params);
  liftoff.direction = CrossingDirection::kRising;
  liftoff.jump = MakeHopperLiftoffJump();
  liftoff.completes_cycle = true;
  system->Validate();
  return system;
}

EventSimulator MakeHopperSimulator(const HopperParameters& params,
                                   const EventSimulatorOptions& options) {
  return EventSimulator(MakeHopperSystem(params), options);
}

std::shared_ptr<const RunningCost> MakeHopperControlCost(const Eigen::Vector4d& R) {
  for (int i = 0; i < kControls; ++i) CheckPositive("hopper R[" + std::to_string(i) + "]", R[i]);
  return std::make_shared<
      WeightedResidualCost<HopperControlResidual, kStates, kControls, kControls>>(
      HopperControlResidual{}, R);
}

Eigen::Vector4d HopperBrysonWeights(const HopperTaskParameters& task) {
  task.Validate();
  Eigen::Vector4d R;
  for (int i = 0; i < kControls; ++i) {
    const double range = std::max(std::abs(task.u_lower[i]), std::abs(task.u_upper[i]));
    CheckPositive("hopper largest |bound| of control " + std::to_string(i), range);
    R[i] = 1.0 / (range * range);
  }
  return R;
}

FallPredicate MakeHopperFallPredicate(const HopperFallLimits& limits) {
  CheckFinite("hopper fall min_hip_height", limits.min_hip_height);
  CheckPositive("hopper fall max_leg_angle", limits.max_leg_angle);
  CheckPositive("hopper fall max_body_angle", limits.max_body_angle);
  return [limits](int, double, const Vector& x) {
    return x[kY] < limits.min_hip_height || std::abs(x[kTh]) > limits.max_leg_angle ||
           std::abs(x[kPhi]) > limits.max_body_angle;
  };
}

ForceInputMap MakeHopperPushInputMap(const HopperParameters& params) {
  params.Validate();
  return [params](int mode, const Vector& x, const Vector& force) {
    CheckSize("hopper push force", force.size(), 1);
    return HopperPushTerm(params, mode, x, force[0]);
  };
}

HopperSolverSettings::HopperSolverSettings() {
  ilqr.function_tolerance = ilqr.expected_reduction_tolerance = 1e-7;
  temporal.learning_rate = 1e-4;
}

TemporalOptions HopperSolverSettings::TimeOptimization() const {
  TemporalOptions o = temporal;
  o.inner = ilqr;
  return o;
}

}  // namespace multiphase
