// What the event-based simulator (event_simulator.cc) samples: a control law on its own clock,
// or a Policy at its phases' steps, each told of the events. Internal to hybrid/.
#ifndef MULTIPHASE_HYBRID_SAMPLED_CONTROLLER_H_
#define MULTIPHASE_HYBRID_SAMPLED_CONTROLLER_H_

#include <string>

#include "core/types.h"
#include "hybrid/event_simulator.h"
#include "hybrid/hybrid_system.h"
#include "hybrid/policy.h"
#include "integrators/validation.h"

namespace multiphase {
namespace internal {

// A sampled controller as the simulation loop sees it: the control at a sample, when the next
// sample is due, and what an event does to its clock.
class SampledController {
 public:
  virtual ~SampledController() = default;
  // The control at a sample at time t in `mode`.
  virtual Vector Control(int mode, double t, const Vector& x) = 0;
  // When the sample after the current one is due.
  virtual double NextSample() const = 0;
  // The current sample's hold ended without an event.
  virtual void Advance() = 0;
  // An event at t into to_mode; false, with a message, if the controller cannot follow it.
  virtual bool OnEvent(int to_mode, double t, std::string* message) = 0;
};

// A law sampled every `interval`, its clock restarting at each event.
class LawController : public SampledController {
 public:
  LawController(const EventControlLaw& law, double interval, double t0)
      : law_(law), interval_(interval), origin_(t0) {}
  Vector Control(int mode, double t, const Vector& x) override {
    return law_(mode, t - origin_, x);
  }
  double NextSample() const override {
    return origin_ + static_cast<double>(index_ + 1) * interval_;
  }
  void Advance() override { ++index_; }
  bool OnEvent(int, double t, std::string*) override {
    origin_ = t;
    index_ = 0;
    return true;
  }

 private:
  const EventControlLaw& law_;
  double interval_;
  double origin_;   // When the current mode was entered.
  long index_ = 0;  // Control samples since origin_.
};

// A policy sampled at its current phase's step; see EventSimulator::Simulate.
class PolicyController : public SampledController {
 public:
  PolicyController(const HybridSystem& system, const Policy& policy, int phase, double t0)
      : system_(system), policy_(policy), phase_(phase), origin_(t0) {}
  Vector Control(int, double t, const Vector& x) override {
    return policy_.ControlAtTime(phase_, t - origin_, x);
  }
  double NextSample() const override {
    if (by_schedule() && index_ + 1 >= policy_.steps(phase_) && policy_.NextPhase(phase_) >= 0) {
      return origin_ + policy_.duration(phase_);  // the next phase starts on the schedule
    }
    return origin_ + static_cast<double>(index_ + 1) * policy_.step_length(phase_);
  }
  void Advance() override {
    if (by_schedule() && index_ + 1 >= policy_.steps(phase_) && policy_.NextPhase(phase_) >= 0) {
      origin_ += policy_.duration(phase_);
      phase_ = policy_.NextPhase(phase_);
      index_ = 0;
      return;
    }
    ++index_;
  }
  bool OnEvent(int to_mode, double t, std::string* message) override {
    if (by_schedule()) return true;  // the schedule, not the event, decides the phase
    const int next = policy_.NextPhase(phase_);
    if (next < 0) {
      *message = "the event at t = " + FormatNumber(t) + " into " + system_.ModeLabel(to_mode) +
                 " comes after the last phase (" + std::to_string(phase_) +
                 ") of a non-cyclic policy";
      return false;
    }
    if (policy_.mode(next) != to_mode) {
      *message = "the event at t = " + FormatNumber(t) + " leads into " +
                 system_.ModeLabel(to_mode) + ", but the policy's next phase (" +
                 std::to_string(next) + ") runs " + system_.ModeLabel(policy_.mode(next));
      return false;
    }
    phase_ = next;
    origin_ = t;
    index_ = 0;
    return true;
  }

 private:
  bool by_schedule() const { return policy_.options().indexing == PolicyIndexing::kTimeInPhase; }

  const HybridSystem& system_;
  const Policy& policy_;
  int phase_;
  double origin_;   // When the current phase started.
  long index_ = 0;  // Control samples since origin_.
};

}  // namespace internal
}  // namespace multiphase

#endif  // MULTIPHASE_HYBRID_SAMPLED_CONTROLLER_H_
