// The event-based simulator against cases with known answers: a falling point mass (crossing
// time sqrt(2 y0 / g)) and its bounces under a restitution reset, force pulses (velocity change
// F dt / m), the zero-order-hold clock, fall and time limits, bad input, numerical failure.
#include "hybrid/event_simulator.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "integrators/autodiff.h"

namespace multiphase {
namespace {

constexpr double kGravity = 9.81;

// x = [y, v]: y' = v, v' = -gravity + u / mass.
struct PointMassModel {
  double gravity = kGravity;
  double mass = 1.0;
  template <typename T>
  void operator()(const T* x, const T* u, T* xdot) const {
    xdot[0] = x[1];
    xdot[1] = -gravity + u[0] / mass;
  }
};
using PointMass = AutoDiffDynamics<PointMassModel, 2, 1>;

// y' = y^2 + u: blows up at t = 1 / y0.
struct BlowUpModel {
  template <typename T>
  void operator()(const T* x, const T* u, T* xdot) const {
    xdot[0] = x[0] * x[0] + u[0];
  }
};
using BlowUp = AutoDiffDynamics<BlowUpModel, 1, 1>;

EventControlLaw ZeroLaw(int m = 1) {
  return [m](int, double, const Vector&) { return Vector::Zero(m); };
}

Vector State(double y, double v) {
  Vector x(2);
  x << y, v;
  return x;
}

EventSimulatorOptions TightOptions() {
  EventSimulatorOptions options;
  options.rtol = 1e-11;
  options.atol = 1e-13;
  options.control_interval = 1e-2;
  return options;
}

// A ball bouncing on y = 0 with restitution e.
EventSimulator BouncingBall(double restitution, const EventSimulatorOptions& options,
                            CrossingDirection direction = CrossingDirection::kFalling) {
  std::vector<SimulatedMode> modes = {{"air", std::make_shared<PointMass>(PointMassModel{})}};
  ModeTransition bounce;
  bounce.name = "bounce";
  bounce.guard = [](const Vector& x) { return x[0]; };
  bounce.direction = direction;
  Matrix Gamma(2, 2);
  Gamma << 1, 0, 0, -restitution;
  bounce.reset = std::make_shared<AffineJump>(Gamma, Vector::Zero(2));
  bounce.completes_cycle = true;
  return EventSimulator(modes, {bounce}, options);
}

TEST(EventSimulator, FallingMassCrossesAtTheExactTime) {
  for (const auto method :
       {EventSimulatorOptions::Method::kAdams, EventSimulatorOptions::Method::kBdf}) {
    EventSimulatorOptions options = TightOptions();
    options.method = method;
    options.max_events = 1;
    const double y0 = 1.3;
    const SimulationResult r = BouncingBall(0.5, options).Simulate(0, State(y0, 0.0), ZeroLaw());
    ASSERT_EQ(r.termination, SimulationTermination::kEventLimit) << r.BriefReport();
    ASSERT_EQ(r.events.size(), 1u);
    const double exact = std::sqrt(2 * y0 / kGravity);
    // The crossing is located on the solution's interpolant: to a small multiple of the
    // integrator's tolerance (here 1e-11 relative on states of order 1).
    EXPECT_NEAR(r.events[0].time, exact, 1e-9);
    EXPECT_NEAR(r.events[0].state_before[0], 0.0, 1e-9);
    EXPECT_NEAR(r.events[0].state_before[1], -kGravity * exact, 1e-8);
    EXPECT_NEAR(r.events[0].state_after[1], 0.5 * kGravity * exact, 1e-8);
    EXPECT_EQ(r.events[0].from_mode, 0);
    EXPECT_EQ(r.events[0].to_mode, 0);
    EXPECT_EQ(r.completed_cycles, 1);
  }
}

TEST(EventSimulator, BouncesFollowTheRestitutionReset) {
  EventSimulatorOptions options = TightOptions();
  options.max_events = 6;
  const double y0 = 2.0, e = 0.7;
  const SimulationResult r = BouncingBall(e, options).Simulate(0, State(y0, 0.0), ZeroLaw());
  ASSERT_EQ(r.termination, SimulationTermination::kEventLimit) << r.BriefReport();
  ASSERT_EQ(r.events.size(), 6u);
  EXPECT_EQ(r.completed_cycles, 6);
  // Bounce k leaves with speed e^k v1 and flies 2 e^k v1 / g.
  const double v1 = std::sqrt(2 * kGravity * y0);
  double t = v1 / kGravity, speed = v1;
  for (int k = 0; k < 6; ++k) {
    EXPECT_NEAR(r.events[k].time, t, 1e-9 * (k + 1)) << "bounce " << k;
    EXPECT_NEAR(r.events[k].state_before[1], -speed, 1e-8 * (k + 1)) << "bounce " << k;
    EXPECT_NEAR(r.events[k].state_after[1], e * speed, 1e-8 * (k + 1)) << "bounce " << k;
    speed *= e;
    t += 2 * speed / kGravity;
  }
}

// A crossing that lands on a control sample (here exactly, y = 0.5 - t with samples every
// 0.25) must fire, whether CVODES sees the sign change or an exact zero at the sample.
TEST(EventSimulator, CrossingOnASampleInstantFires) {
  EventSimulatorOptions options = TightOptions();
  options.control_interval = 0.25;
  options.max_events = 1;
  std::vector<SimulatedMode> modes = {
      {"slide", std::make_shared<PointMass>(PointMassModel{0.0, 1.0})}};
  ModeTransition hit;
  hit.guard = [](const Vector& x) { return x[0]; };
  hit.direction = CrossingDirection::kFalling;
  const EventSimulator simulator(modes, {hit}, options);
  const SimulationResult r = simulator.Simulate(0, State(0.5, -1.0), ZeroLaw());
  ASSERT_EQ(r.events.size(), 1u) << r.BriefReport();
  EXPECT_NEAR(r.events[0].time, 0.5, 1e-10);
}

TEST(EventSimulator, ControlIsSampledAndHeldAndRestartsAtEvents) {
  EventSimulatorOptions options = TightOptions();
  options.control_interval = 0.1;
  options.max_events = 2;
  std::vector<double> times, times_in_mode;
  const EventControlLaw law = [&](int, double tau, const Vector&) {
    times_in_mode.push_back(tau);
    return Vector::Constant(1, 2.0);  // a constant thrust of 2 N on 1 kg
  };
  const double y0 = 1.0, e = 0.5;
  const SimulationResult r = BouncingBall(e, options).Simulate(0, State(y0, 0.0), law);
  ASSERT_EQ(r.events.size(), 2u) << r.BriefReport();
  const double a = kGravity - 2.0;
  const double t1 = std::sqrt(2 * y0 / a), t2 = t1 + 2 * e * a * t1 / a;
  EXPECT_NEAR(r.events[0].time, t1, 1e-9);
  EXPECT_NEAR(r.events[1].time, t2, 1e-9);
  // Samples at 0, 0.1, ... before the first event, then at t1 + 0, 0.1, ... (the clock
  // restarts at the event), none after the last event (the run ends there).
  ASSERT_EQ(r.control_samples, static_cast<long>(times_in_mode.size()));
  const int before = static_cast<int>(std::floor(t1 / 0.1)) + 1;
  const int after = static_cast<int>(std::floor((t2 - t1) / 0.1)) + 1;
  ASSERT_EQ(static_cast<int>(times_in_mode.size()), before + after);
  for (int k = 0; k < before; ++k) EXPECT_NEAR(times_in_mode[k], 0.1 * k, 1e-12);
  for (int k = 0; k < after; ++k) EXPECT_NEAR(times_in_mode[before + k], 0.1 * k, 1e-12);
  EXPECT_EQ(times_in_mode[before], 0.0);
  // Every control sample is recorded (sample_interval 0), then the final state.
  ASSERT_EQ(r.samples.size(), times_in_mode.size() + 1);
  EXPECT_NEAR(r.samples[before].time, t1, 1e-9);
  EXPECT_NEAR(r.samples[before + 1].time, t1 + 0.1, 1e-9);
  EXPECT_EQ(r.samples.back().time, r.final_time);
}

TEST(EventSimulator, SampleIntervalThinsTheRecord) {
  EventSimulatorOptions options = TightOptions();
  options.control_interval = 0.01;
  options.sample_interval = 0.05;
  options.max_time = 0.5;
  std::vector<SimulatedMode> modes = {
      {"free", std::make_shared<PointMass>(PointMassModel{0.0, 1.0})}};
  const EventSimulator simulator(modes, {}, options);
  const SimulationResult r = simulator.Simulate(0, State(0.0, 1.0), ZeroLaw());
  EXPECT_EQ(r.termination, SimulationTermination::kTimeLimit);
  EXPECT_DOUBLE_EQ(r.final_time, 0.5);
  EXPECT_NEAR(r.final_state[0], 0.5, 1e-10);
  EXPECT_EQ(r.control_samples, 50);
  // 0, 0.05, ..., 0.45 and the final state at 0.5.
  ASSERT_EQ(r.samples.size(), 11u);
  for (std::size_t k = 0; k < r.samples.size(); ++k) {
    EXPECT_NEAR(r.samples[k].time, 0.05 * k, 1e-12);
  }
}

TEST(EventSimulator, ForcePulsesChangeVelocityByImpulseOverMass) {
  const double mass = 2.5;
  std::vector<SimulatedMode> modes = {
      {"free", std::make_shared<PointMass>(PointMassModel{0.0, mass})}};
  EventSimulatorOptions options = TightOptions();
  options.control_interval = 0.01;
  options.max_time = 1.0;
  const EventSimulator simulator(modes, {}, options);
  // One pulse with edges between samples, one starting on a sample, and an overlap.
  const std::vector<ForcePulse> pulses = {{0.1234, 0.0567, Vector::Constant(1, 150.0)},
                                          {0.4, 0.05, Vector::Constant(1, -250.0)},
                                          {0.43, 0.1, Vector::Constant(1, 40.0)}};
  const ForceInputMap input_map = [mass](int, const Vector& x, const Vector& force) {
    Vector term = Vector::Zero(x.size());
    term[1] = force[0] / mass;
    return term;
  };
  const Disturbance disturbance = MakePulseDisturbance(pulses, input_map);
  EXPECT_EQ(disturbance.breakpoints.size(), 6u);
  const SimulationResult r = simulator.Simulate(0, State(0.0, 0.0), ZeroLaw(), disturbance);
  ASSERT_EQ(r.termination, SimulationTermination::kTimeLimit) << r.BriefReport();

  // Exact piecewise-quadratic motion: velocity and position at the end.
  double v = 0.0, y = 0.0;
  for (const ForcePulse& p : pulses) {
    const double dv = p.value[0] * p.duration / mass;
    v += dv;
    y += dv * (1.0 - p.start - 0.5 * p.duration);
  }
  EXPECT_NEAR(r.final_state[1], v, 1e-11);  // v' is piecewise constant: exact
  EXPECT_NEAR(r.final_state[0], y, 1e-9);   // the integrated position: to the tolerance
  // Before the first pulse nothing moves; after the first one v = F dt / m.
  for (const SimulationSample& s : r.samples) {
    if (s.time <= 0.1234) {
      EXPECT_EQ(s.x[1], 0.0) << "t = " << s.time;
    }
    if (s.time >= 0.1801 && s.time <= 0.4) {
      EXPECT_NEAR(s.x[1], 150.0 * 0.0567 / mass, 1e-11) << "t = " << s.time;
    }
  }
}

TEST(EventSimulator, FallPredicateEndsTheRun) {
  EventSimulatorOptions options = TightOptions();
  options.control_interval = 1e-3;
  std::vector<SimulatedMode> modes = {{"air", std::make_shared<PointMass>(PointMassModel{})}};
  const EventSimulator simulator(modes, {}, options);
  const FallPredicate low = [](int, double, const Vector& x) { return x[0] < 0.5; };
  const SimulationResult r = simulator.Simulate(0, State(1.0, 0.0), ZeroLaw(), {}, low);
  EXPECT_EQ(r.termination, SimulationTermination::kFall) << r.BriefReport();
  // Checked at the control samples: within one interval after y = 0.5.
  const double crossing = std::sqrt(2 * 0.5 / kGravity);
  EXPECT_GE(r.final_time, crossing);
  EXPECT_LE(r.final_time, crossing + 1e-3 + 1e-12);
  EXPECT_LT(r.final_state[0], 0.5);
}

TEST(EventSimulator, ModesMayChangeStateSize) {
  // Mode 0: a falling mass [y, v]; on y = 0 it becomes mode 1, a 1-state decay z' = -z + u
  // started from z = v (the impact speed).
  std::vector<SimulatedMode> modes = {{"air", std::make_shared<PointMass>(PointMassModel{})},
                                      {"decay", std::make_shared<BlowUp>(BlowUpModel{})}};
  ModeTransition land;
  land.from_mode = 0;
  land.to_mode = 1;
  land.guard = [](const Vector& x) { return x[0]; };
  land.direction = CrossingDirection::kFalling;
  Matrix Gamma(1, 2);
  Gamma << 0, -1e-3;  // z = -1e-3 v: small and positive; z' = z^2 stays tame
  land.reset = std::make_shared<AffineJump>(Gamma, Vector::Zero(1));
  EventSimulatorOptions options = TightOptions();
  options.max_time = 1.0;
  const EventSimulator simulator(modes, {land}, options);
  const SimulationResult r = simulator.Simulate(0, State(0.5, 0.0), ZeroLaw());
  ASSERT_EQ(r.termination, SimulationTermination::kTimeLimit) << r.BriefReport();
  ASSERT_EQ(r.events.size(), 1u);
  EXPECT_EQ(r.final_mode, 1);
  ASSERT_EQ(r.final_state.size(), 1);
  const double t1 = std::sqrt(2 * 0.5 / kGravity), z1 = 1e-3 * kGravity * t1;
  EXPECT_NEAR(r.final_state[0], z1 / (1 - z1 * (1.0 - t1)), 1e-10);
}

TEST(EventSimulator, NumericalFailureIsRecordedNotThrown) {
  std::vector<SimulatedMode> modes = {{"blow-up", std::make_shared<BlowUp>(BlowUpModel{})}};
  EventSimulatorOptions options = TightOptions();
  options.max_time = 2.0;
  options.control_interval = 0.5;
  const EventSimulator simulator(modes, {}, options);
  SimulationResult r;
  ASSERT_NO_THROW(r = simulator.Simulate(0, Vector::Constant(1, 1.0), ZeroLaw()));
  EXPECT_EQ(r.termination, SimulationTermination::kNumericalFailure) << r.BriefReport();
  EXPECT_NE(r.message.find("CVode"), std::string::npos) << r.message;
  EXPECT_LE(r.final_time, 1.0 + 1e-6);
  EXPECT_FALSE(r.samples.empty());

  // A non-finite control is a failure too.
  const EventControlLaw nan_law = [](int, double tau, const Vector&) {
    return Vector::Constant(1, tau > 0.7 ? std::numeric_limits<double>::quiet_NaN() : 0.0);
  };
  const SimulationResult s = simulator.Simulate(0, Vector::Constant(1, 0.1), nan_law);
  EXPECT_EQ(s.termination, SimulationTermination::kNumericalFailure);
  EXPECT_NE(s.message.find("control law"), std::string::npos) << s.message;
  EXPECT_NEAR(s.final_time, 1.0, 1e-12);
}

void ExpectInvalidOption(const std::string& option, const EventSimulatorOptions& options) {
  std::string error;
  EXPECT_FALSE(options.IsValid(&error)) << option;
  EXPECT_NE(error.find(option), std::string::npos) << error;
  std::vector<SimulatedMode> modes = {{"air", std::make_shared<PointMass>(PointMassModel{})}};
  try {
    EventSimulator simulator(modes, {}, options);
    ADD_FAILURE() << "no exception for " << option;
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(option), std::string::npos) << e.what();
  }
}

TEST(EventSimulator, InvalidOptionsThrowNamingTheOption) {
  std::string error;
  EXPECT_TRUE(EventSimulatorOptions{}.IsValid(&error)) << error;
  auto with = [](auto change) {
    EventSimulatorOptions o;
    change(o);
    return o;
  };
  ExpectInvalidOption("rtol", with([](auto& o) { o.rtol = 0.0; }));
  ExpectInvalidOption("rtol", with([](auto& o) { o.rtol = 1.5; }));
  ExpectInvalidOption("atol", with([](auto& o) { o.atol = -1.0; }));
  ExpectInvalidOption("max_time", with([](auto& o) { o.max_time = 0.0; }));
  ExpectInvalidOption("max_time",
                      with([](auto& o) { o.max_time = std::numeric_limits<double>::infinity(); }));
  ExpectInvalidOption("control_interval", with([](auto& o) { o.control_interval = -1e-3; }));
  ExpectInvalidOption("sample_interval", with([](auto& o) { o.sample_interval = -1.0; }));
  ExpectInvalidOption("max_events", with([](auto& o) { o.max_events = 0; }));
  ExpectInvalidOption("max_internal_steps", with([](auto& o) { o.max_internal_steps = 0; }));
  ExpectInvalidOption("max_step", with([](auto& o) { o.max_step = -0.1; }));
  ExpectInvalidOption("min_event_interval", with([](auto& o) { o.min_event_interval = -1.0; }));
}

// Zeno: with restitution 0.8 and the default options, the bounces shrink until (after 63 of
// them) CVODES locates a crossing where the ball already moves up on the far side of the
// floor; the reset sends it down, CVODES sees no further sign change, and the run used to end
// "time limit at t = 10" with the ball at y = -172 m.
TEST(EventSimulator, AResetThatLosesTheGuardIsZeno) {
  const SimulationResult r =
      BouncingBall(0.8, EventSimulatorOptions{}).Simulate(0, State(1.0, 0.0), ZeroLaw());
  EXPECT_EQ(r.termination, SimulationTermination::kZeno) << r.BriefReport();
  EXPECT_NE(r.message.find("transition 0 (bounce): the reset at t = "), std::string::npos)
      << r.message;
  EXPECT_NE(r.message.find("the guard would be lost"), std::string::npos) << r.message;
  EXPECT_GT(r.final_state[0], -1e-9);  // stopped at the floor, not below it
  EXPECT_LT(r.final_time, 4.1);        // the bounces accumulate at t = 4.064
  EXPECT_EQ(ToString(r.termination), "Zeno");
}

TEST(EventSimulator, AccumulatingEventsAreZeno) {
  EventSimulatorOptions options;
  options.min_event_interval = 1e-3;  // flights shrink below 1 ms after about 30 bounces
  const SimulationResult r = BouncingBall(0.8, options).Simulate(0, State(1.0, 0.0), ZeroLaw());
  EXPECT_EQ(r.termination, SimulationTermination::kZeno) << r.BriefReport();
  EXPECT_NE(r.message.find("events accumulating: transition 0 (bounce)"), std::string::npos)
      << r.message;
  ASSERT_GE(r.events.size(), 2u);
  EXPECT_LT(r.events.back().time - r.events[r.events.size() - 2].time, 1e-3);
  EXPECT_GT(r.events.size(), 25u);
  EXPECT_LT(r.events.size(), 40u);
}

// A reset returning one entry for two states threw nothing and read past the buffer.
class ShortReset : public JumpMap {
 public:
  int input_size() const override { return 2; }
  int output_size() const override { return 2; }
  void Evaluate(const ConstVectorRef& x, Vector* x_plus, Matrix*) const override {
    *x_plus = x.head(1);
  }
};

TEST(EventSimulator, AWronglySizedResetThrowsNamingTheTransition) {
  std::vector<SimulatedMode> modes = {{"air", std::make_shared<PointMass>(PointMassModel{})}};
  ModeTransition bounce;
  bounce.name = "bounce";
  bounce.guard = [](const Vector& x) { return x[0]; };
  bounce.direction = CrossingDirection::kFalling;
  bounce.reset = std::make_shared<ShortReset>();
  const EventSimulator simulator(modes, {bounce}, TightOptions());
  try {
    simulator.Simulate(0, State(1.0, 0.0), ZeroLaw());
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(),
                 "transition 0 (bounce) reset JumpMap::Evaluate: x_plus has size 1: expected 2");
  }
}

TEST(EventSimulator, InconsistentSystemsThrow) {
  const auto air = std::make_shared<PointMass>(PointMassModel{});
  const auto decay = std::make_shared<BlowUp>(BlowUpModel{});
  auto guard = [](const Vector& x) { return x[0]; };
  EXPECT_THROW(EventSimulator({}, {}), std::invalid_argument);
  EXPECT_THROW(EventSimulator({{"none", nullptr}}, {}), std::invalid_argument);
  ModeTransition bad_mode;
  bad_mode.to_mode = 3;
  bad_mode.guard = guard;
  try {
    EventSimulator({{"air", air}}, {bad_mode});
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("to_mode = 3"), std::string::npos) << e.what();
  }
  ModeTransition no_guard;
  EXPECT_THROW(EventSimulator({{"air", air}}, {no_guard}), std::invalid_argument);
  // Identity reset between modes of sizes 2 and 1.
  ModeTransition sizes;
  sizes.to_mode = 1;
  sizes.guard = guard;
  EXPECT_THROW(EventSimulator({{"air", air}, {"decay", decay}}, {sizes}), std::invalid_argument);
  sizes.reset = std::make_shared<AffineJump>(AffineJump::Identity(2));
  EXPECT_THROW(EventSimulator({{"air", air}, {"decay", decay}}, {sizes}), std::invalid_argument);

  const EventSimulator simulator({{"air", air}}, {});
  EXPECT_THROW(simulator.Simulate(1, State(0, 0), ZeroLaw()), std::invalid_argument);
  EXPECT_THROW(simulator.Simulate(0, Vector::Zero(3), ZeroLaw()), std::invalid_argument);
  EXPECT_THROW(simulator.Simulate(0, State(NAN, 0), ZeroLaw()), std::invalid_argument);
  EXPECT_THROW(simulator.Simulate(0, State(0, 0), nullptr), std::invalid_argument);
  // A law returning the wrong size is bad input.
  EXPECT_THROW(simulator.Simulate(0, State(0, 0), ZeroLaw(2)), std::invalid_argument);
  // So is a disturbance term of the wrong size, even though CVODES calls it.
  Disturbance wrong;
  wrong.term = [](int, double, const Vector&) { return Vector::Zero(5); };
  EXPECT_THROW(simulator.Simulate(0, State(0, 0), ZeroLaw(), wrong), std::invalid_argument);
  EXPECT_THROW(MakePulseDisturbance({{0.0, 0.0, Vector::Ones(1)}},
                                    [](int, const Vector& x, const Vector&) { return x; }),
               std::invalid_argument);
  EXPECT_THROW(MakePulseDisturbance({}, nullptr), std::invalid_argument);
}

}  // namespace
}  // namespace multiphase
