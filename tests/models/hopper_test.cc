// The hopper model (docs/models.md Sec. 3): exact Jacobians of both modes and of the touchdown map,
// the touchdown's physics (foot at rest, energy loss), conservation of energy, the push term,
// the passive initial condition and the unpowered gait on the event simulator.
#include "models/hopper.h"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <random>

#include "hybrid/periodic_gains.h"
#include "hybrid/rollout.h"
#include "integrators/integrator_factory.h"
#include "tests/test_support.h"

namespace multiphase {
namespace {

using namespace hopper;
using testing::CentralDifferences;
using testing::MatricesClose;

// A generic state: every entry away from special values, rd != 0, r != r0.
Vector GenericState(std::mt19937* rng) {
  std::uniform_real_distribution<double> d(-1.0, 1.0);
  Vector x(kStates);
  x << 0.3 + 0.1 * d(*rng), 0.7 + 0.05 * d(*rng), 0.2 * d(*rng), 0.3 * d(*rng),
      0.72 + 0.02 * d(*rng), 2 + 0.5 * d(*rng), d(*rng), -2 + d(*rng), d(*rng), d(*rng);
  return x;
}

Vector GenericControl(std::mt19937* rng) {
  std::uniform_real_distribution<double> d(0.0, 1.0);
  Vector u(kControls);
  u << 20 * (d(*rng) - 0.5), 200 * (d(*rng) - 0.5), 100 * d(*rng), 4e4 * d(*rng);
  return u;
}

void CheckDynamicsJacobians(const Dynamics& dynamics) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 5; ++trial) {
    const Vector x = GenericState(&rng), u = GenericControl(&rng);
    Vector f;
    Matrix fx, fu;
    dynamics.Evaluate(x, u, &f, &fx, &fu);
    Vector plain;
    dynamics.Evaluate(x, u, &plain, nullptr, nullptr);
    EXPECT_TRUE(MatricesClose(plain, f, 1e-15));
    Vector z(kStates + kControls);
    z << x, u;
    const Matrix numeric = CentralDifferences(
        [&](const Vector& q) {
          Vector value;
          dynamics.Evaluate(q.head(kStates), q.tail(kControls), &value, nullptr, nullptr);
          return value;
        },
        z, 1e-6);
    Matrix analytic(kStates, kStates + kControls);
    analytic << fx, fu;
    EXPECT_TRUE(MatricesClose(analytic, numeric, 1e-7));
  }
}

// Expects std::invalid_argument from make() with `name` in its message.
template <class Make>
void expect_message(Make make, const std::string& name) {
  try {
    make();
    ADD_FAILURE() << "no exception for " << name;
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
  }
}

TEST(Hopper, FlightJacobiansMatchCentralDifferences) {
  CheckDynamicsJacobians(HopperFlight(HopperFlightModel{}));
}

TEST(Hopper, StanceJacobiansMatchCentralDifferences) {
  CheckDynamicsJacobians(HopperStance(HopperStanceModel{}));
}

TEST(Hopper, FlightIsBallisticWithALockedLeg) {
  const HopperParameters p;
  std::mt19937 rng(3);
  const Vector x = GenericState(&rng), u = GenericControl(&rng);
  Vector f;
  HopperFlight(HopperFlightModel{p}).Evaluate(x, u, &f, nullptr, nullptr);
  const double tau = u[0] - u[2] * (x[kPhi] - x[kTh]);
  EXPECT_EQ(f[kR], 0.0);
  EXPECT_EQ(f[kRd], 0.0);
  EXPECT_EQ(f[kXd], 0.0);
  EXPECT_DOUBLE_EQ(f[kYd], -p.g);
  EXPECT_DOUBLE_EQ(f[kThd], -tau / p.I_l);
  EXPECT_DOUBLE_EQ(f[kPhid], tau / p.I_b);
  // The hip torque conserves the angular momentum I_l thd + I_b phid.
  EXPECT_NEAR(p.I_l * f[kThd] + p.I_b * f[kPhid], 0.0, 1e-12);
}

// In stance the foot stays where it is: the accelerations keep its velocity and acceleration
// zero (checked by differentiating the foot velocity along the flow).
TEST(Hopper, StanceKeepsTheFootPinned) {
  const HopperParameters p;
  std::mt19937 rng(5);
  const HopperStance stance(HopperStanceModel{p});
  for (int trial = 0; trial < 3; ++trial) {
    Vector x = GenericState(&rng);
    // Make the velocities consistent with a pinned foot.
    const double c = std::cos(x[kTh]), s = std::sin(x[kTh]);
    x[kXd] = -x[kRd] * s - x[kR] * c * x[kThd];
    x[kYd] = x[kRd] * c - x[kR] * s * x[kThd];
    Vector foot_velocity(2);
    HopperFootVelocity(x.data(), foot_velocity.data());
    EXPECT_NEAR(foot_velocity.norm(), 0.0, 1e-14);
    Vector f;
    stance.Evaluate(x, GenericControl(&rng), &f, nullptr, nullptr);
    const Matrix J = CentralDifferences(
        [](const Vector& q) {
          Vector v(2);
          HopperFootVelocity(q.data(), v.data());
          return v;
        },
        x, 1e-6);
    EXPECT_NEAR((J * f).norm(), 0.0, 1e-6);
  }
}

TEST(Hopper, TouchdownJacobianMatchesCentralDifferences) {
  const HopperTouchdownJump jump(HopperTouchdownMap{});
  std::mt19937 rng(11);
  for (int trial = 0; trial < 5; ++trial) {
    const Vector x = GenericState(&rng);
    Vector x_plus;
    Matrix Gamma;
    jump.Evaluate(x, &x_plus, &Gamma);
    const Matrix numeric = CentralDifferences(
        [&](const Vector& q) {
          Vector value;
          jump.Evaluate(q, &value, nullptr);
          return value;
        },
        x, 1e-6);
    EXPECT_TRUE(MatricesClose(Gamma, numeric, 1e-8));
    // q+ = q-, and the theta column of the lower-left block is not zero.
    EXPECT_TRUE(MatricesClose(Gamma.topRows(5), Matrix::Identity(5, 10), 0.0));
    EXPECT_GT(Gamma.block(5, kTh, 5, 1).norm(), 1e-3);
  }
}

// A flight state at touchdown: foot on the ground (y = r0 cos th), leg locked (rd = 0).
Vector TouchdownState(const HopperParameters& p, double th, double xd, double yd, double thd) {
  Vector x = Vector::Zero(kStates);
  x[kX] = 1.0;
  x[kY] = p.r0 * std::cos(th);
  x[kTh] = th;
  x[kPhi] = 0.05;
  x[kR] = p.r0;
  x[kXd] = xd;
  x[kYd] = yd;
  x[kThd] = thd;
  x[kPhid] = 0.4;
  return x;
}

TEST(Hopper, TouchdownStopsTheFootAndLosesTheDerivedEnergy) {
  const HopperParameters p;
  const HopperTouchdownJump jump(HopperTouchdownMap{p});
  const double k_h = 30, k_r = 2e4;
  for (const double thd : {-2.0, -3.5, 0.5}) {
    const Vector x = TouchdownState(p, 0.1, 2.0, -2.0, thd);
    EXPECT_NEAR(HopperFootHeight(p, x.data()), 0.0, 1e-15);
    Vector x_plus;
    jump.Evaluate(x, &x_plus, nullptr);
    EXPECT_TRUE(MatricesClose(x_plus.head(5), x.head(5), 0.0));
    Vector foot_velocity(2);
    HopperFootVelocity(x_plus.data(), foot_velocity.data());
    EXPECT_NEAR(foot_velocity.norm(), 0.0, 1e-14) << "thd = " << thd;
    const double mu = HopperMu(p, x.data());
    EXPECT_NEAR(HopperMu(p, x_plus.data()), 0.0, 1e-14);
    const double lost =
        HopperEnergy(p, x.data(), k_h, k_r) - HopperEnergy(p, x_plus.data(), k_h, k_r);
    const double M = p.total_mass();
    EXPECT_NEAR(lost, 0.5 * mu * mu * M * p.I_l / (p.I_l + M * p.r0 * p.r0), 1e-12);
    EXPECT_NEAR(lost, HopperTouchdownEnergyLoss(p, mu), 1e-12);
    EXPECT_GT(lost, 1e-3);
  }
  // mu = 0 (the foot's velocity along the leg only): nothing is lost.
  const double th = 0.1, xd = 2.0, yd = -2.0;
  const double thd = -(xd * std::cos(th) + yd * std::sin(th)) / p.r0;
  const Vector x = TouchdownState(p, th, xd, yd, thd);
  EXPECT_NEAR(HopperMu(p, x.data()), 0.0, 1e-15);
  Vector x_plus;
  jump.Evaluate(x, &x_plus, nullptr);
  EXPECT_NEAR(HopperEnergy(p, x.data(), k_h, k_r), HopperEnergy(p, x_plus.data(), k_h, k_r), 1e-12);
  EXPECT_TRUE(MatricesClose(x_plus.segment(kXd, 4), x.segment(kXd, 4), 1e-15));
  EXPECT_NEAR(x_plus[kRd], -std::sin(th) * xd + std::cos(th) * yd, 1e-15);
}

TEST(Hopper, LiftoffResetZeroesOnlyTheLegSpeed) {
  std::mt19937 rng(13);
  const Vector x = GenericState(&rng);
  const Vector reset = HopperLiftoffReset(x);
  Vector expected = x;
  expected[kRd] = 0.0;
  EXPECT_TRUE(MatricesClose(reset, expected, 0.0));
  Vector from_jump;
  Matrix Gamma;
  MakeHopperLiftoffJump()->Evaluate(x, &from_jump, &Gamma);
  EXPECT_TRUE(MatricesClose(from_jump, expected, 0.0));
  EXPECT_EQ(Gamma(kRd, kRd), 0.0);
  EXPECT_THROW(HopperLiftoffReset(Vector::Zero(3)), std::invalid_argument);
}

// The push term is the generalized force's effect: in flight F_x / M on xdd; in stance its
// power on the kinetic energy equals F_x xd, and the x, y rows follow the stance kinematics.
TEST(Hopper, PushTermMatchesTheGeneralizedForces) {
  const HopperParameters p;
  const double M = p.total_mass(), F = 150.0;
  std::mt19937 rng(17);
  Vector x = GenericState(&rng);
  const Vector flight = HopperPushTerm(p, kHopperFlight, x, F);
  Vector expected = Vector::Zero(kStates);
  expected[kXd] = F / M;
  EXPECT_TRUE(MatricesClose(flight, expected, 1e-15));

  const double c = std::cos(x[kTh]), s = std::sin(x[kTh]), r = x[kR];
  x[kXd] = -x[kRd] * s - r * c * x[kThd];
  x[kYd] = x[kRd] * c - r * s * x[kThd];
  const Vector stance = HopperPushTerm(p, kHopperStance, x, F);
  EXPECT_TRUE(MatricesClose(stance.head(5), Vector::Zero(5), 0.0));
  EXPECT_EQ(stance[kPhid], 0.0);
  const double power = M * x[kRd] * stance[kRd] + (M * r * r + p.I_l) * x[kThd] * stance[kThd];
  EXPECT_NEAR(power, F * x[kXd], 1e-10);
  EXPECT_NEAR(stance[kXd], -stance[kRd] * s - r * stance[kThd] * c, 1e-12);
  EXPECT_NEAR(stance[kYd], stance[kRd] * c - r * stance[kThd] * s, 1e-12);
  EXPECT_NEAR(stance[kThd], -F * r * c / (M * r * r + p.I_l), 1e-12);
  EXPECT_NEAR(stance[kRd], -F * s / M, 1e-12);
  EXPECT_THROW(HopperPushTerm(p, 2, x, F), std::invalid_argument);
  // The input map for MakePulseDisturbance is the same term.
  const ForceInputMap map = MakeHopperPushInputMap(p);
  EXPECT_TRUE(MatricesClose(map(kHopperStance, x, Vector::Constant(1, F)), stance, 0.0));
}

// Printed once for the report.
const HopperInitialCondition& DefaultInitialCondition() {
  static const HopperInitialCondition ic = [] {
    const HopperInitialCondition value = ComputePassiveInitialCondition({}, {});
    std::cout << "[hopper] passive initial condition: k_h = " << value.k_h
              << " N m/rad, k_r = " << value.k_r << " N/m, flight " << value.flight_time
              << " s, stance " << value.stance_time << " s, lift-off angle error "
              << value.liftoff_angle_error << " rad, " << value.k_r_iterations
              << " stance runs\n  x0 = " << value.state.transpose() << std::endl;
    return value;
  }();
  return ic;
}

TEST(Hopper, PassiveInitialConditionReproducesTheTimings) {
  const HopperParameters p;
  const HopperTaskParameters task;
  const HopperInitialCondition& ic = DefaultInitialCondition();
  // docs/models.md: k_h ~ 24.63 N m/rad, k_r ~ 27069 N/m, flight ~0.410 s, stance ~0.080 s. The
  // search solves its criterion to ~1e-10 rad and finds k_r = 26964 N/m, 0.39% below
  // docs/models.md's value, which leaves a lift-off angle error of 4.6e-4 rad (see hopper.h).
  EXPECT_NEAR(ic.k_h, 24.63, 0.01);
  EXPECT_NEAR(ic.k_h, p.k_h_nominal, 1e-3 * p.k_h_nominal);
  EXPECT_NEAR(ic.k_r, p.k_r_nominal, 5e-3 * p.k_r_nominal);
  EXPECT_NEAR(ic.k_r, 26964.0, 1.0);
  EXPECT_NEAR(ic.flight_time, task.passive_flight_time, 1e-8);
  EXPECT_NEAR(ic.stance_time, 0.080, 0.0015);
  EXPECT_LT(std::abs(ic.liftoff_angle_error), 1e-9);

  const Vector& x0 = ic.state;
  EXPECT_DOUBLE_EQ(x0[kY], p.r0 * std::cos(task.th0));
  EXPECT_NEAR(x0[kYd], 2.011, 1e-3);
  EXPECT_NEAR(HopperFootHeight(p, x0.data()), 0.0, 1e-15);
  EXPECT_NEAR(HopperMu(p, x0.data()), 0.0, 1e-14);  // no slip at lift-off
  EXPECT_NEAR(p.I_l * x0[kThd] + p.I_b * x0[kPhid], 0.0, 1e-14);
  EXPECT_EQ(x0[kR], p.r0);
  EXPECT_EQ(x0[kRd], 0.0);
}

TEST(Hopper, PassiveInitialConditionRejectsBadInput) {
  HopperTaskParameters task;
  task.th0 = 0.1;  // leg ahead at lift-off: not the formula's case
  EXPECT_THROW(ComputePassiveInitialCondition({}, task), std::invalid_argument);
  HopperParameters p;
  p.I_l = -1;
  EXPECT_THROW(ComputePassiveInitialCondition(p, {}), std::invalid_argument);
}

EventSimulatorOptions PassiveRunOptions() {
  EventSimulatorOptions options;
  options.rtol = 1e-10;
  options.atol = 1e-12;
  options.control_interval = 1e-3;  // a digital controller holding [0, 0, k_h, k_r]
  options.sample_interval = 1e-2;
  options.max_time = 60.0;
  return options;
}

SimulationResult RunUnpowered(const HopperParameters& p, const Vector& x0, const Vector& u,
                              const Disturbance& disturbance = {}) {
  const EventSimulator simulator = MakeHopperSimulator(p, PassiveRunOptions());
  return simulator.Simulate(
      kHopperFlight, x0, [u](int, double, const Vector&) { return u; }, disturbance,
      MakeHopperFallPredicate());
}

int Touchdowns(const SimulationResult& r) {
  int count = 0;
  for (const SimulationEvent& e : r.events) count += e.transition == kHopperTouchdown;
  return count;
}

TEST(Hopper, UnpoweredModelRunsAFewDozenHopsThenFalls) {
  const HopperParameters p;
  const HopperInitialCondition& ic = DefaultInitialCondition();
  const SimulationResult r = RunUnpowered(p, ic.state, ic.nominal_control());
  std::cout << "[hopper] unpowered, computed stiffnesses: " << r.completed_cycles << " lift-offs, "
            << Touchdowns(r) << " touchdowns; " << r.BriefReport() << std::endl;
  ASSERT_EQ(r.termination, SimulationTermination::kFall) << r.BriefReport();
  ASSERT_GE(r.events.size(), 2u);
  EXPECT_EQ(r.events[0].transition, kHopperTouchdown);
  EXPECT_EQ(r.events[1].transition, kHopperLiftoff);
  EXPECT_NEAR(r.events[0].time, 0.410, 1e-6);
  EXPECT_NEAR(r.events[1].time - r.events[0].time, ic.stance_time, 1e-6);
  EXPECT_NEAR(r.events[1].time - r.events[0].time, 0.080, 0.0015);
  // The first cycle is nearly periodic: the lift-off state is close to x0 but for x.
  const Vector& x1 = r.events[1].state_after;
  EXPECT_NEAR(x1[kTh], ic.state[kTh], 1e-8);
  EXPECT_NEAR(x1[kR], p.r0, 1e-9);
  // docs/models.md: about 29 hops before the fall; the count rests on ASSUMED parameters, fall
  // limits and how exactly the initial condition sits on the (unstable) passive orbit, so a
  // reasonable range is tested.
  EXPECT_GE(r.completed_cycles, 10);
  EXPECT_LE(r.completed_cycles, 60);
  // Touchdowns lose exactly the derived energy, lift-offs nothing, flight and stance conserve.
  for (const SimulationEvent& e : r.events) {
    const double before = HopperEnergy(p, e.state_before.data(), ic.k_h, ic.k_r);
    const double after = HopperEnergy(p, e.state_after.data(), ic.k_h, ic.k_r);
    const double loss = e.transition == kHopperTouchdown
                            ? HopperTouchdownEnergyLoss(p, HopperMu(p, e.state_before.data()))
                            : 0.0;
    EXPECT_NEAR(before - after, loss, 1e-9) << "event at t = " << e.time;
  }
  for (std::size_t k = 1; k < r.events.size(); ++k) {
    const double start = HopperEnergy(p, r.events[k - 1].state_after.data(), ic.k_h, ic.k_r);
    const double end = HopperEnergy(p, r.events[k].state_before.data(), ic.k_h, ic.k_r);
    EXPECT_NEAR(start, end, 1e-6 * std::abs(start)) << "phase ending at " << r.events[k].time;
  }
}

// docs/models.md's rounded stiffnesses (24.63, 27069) from the same lift-off state: the orbit is
// left sooner (docs/models.md's "about 29 hops").
TEST(Hopper, UnpoweredModelWithTheNominalStiffnessesFalls) {
  const HopperParameters p;
  const HopperInitialCondition& ic = DefaultInitialCondition();
  Vector u(kControls);
  u << 0, 0, p.k_h_nominal, p.k_r_nominal;
  const SimulationResult r = RunUnpowered(p, ic.state, u);
  std::cout << "[hopper] unpowered, nominal stiffnesses: " << r.completed_cycles << " lift-offs, "
            << Touchdowns(r) << " touchdowns; " << r.BriefReport() << std::endl;
  ASSERT_EQ(r.termination, SimulationTermination::kFall) << r.BriefReport();
  EXPECT_GE(r.completed_cycles, 10);
  EXPECT_LE(r.completed_cycles, 60);
}

// The paper's push (150 N for 0.05 s) in flight changes xd by F dt / M exactly.
TEST(Hopper, PushInFlightChangesForwardSpeedByImpulseOverMass) {
  const HopperParameters p;
  const HopperInitialCondition& ic = DefaultInitialCondition();
  const Disturbance push =
      MakePulseDisturbance({{0.1234, 0.05, Vector::Constant(1, 150.0)}}, MakeHopperPushInputMap(p));
  EventSimulatorOptions options = PassiveRunOptions();
  options.max_events = 1;
  const EventSimulator simulator = MakeHopperSimulator(p, options);
  const Vector u = ic.nominal_control();
  const SimulationResult r = simulator.Simulate(
      kHopperFlight, ic.state, [u](int, double, const Vector&) { return u; }, push);
  ASSERT_EQ(r.events.size(), 1u) << r.BriefReport();
  EXPECT_NEAR(r.events[0].state_before[kXd], ic.state[kXd] + 150.0 * 0.05 / p.total_mass(), 1e-10);
  EXPECT_NEAR(r.events[0].time, 0.410, 1e-6);  // the vertical motion is untouched
}

TEST(Hopper, ProblemHasOneCycleWithTheCostsOfThePaper) {
  const HopperParameters p;
  const HopperTaskParameters task;
  const HopperInitialCondition& ic = DefaultInitialCondition();
  const HybridProblem problem = MakeHopperProblem(p, task, ic);
  ASSERT_EQ(problem.phase_count(), 2);
  EXPECT_EQ(problem.phases[0].name, "flight");
  EXPECT_EQ(problem.phases[1].name, "stance");
  EXPECT_EQ(problem.phases[0].steps, 410);
  EXPECT_EQ(problem.phases[1].steps, static_cast<int>(std::lround(ic.stance_time / 1e-3)));
  EXPECT_DOUBLE_EQ(problem.phases[0].duration, ic.flight_time);
  EXPECT_TRUE(MatricesClose(problem.phases[1].nominal_control, ic.nominal_control(), 0.0));
  EXPECT_TRUE(MatricesClose(problem.phases[0].control_upper, task.u_upper, 0.0));
  EXPECT_TRUE(MatricesClose(problem.initial_state, ic.state, 0.0));

  // Terminal cost: zero at x0 shifted in x; Q_Tf elsewhere.
  Vector x = ic.state;
  x[kX] += 0.9;
  double value = -1;
  problem.terminal_cost->Evaluate(x, &value, nullptr, nullptr);
  EXPECT_EQ(value, 0.0);
  x[kY] += 0.1;
  x[kPhid] += 0.2;
  problem.terminal_cost->Evaluate(x, &value, nullptr, nullptr);
  EXPECT_NEAR(value, 100 * 0.01 + 10 * 0.04, 1e-12);

  // Via cost Q_T1,1 y_foot^2 + Q_T1,2 mu^2 on the pre-jump state.
  const Vector td = TouchdownState(p, 0.1, 2.0, -2.0, -2.0);
  Vector above = td;
  above[kY] += 0.01;
  problem.switches[0].via_cost->Evaluate(above, &value, nullptr, nullptr);
  const double mu = HopperMu(p, td.data());
  EXPECT_NEAR(value, 1e4 * 1e-4 + 10 * mu * mu, 1e-10);
  Vector gradient;
  problem.switches[0].via_cost->Evaluate(above, &value, &gradient, nullptr);
  const Matrix numeric = CentralDifferences(
      [&](const Vector& q) {
        double v;
        problem.switches[0].via_cost->Evaluate(q, &v, nullptr, nullptr);
        return Vector::Constant(1, v);
      },
      above, 1e-6);
  EXPECT_TRUE(MatricesClose(gradient.transpose(), numeric, 1e-7));

  // Running cost u' R u.
  Vector u(kControls);
  u << 2, 30, 40, 2e4;
  double l;
  problem.phases[1].running_cost->Evaluate(ic.state, u, &l, nullptr, nullptr, nullptr, nullptr,
                                           nullptr);
  EXPECT_NEAR(l, 1e-3 * 4 + 1e-5 * 900 + 1e-7 * 1600 + 1e-9 * 4e8, 1e-12);

  // Durations from the task when set.
  HopperTaskParameters fixed = task;
  fixed.flight_duration = 0.4;
  fixed.stance_duration = 0.09;
  const HybridProblem other = MakeHopperProblem(p, fixed, ic);
  EXPECT_EQ(other.phases[0].steps, 400);
  EXPECT_EQ(other.phases[1].steps, 90);
}

TEST(Hopper, InvalidParametersThrowNamingTheValue) {
  HopperParameters p;
  p.r0 = 0;
  expect_message([&] { p.Validate(); }, "r0");
  HopperTaskParameters task;
  task.Q_Tf[0] = 1.0;
  expect_message([&] { task.Validate(); }, "Q_Tf[0]");
  task = {};
  task.R[2] = 0.0;
  expect_message([&] { task.Validate(); }, "R[2]");
  task = {};
  task.u_lower[1] = 400;
  expect_message([&] { task.Validate(); }, "bounds[1]");
  task = {};
  task.stance_duration = -0.1;
  expect_message([&] { task.Validate(); }, "stance_duration");
  task = {};
  task.dt = 0;
  expect_message([&] { task.Validate(); }, "dt");
}

// The library's cycle events from the hopper's system: the guards' gradients (automatic
// differentiation) against central differences of the guard functions, and the lift-off reset.
TEST(Hopper, CycleEventsHoldTheGuardGradientsAndTheLiftoffReset) {
  const HopperParameters p;
  const HybridProblem problem = MakeHopperProblem(p, {}, DefaultInitialCondition());
  Trajectory cycle;
  cycle.phases.resize(2);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> draw(-0.3, 0.3);
  for (PhaseTrajectory& phase : cycle.phases) {
    Vector x(kStates);
    for (int i = 0; i < kStates; ++i) x[i] = draw(rng);
    x[kY] += 0.7;
    x[kR] += p.r0;
    phase.x = {x, x};
  }
  const CycleEvents events = MakeCycleEvents(problem, cycle, kHopperLiftoff);
  ASSERT_EQ(events.switch_guard_gradients.size(), 1u);
  auto guard = [&](auto g) {
    return [&p, g](const Vector& x) { return Vector::Constant(1, g(p, x.data())); };
  };
  const Matrix touchdown = CentralDifferences(
      guard([](const HopperParameters& q, const double* x) { return HopperTouchdownGuard(q, x); }),
      cycle.phases[0].x.back(), 1e-6);
  const Matrix liftoff = CentralDifferences(
      guard([](const HopperParameters& q, const double* x) { return HopperLiftoffGuard(q, x); }),
      cycle.phases[1].x.back(), 1e-6);
  EXPECT_TRUE(MatricesClose(events.switch_guard_gradients[0].transpose(), touchdown, 1e-8));
  EXPECT_TRUE(MatricesClose(events.end_guard_gradient.transpose(), liftoff, 1e-8));
  Matrix reset = Matrix::Identity(kStates, kStates);
  reset(kRd, kRd) = 0.0;
  EXPECT_TRUE(MatricesClose(events.closure_jacobian, reset, 0.0));
  // The one transition from stance to flight is lift-off: the default finds it.
  EXPECT_EQ(MakeCycleEvents(problem, cycle).end_guard_gradient, events.end_guard_gradient);
  expect_message([&] { MakeCycleEvents(problem, cycle, kHopperTouchdown); },
                 "closing transition 0 (touchdown) leads from mode 0 (flight) to mode 1 (stance)");
  cycle.phases.pop_back();
  expect_message([&] { MakeCycleEvents(problem, cycle, kHopperLiftoff); }, "cycle phases");
}

// The event-based cycle map that ComputePeriodicGains designs for (touchdown and lift-off
// projections, touchdown Jacobian, lift-off reset) against finite differences of the event
// simulator over one unpowered cycle of the passive gait, whose time-based rollout at the
// passive durations meets both guards at their nominal instants.
TEST(Hopper, EventBasedCycleMapMatchesTheEventSimulator) {
  const HopperParameters p;
  const HopperInitialCondition& ic = DefaultInitialCondition();
  const HybridProblem problem = MakeHopperProblem(p, {}, ic);
  auto rk4 = MakeIntegrator("rk4");
  TrajectoryEvaluator evaluator(*rk4, 1);
  Trajectory cycle;
  Linearization linearization;
  std::string error;
  ASSERT_TRUE(evaluator.Rollout(problem, NominalControls(problem), &cycle, &error)) << error;
  ASSERT_TRUE(evaluator.Linearize(problem, cycle, &linearization, &error)) << error;
  ASSERT_NEAR(HopperFootHeight(p, cycle.phases[0].x.back().data()), 0.0, 1e-7);  // RK4 at 1 ms
  ASSERT_NEAR(HopperLiftoffGuard(p, cycle.phases[1].x.back().data()), 0.0, 1e-7);
  std::vector<std::vector<Matrix>> open_loop(2);
  for (int j = 0; j < 2; ++j)
    open_loop[j].assign(problem.phases[j].steps, Matrix::Zero(kControls, kStates));
  const Matrix M =
      ClosedLoopCycleMap(problem, cycle, linearization, MakeCycleEvents(problem, cycle), open_loop);

  EventSimulatorOptions options;
  options.rtol = 1e-12;
  options.atol = 1e-14;
  options.max_events = 2;  // touchdown, lift-off
  options.control_interval = options.max_time = 2.0;
  const EventSimulator simulator = MakeHopperSimulator(p, options);
  const Vector u = ic.nominal_control();
  auto next_liftoff = [&](const Vector& x0) {
    const SimulationResult r =
        simulator.Simulate(kHopperFlight, x0, [&u](int, double, const Vector&) { return u; });
    EXPECT_EQ(r.termination, SimulationTermination::kEventLimit) << r.message;
    return r.final_state;
  };
  // The nominal: the event-based cycle ends where the time-based one does.
  EXPECT_TRUE(MatricesClose(next_liftoff(ic.state), HopperLiftoffReset(cycle.final_state()), 1e-7));
  const Matrix fd = CentralDifferences(next_liftoff, ic.state, 1e-6);
  // The states free at lift-off (r = r0 and rd = 0 there: perturbing them changes the guards).
  for (const int i : {kX, kY, kTh, kPhi, kXd, kYd, kThd, kPhid}) {
    EXPECT_TRUE(MatricesClose(M.col(i), fd.col(i), 2e-5))
        << "column " << i << "\nmap " << M.col(i).transpose() << "\nfd  " << fd.col(i).transpose();
  }
  // The time-based map (switches at their instants) is a different one.
  const CycleEvents time_based = MakeCycleEvents(problem, cycle).TimeBased();
  const Matrix T = ClosedLoopCycleMap(problem, cycle, linearization, time_based, open_loop);
  EXPECT_GT((T - M).col(kY).cwiseAbs().maxCoeff(), 0.1);
}

TEST(Hopper, BrysonWeightsMakeEveryControlCostOneAtItsLargestValue) {
  HopperTaskParameters task;
  const Eigen::Vector4d R = HopperBrysonWeights(task);
  for (int i = 0; i < kControls; ++i) {
    const double largest = std::max(std::abs(task.u_lower[i]), std::abs(task.u_upper[i]));
    EXPECT_NEAR(R[i] * largest * largest, 1.0, 1e-14) << i;
  }
  EXPECT_NEAR(R[2], 1e-4, 1e-18);  // u3 in [0, 100]
  task.u_lower[1] = task.u_upper[1] = 0.0;
  expect_message([&] { HopperBrysonWeights(task); }, "control 1");
  expect_message([&] { MakeHopperControlCost(Eigen::Vector4d(1, 1, 0, 1)); }, "R[2]");
}

// The time optimization's inner iLQR is the settings' `ilqr` as changed after construction (the
// study's --inner-tolerance changes it).
TEST(HopperSolverSettings, TimeOptimizationTakesTheIlqr) {
  HopperSolverSettings settings;
  EXPECT_EQ(settings.TimeOptimization().inner.function_tolerance, 1e-7);
  settings.ilqr.function_tolerance = settings.ilqr.expected_reduction_tolerance = 1e-9;
  const TemporalOptions o = settings.TimeOptimization();
  EXPECT_EQ(o.inner.function_tolerance, 1e-9);
  EXPECT_EQ(o.inner.expected_reduction_tolerance, 1e-9);
  EXPECT_EQ(o.method, TemporalMethod::kLbfgs);
  std::string error;
  EXPECT_TRUE(o.IsValid(&error)) << error;
}

}  // namespace
}  // namespace multiphase
