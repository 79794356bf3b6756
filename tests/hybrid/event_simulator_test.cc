// The event-based simulator against cases with known answers: a falling point mass (crossing
// time sqrt(2 y0 / g)) and its bounces under a restitution reset, force pulses (velocity change
// F dt / m), the zero-order-hold clock, fall and time limits, bad input, numerical failure.
#include "hybrid/event_simulator.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "integrators/autodiff.h"
#include "tests/test_support.h"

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

std::shared_ptr<const HybridSystem> SystemOf(std::vector<Mode> modes,
                                             std::vector<Transition> transitions = {}) {
  auto system = std::make_shared<HybridSystem>();
  system->modes = std::move(modes);
  system->transitions = std::move(transitions);
  return system;
}

// g = y on the states [y, v].
std::shared_ptr<const Guard> HeightGuard() {
  return std::make_shared<AffineGuard>(Eigen::Vector2d(1.0, 0.0), 0.0);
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
  std::vector<Mode> modes = {{"air", std::make_shared<PointMass>(PointMassModel{})}};
  Transition bounce;
  bounce.name = "bounce";
  bounce.guard = HeightGuard();
  bounce.direction = direction;
  Matrix Gamma(2, 2);
  Gamma << 1, 0, 0, -restitution;
  bounce.jump = std::make_shared<AffineJump>(Gamma, Vector::Zero(2));
  bounce.completes_cycle = true;
  return EventSimulator(SystemOf(modes, {bounce}), options);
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
  std::vector<Mode> modes = {{"slide", std::make_shared<PointMass>(PointMassModel{0.0, 1.0})}};
  Transition hit;
  hit.guard = HeightGuard();
  hit.direction = CrossingDirection::kFalling;
  const EventSimulator simulator(SystemOf(modes, {hit}), options);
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
  std::vector<Mode> modes = {{"free", std::make_shared<PointMass>(PointMassModel{0.0, 1.0})}};
  const EventSimulator simulator(SystemOf(modes, {}), options);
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
  std::vector<Mode> modes = {{"free", std::make_shared<PointMass>(PointMassModel{0.0, mass})}};
  EventSimulatorOptions options = TightOptions();
  options.control_interval = 0.01;
  options.max_time = 1.0;
  const EventSimulator simulator(SystemOf(modes, {}), options);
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
  std::vector<Mode> modes = {{"air", std::make_shared<PointMass>(PointMassModel{})}};
  const EventSimulator simulator(SystemOf(modes, {}), options);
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
  std::vector<Mode> modes = {{"air", std::make_shared<PointMass>(PointMassModel{})},
                             {"decay", std::make_shared<BlowUp>(BlowUpModel{})}};
  Transition land;
  land.from_mode = 0;
  land.to_mode = 1;
  land.guard = HeightGuard();
  land.direction = CrossingDirection::kFalling;
  Matrix Gamma(1, 2);
  Gamma << 0, -1e-3;  // z = -1e-3 v: small and positive; z' = z^2 stays tame
  land.jump = std::make_shared<AffineJump>(Gamma, Vector::Zero(1));
  EventSimulatorOptions options = TightOptions();
  options.max_time = 1.0;
  const EventSimulator simulator(SystemOf(modes, {land}), options);
  const SimulationResult r = simulator.Simulate(0, State(0.5, 0.0), ZeroLaw());
  ASSERT_EQ(r.termination, SimulationTermination::kTimeLimit) << r.BriefReport();
  ASSERT_EQ(r.events.size(), 1u);
  EXPECT_EQ(r.final_mode, 1);
  ASSERT_EQ(r.final_state.size(), 1);
  const double t1 = std::sqrt(2 * 0.5 / kGravity), z1 = 1e-3 * kGravity * t1;
  EXPECT_NEAR(r.final_state[0], z1 / (1 - z1 * (1.0 - t1)), 1e-10);
}

TEST(EventSimulator, NumericalFailureIsRecordedNotThrown) {
  std::vector<Mode> modes = {{"blow-up", std::make_shared<BlowUp>(BlowUpModel{})}};
  EventSimulatorOptions options = TightOptions();
  options.max_time = 2.0;
  options.control_interval = 0.5;
  const EventSimulator simulator(SystemOf(modes, {}), options);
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

// y' = NaN below y = 0.5 (a model with a singular region), or a throw there.
class SingularBelowHalf : public Dynamics {
 public:
  explicit SingularBelowHalf(bool throws) : throws_(throws) {}
  int state_size() const override { return 2; }
  int control_size() const override { return 1; }
  void Evaluate(const ConstVectorRef& x, const ConstVectorRef& u, Vector* f, Matrix* fx,
                Matrix* fu) const override {
    inner_.Evaluate(x, u, f, fx, fu);
    if (x[0] >= 0.5) return;
    if (throws_) throw std::runtime_error("model undefined below 0.5");
    (*f)[1] = std::numeric_limits<double>::quiet_NaN();
  }

 private:
  PointMass inner_{PointMassModel{}};
  bool throws_;
};

// The first non-finite evaluation (or the model's exception) ends the run at once, named,
// instead of CVODES shrinking its step against it until CV_TOO_MUCH_WORK.
TEST(EventSimulator, AModelFailureIsNamedAtOnce) {
  for (const bool throws : {false, true}) {
    std::vector<Mode> modes = {{"singular", std::make_shared<SingularBelowHalf>(throws)}};
    const EventSimulator simulator(SystemOf(modes, {}), TightOptions());
    const SimulationResult r = simulator.Simulate(0, State(1.0, 0.0), ZeroLaw());
    EXPECT_EQ(r.termination, SimulationTermination::kNumericalFailure) << r.BriefReport();
    EXPECT_EQ(r.message.find("CV_TOO_MUCH_WORK"), std::string::npos) << r.message;
    EXPECT_NE(r.message.find(throws ? "model undefined below 0.5"
                                    : "mode 0 (singular): non-finite right-hand side ["),
              std::string::npos)
        << r.message;
    EXPECT_LT(r.internal_steps, 1000) << r.BriefReport();
    EXPECT_NEAR(r.final_time, std::sqrt(2 * 0.5 / kGravity), 0.05) << r.BriefReport();
  }
}

void ExpectInvalidOption(const std::string& option, const EventSimulatorOptions& options) {
  std::string error;
  EXPECT_FALSE(options.IsValid(&error)) << option;
  EXPECT_NE(error.find(option), std::string::npos) << error;
  std::vector<Mode> modes = {{"air", std::make_shared<PointMass>(PointMassModel{})}};
  try {
    EventSimulator simulator(SystemOf(modes, {}), options);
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
  std::vector<Mode> modes = {{"air", std::make_shared<PointMass>(PointMassModel{})}};
  Transition bounce;
  bounce.name = "bounce";
  bounce.guard = HeightGuard();
  bounce.direction = CrossingDirection::kFalling;
  bounce.jump = std::make_shared<ShortReset>();
  const EventSimulator simulator(SystemOf(modes, {bounce}), TightOptions());
  try {
    simulator.Simulate(0, State(1.0, 0.0), ZeroLaw());
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(),
                 "transition 0 (bounce) jump JumpMap::Evaluate: x_plus has size 1: expected 2");
  }
}

TEST(EventSimulator, InconsistentSystemsThrow) {
  const auto air = std::make_shared<PointMass>(PointMassModel{});
  const auto decay = std::make_shared<BlowUp>(BlowUpModel{});
  const auto guard = HeightGuard();
  EXPECT_THROW(EventSimulator(nullptr), std::invalid_argument);
  EXPECT_THROW(EventSimulator(SystemOf({})), std::invalid_argument);
  EXPECT_THROW(EventSimulator(SystemOf({{"none", nullptr}})), std::invalid_argument);
  Transition bad_mode;
  bad_mode.to_mode = 3;
  bad_mode.guard = guard;
  try {
    EventSimulator(SystemOf({{"air", air}}, {bad_mode}));
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("to_mode = 3"), std::string::npos) << e.what();
  }
  Transition no_guard;
  no_guard.name = "instant";
  try {
    EventSimulator(SystemOf({{"air", air}}, {no_guard}));
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(),
                 "transition 0 (instant) has no guard: the event simulator needs one on every "
                 "transition");
  }
  // Identity reset between modes of sizes 2 and 1.
  Transition sizes;
  sizes.to_mode = 1;
  sizes.guard = guard;
  EXPECT_THROW(EventSimulator(SystemOf({{"air", air}, {"decay", decay}}, {sizes})),
               std::invalid_argument);
  sizes.jump = std::make_shared<AffineJump>(AffineJump::Identity(2));
  EXPECT_THROW(EventSimulator(SystemOf({{"air", air}, {"decay", decay}}, {sizes})),
               std::invalid_argument);

  const EventSimulator simulator(SystemOf({{"air", air}}));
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

namespace multiphase {
namespace {

// The bouncing ball's system as a problem of two phases on its one mode (a fall of 3 steps of
// 0.1 s, a bounce of 10 steps of 0.05 s, joined by the bounce), with a policy of constant
// controls 1 and 2 (zero gains): the control held tells the phase, the samples its clock.
struct BallPolicy {
  std::shared_ptr<const HybridSystem> system;
  HybridProblem problem;
  Trajectory reference;
};

BallPolicy MakeBallPolicy() {
  auto system = std::make_shared<HybridSystem>();
  system->AddMode("air", std::make_shared<PointMass>(PointMassModel{}));
  Transition bounce;
  bounce.name = "bounce";
  bounce.guard = HeightGuard();
  bounce.direction = CrossingDirection::kFalling;
  bounce.jump =
      std::make_shared<AffineJump>(Eigen::Vector2d(1.0, -0.7).asDiagonal(), Vector::Zero(2));
  bounce.completes_cycle = true;
  system->AddTransition(bounce);
  BallPolicy b;
  b.system = system;
  b.problem.system = system;
  b.problem.initial_state = State(1.0, 0.0);
  for (const auto& [steps, duration] : {std::pair<int, double>{3, 0.3}, {10, 0.5}}) {
    Phase phase;
    phase.steps = steps;
    phase.duration = duration;
    b.problem.phases.push_back(phase);
    PhaseTrajectory pt;
    pt.x.assign(steps + 1, State(0.0, 0.0));
    pt.u.assign(steps, Vector::Constant(1, static_cast<double>(b.reference.phases.size() + 1)));
    b.reference.phases.push_back(pt);
  }
  b.problem.switches.resize(1);
  return b;
}

// y'' = u1 + u2: a mode with two controls.
struct Push2 {
  template <typename T>
  void operator()(const T* x, const T* u, T* xdot) const {
    xdot[0] = x[1];
    xdot[1] = u[0] + u[1];
  }
};

Policy ZeroGainPolicy(const BallPolicy& b, const PolicyOptions& options) {
  std::vector<std::vector<Matrix>> gains;
  for (const Phase& phase : b.problem.phases) gains.emplace_back(phase.steps, Matrix::Zero(1, 2));
  return Policy(b.problem, b.reference, gains, options);
}

// Indexed by events and cyclic: each bounce starts the other phase, whose samples follow at its
// own step from the bounce; one run covers every phase.
TEST(EventSimulatorPolicy, EachEventStartsThePolicysNextPhaseAndItsClock) {
  const BallPolicy b = MakeBallPolicy();
  PolicyOptions options;
  options.indexing = PolicyIndexing::kTimeSinceEvent;
  options.cyclic = true;
  EventSimulatorOptions sim = TightOptions();
  sim.max_events = 3;
  const SimulationResult r =
      EventSimulator(b.system, sim).Simulate(State(1.0, 0.0), ZeroGainPolicy(b, options));
  ASSERT_EQ(r.termination, SimulationTermination::kEventLimit) << r.BriefReport();
  ASSERT_EQ(r.events.size(), 3u);
  std::vector<double> starts = {0.0};
  for (const SimulationEvent& e : r.events) starts.push_back(e.time);
  const double h[] = {0.1, 0.05};
  for (std::size_t i = 0; i + 1 < r.samples.size(); ++i) {  // the last one is the final state
    const SimulationSample& s = r.samples[i];
    int segment = 0;
    while (segment + 1 < static_cast<int>(starts.size()) && s.time >= starts[segment + 1])
      ++segment;
    const int phase = segment % 2;
    EXPECT_EQ(s.u[0], phase + 1.0) << "t = " << s.time;
    const double steps = (s.time - starts[segment]) / h[phase];
    EXPECT_NEAR(steps, std::round(steps), 1e-9) << "t = " << s.time;
  }
  // With one sample clock (a law at 0.1 s) the bounce phase would be sampled half as often.
  int bounce_samples = 0;
  for (const SimulationSample& s : r.samples) bounce_samples += s.u.size() && s.u[0] == 2.0;
  EXPECT_GT(bounce_samples, 1 + (r.events[1].time - r.events[0].time) / 0.1);
}

TEST(EventSimulatorPolicy, AnEventPastANonCyclicPolicyIsAMismatch) {
  const BallPolicy b = MakeBallPolicy();
  PolicyOptions options;
  options.indexing = PolicyIndexing::kTimeSinceEvent;
  const SimulationResult r = EventSimulator(b.system, TightOptions())
                                 .Simulate(State(1.0, 0.0), ZeroGainPolicy(b, options));
  EXPECT_EQ(r.termination, SimulationTermination::kPolicyMismatch) << r.BriefReport();
  ASSERT_EQ(r.events.size(), 2u);
  EXPECT_TRUE(
      testing::Contains(r.message, "comes after the last phase (1) of a non-cyclic policy"));
  EXPECT_EQ(ToString(r.termination), "policy mismatch");
}

// Indexed by the schedule: phase 1 starts at 0.3 s whatever the ball does; the bounce (near
// 0.48 s) is one extra sample.
TEST(EventSimulatorPolicy, TimeInPhaseFollowsTheNominalSchedule) {
  const BallPolicy b = MakeBallPolicy();
  EventSimulatorOptions sim = TightOptions();
  sim.max_time = 1.0;
  const SimulationResult r =
      EventSimulator(b.system, sim)
          .Simulate(State(1.0, 0.0), ZeroGainPolicy(b, PolicyOptions{}), {}, nullptr, 2.0);
  ASSERT_EQ(r.termination, SimulationTermination::kTimeLimit) << r.BriefReport();
  ASSERT_EQ(r.events.size(), 1u);
  const double bounce = r.events[0].time - 2.0;
  EXPECT_GT(bounce, 0.3);
  EXPECT_LT(bounce, 0.8);
  std::vector<double> expected = {0.0, 0.1, 0.2};  // then 0.3 + 0.05 k, on past 0.8 s
  for (int k = 0; 0.3 + 0.05 * k < 1.0 - 1e-9; ++k) expected.push_back(0.3 + 0.05 * k);
  expected.push_back(bounce);
  std::sort(expected.begin(), expected.end());
  ASSERT_EQ(r.samples.size(), expected.size() + 1) << r.BriefReport();
  for (std::size_t i = 0; i < expected.size(); ++i) {
    EXPECT_NEAR(r.samples[i].time - 2.0, expected[i], 1e-9) << i;
    EXPECT_EQ(r.samples[i].u[0], expected[i] < 0.3 - 1e-9 ? 1.0 : 2.0) << i;
  }
}

TEST(EventSimulatorPolicy, EventSamplesCanBeKeptInAThinnedRecord) {
  const BallPolicy b = MakeBallPolicy();
  PolicyOptions options;
  options.indexing = PolicyIndexing::kTimeSinceEvent;
  options.cyclic = true;
  EventSimulatorOptions sim = TightOptions();
  sim.max_events = 2;
  sim.sample_interval = 10.0;  // only the first sample, and the final state
  const Policy policy = ZeroGainPolicy(b, options);
  EXPECT_EQ(EventSimulator(b.system, sim).Simulate(State(1.0, 0.0), policy).samples.size(), 2u);
  sim.record_event_samples = true;  // and the first sample after each event
  const SimulationResult r = EventSimulator(b.system, sim).Simulate(State(1.0, 0.0), policy);
  ASSERT_EQ(r.events.size(), 2u);
  ASSERT_EQ(r.samples.size(), 3u) << r.BriefReport();  // the run ends at the second event
  EXPECT_EQ(r.samples[1].time, r.events[0].time);
  EXPECT_EQ(r.samples[1].u[0], 2.0);
}

TEST(EventSimulatorPolicy, RejectsAPolicyThatDoesNotFitTheSystem) {
  const BallPolicy b = MakeBallPolicy();
  const Policy policy = ZeroGainPolicy(b, PolicyOptions{});
  const EventSimulator simulator(b.system, TightOptions());
  EXPECT_THROW(simulator.Simulate(State(1.0, 0.0), Policy()), std::invalid_argument);
  EXPECT_THROW(simulator.Simulate(State(1.0, 0.0), policy, {}, nullptr, 0.0, 2),
               std::invalid_argument);
  EXPECT_THROW(simulator.Simulate(Vector::Zero(3), policy), std::invalid_argument);
  // A system whose mode takes two controls.
  auto two_controls = std::make_shared<HybridSystem>(*b.system);
  two_controls->modes[0].dynamics = std::make_shared<AutoDiffDynamics<Push2, 2, 2>>(Push2{});
  EXPECT_THROW(EventSimulator(two_controls, TightOptions()).Simulate(State(1.0, 0.0), policy),
               std::invalid_argument);
}

}  // namespace
}  // namespace multiphase

namespace multiphase {
namespace {

// A batch on two threads gives, run by run, what each run gives alone.
TEST(SimulatePolicies, MatchesTheRunsOneByOneInTheirOrder) {
  const BallPolicy b = MakeBallPolicy();
  PolicyOptions options;
  options.indexing = PolicyIndexing::kTimeSinceEvent;
  options.cyclic = true;
  std::vector<PolicyRun> runs;
  for (const double y0 : {1.0, 0.5, 2.0, 1.5}) {
    PolicyRun run;
    run.options = TightOptions();
    run.options.max_events = y0 == 2.0 ? 1 : 4;
    run.x0 = State(y0, 0.0);
    run.policy = ZeroGainPolicy(b, options);
    runs.push_back(run);
  }
  const std::vector<SimulationResult> batch = SimulatePolicies(b.system, runs, 2);
  ASSERT_EQ(batch.size(), runs.size());
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const SimulationResult alone =
        EventSimulator(b.system, runs[i].options).Simulate(runs[i].x0, runs[i].policy);
    ASSERT_EQ(batch[i].events.size(), alone.events.size()) << i;
    for (std::size_t k = 0; k < alone.events.size(); ++k)
      EXPECT_EQ(batch[i].events[k].time, alone.events[k].time) << i;
    EXPECT_EQ(batch[i].final_state, alone.final_state) << i;
  }
  EXPECT_EQ(batch[2].events.size(), 1u);
  EXPECT_TRUE(SimulatePolicies(b.system, {}, 2).empty());
}

TEST(SimulatePolicies, RethrowsABadRunAndRejectsNoThreads) {
  const BallPolicy b = MakeBallPolicy();
  PolicyRun run;
  run.options = TightOptions();
  run.x0 = State(1.0, 0.0);
  run.policy = ZeroGainPolicy(b, PolicyOptions{});
  EXPECT_THROW(SimulatePolicies(b.system, {run}, 0), std::invalid_argument);
  PolicyRun bad = run;
  bad.x0 = Vector::Zero(3);
  EXPECT_THROW(SimulatePolicies(b.system, {run, bad, run}, 2), std::invalid_argument);
}

}  // namespace
}  // namespace multiphase
