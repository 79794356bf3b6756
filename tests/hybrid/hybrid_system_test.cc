// HybridSystem: its validation messages, the transition graph queries and the labels.
#include "hybrid/hybrid_system.h"

#include <gtest/gtest.h>

#include <memory>
#include <stdexcept>
#include <string>

#include "models/test_models.h"

namespace multiphase {
namespace {

// A damped pendulum (2 states) that stops into a 1-state decay.
struct Decay {  // z' = -z + u
  template <typename T>
  void operator()(const T* x, const T* u, T* xdot) const {
    xdot[0] = -x[0] + u[0];
  }
};

HybridSystem TwoModes() {
  HybridSystem system;
  system.AddMode("swing", std::make_shared<DampedPendulum>(DampedPendulumModel{9.81, 0.1, 1.0}));
  system.AddMode("rest", std::make_shared<AutoDiffDynamics<Decay, 1, 1>>(Decay{}));
  Transition stop;
  stop.name = "stop";
  stop.from_mode = 0;
  stop.to_mode = 1;
  stop.guard = std::make_shared<AffineGuard>(Eigen::Vector2d(1.0, 0.0), 0.0);
  stop.jump = std::make_shared<AffineJump>(Eigen::RowVector2d(0.0, 1.0), Vector::Zero(1));
  system.AddTransition(stop);
  return system;
}

void ExpectInvalid(const HybridSystem& system, const std::string& message) {
  try {
    system.Validate();
    ADD_FAILURE() << "expected std::invalid_argument: " << message;
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), message);
  }
}

TEST(HybridSystem, AddReturnsIndicesAndTheGraphIsQueried) {
  HybridSystem system = TwoModes();
  EXPECT_NO_THROW(system.Validate());
  EXPECT_EQ(system.mode_count(), 2);
  Transition back;
  back.from_mode = 1;
  back.to_mode = 0;
  back.jump = std::make_shared<AffineJump>(Eigen::Vector2d(1.0, 0.0), Vector::Zero(2));
  EXPECT_EQ(system.AddTransition(back), 1);
  EXPECT_NO_THROW(system.Validate());  // no guard: allowed (a switch at an instant)
  EXPECT_EQ(system.TransitionsFrom(0), std::vector<int>{0});
  EXPECT_EQ(system.TransitionsFrom(1), std::vector<int>{1});
  EXPECT_EQ(system.FindTransition(1, 0), 1);
  EXPECT_EQ(system.ModeLabel(1), "mode 1 (rest)");
  EXPECT_EQ(system.TransitionLabel(0), "transition 0 (stop)");
  EXPECT_EQ(system.TransitionLabel(1), "transition 1");
  EXPECT_EQ(system.ModeLabel(7), "mode 7");  // labels do not check the index
}

TEST(HybridSystem, FindTransitionThrowsOnNoneAndOnSeveral) {
  HybridSystem system = TwoModes();
  try {
    system.FindTransition(1, 0);
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(),
                 "hybrid system has no transition from mode 1 (rest) to mode 0 (swing): "
                 "expected one");
  }
  system.AddTransition(system.transitions[0]);
  EXPECT_THROW(system.FindTransition(0, 1), std::invalid_argument);
}

TEST(HybridSystem, RejectsEachKindOfBadInput) {
  ExpectInvalid(HybridSystem{}, "hybrid system has no modes: expected at least 1");
  HybridSystem s = TwoModes();
  s.modes[1].dynamics = nullptr;
  ExpectInvalid(s, "mode 1 (rest) has no dynamics");
  s = TwoModes();
  s.transitions[0].to_mode = 2;
  ExpectInvalid(s, "transition 0 (stop) to_mode = 2: expected in [0, 1]");
  s = TwoModes();
  s.transitions[0].from_mode = -1;
  ExpectInvalid(s, "transition 0 (stop) from_mode = -1: expected in [0, 1]");
  s = TwoModes();
  s.transitions[0].guard = std::make_shared<AffineGuard>(Vector::Ones(3), 0.0);
  ExpectInvalid(s, "transition 0 (stop) guard state size has size 3: expected 2");
  s = TwoModes();
  s.transitions[0].jump = std::make_shared<AffineJump>(AffineJump::Identity(2));
  ExpectInvalid(s, "transition 0 (stop) jump output size has size 2: expected 1");
  s = TwoModes();
  s.transitions[0].jump = nullptr;
  ExpectInvalid(s, "transition 0 (stop) (identity jump) state size after has size 1: expected 2");
}

}  // namespace
}  // namespace multiphase
