#include "models/hopper_analysis.h"

#include <cmath>
#include <stdexcept>
#include <utility>

#include "integrators/validation.h"

namespace multiphase {
using namespace hopper;  // this file's states and transitions

SimulationResult SimulatePassiveHopper(const std::shared_ptr<const HybridSystem>& system,
                                       const HopperInitialCondition& initial,
                                       EventSimulatorOptions options, double duration) {
  options.max_time = options.control_interval = duration;  // one hold of u over the whole run
  const Vector u = initial.nominal_control();
  return EventSimulator(system, options)
      .Simulate(
          kHopperFlight, initial.state, [u](int, double, const Vector&) { return u; }, {},
          MakeHopperFallPredicate());
}

Disturbance HopperPaperPushes(const HopperParameters& params, double scale) {
  CheckFinite("hopper push scale", scale);
  std::vector<ForcePulse> pulses(2);
  pulses[0] = {1.0, 0.05, (Vector(1) << 150.0 * scale).finished()};   // [PAPER]
  pulses[1] = {2.0, 0.05, (Vector(1) << -250.0 * scale).finished()};  // [PAPER]
  return MakePulseDisturbance(pulses, MakeHopperPushInputMap(params));
}

double HopperMeanSpeed(const SimulationResult& run, double t0, double t1) {
  const SimulationEvent* first = nullptr;
  const SimulationEvent* last = nullptr;
  for (const SimulationEvent& e : run.events) {
    if (e.transition != kHopperLiftoff || e.time < t0 || e.time > t1) continue;
    if (!first) first = &e;
    last = &e;
  }
  if (!first || first == last) return std::nan("");
  return (last->state_after[kX] - first->state_after[kX]) / (last->time - first->time);
}

HopperRunMetrics MeasureHopperRun(const SimulationResult& run, const Vector& x0) {
  CheckSize("hopper run x0", x0.size(), kStates);
  HopperRunMetrics m;
  m.hops = run.completed_cycles;
  const std::vector<int> free_states = HopperFreeStatesAtLiftoff();  // where the cycle closes
  for (const SimulationEvent& e : run.events) {
    if (e.transition == kHopperTouchdown) ++m.touchdowns;
    if (e.transition != kHopperLiftoff) continue;
    const Vector dx = e.state_after - x0;
    Vector free = Vector::Zero(kStates);
    for (const int s : free_states) free[s] = dx[s];
    m.liftoff_deviations.push_back(free.cwiseAbs().maxCoeff());
  }
  m.mean_speed = HopperMeanSpeed(run, 0.0, run.final_time);
  return m;
}

std::vector<int> HopperFreeStatesAtLiftoff() { return {kY, kTh, kPhi, kXd, kYd, kThd, kPhid}; }

std::string ToString(HopperFeedback design) {
  switch (design) {
    case HopperFeedback::kOneCycle:
      return "one_cycle";
    case HopperFeedback::kPeriodic:
      return "periodic";
    case HopperFeedback::kPeriodicBryson:
      return "periodic_bryson";
  }
  return "unknown";
}

CycleDesignOptions HopperCycleDesign(HopperFeedback design, const HopperTaskParameters& task,
                                     bool feed_back_x) {
  CycleDesignOptions o;
  o.feedback =
      design == HopperFeedback::kOneCycle ? CycleFeedback::kOneCycle : CycleFeedback::kPeriodic;
  if (!feed_back_x) o.ignored_states = {kX};
  o.free_states = HopperFreeStatesAtLiftoff();
  o.closing_transition = kHopperLiftoff;
  if (design == HopperFeedback::kPeriodicBryson) {
    o.running_cost = MakeHopperControlCost(HopperBrysonWeights(task));
  }
  return o;
}

bool HopperRunOptions::IsValid(std::string* error) const {
  if (!simulator.IsValid(error)) {
    *error = "simulator: " + *error;
    return false;
  }
  for (const auto& [what, value] :
       {std::pair<const char*, double>{"multicycle_time", multicycle_time},
        {"push_time", push_time}}) {
    if (!(value > 0.0) || !std::isfinite(value)) {
      *error = std::string(what) + " = " + FormatNumber(value) + ": must be > 0 and finite";
      return false;
    }
  }
  for (const double scale : gain_scales) {
    if (!std::isfinite(scale)) {
      *error = "gain_scales holds " + FormatNumber(scale) + ": must be finite";
      return false;
    }
  }
  for (const double scale : push_scales) {
    if (!std::isfinite(scale)) {
      *error = "push_scales holds " + FormatNumber(scale) + ": must be finite";
      return false;
    }
  }
  return true;
}

PolicyBatch MakeHopperRuns(const HopperParameters& params, const CycleControllers& controllers,
                           const Vector& x0, const HopperRunOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument("HopperRunOptions: " + error);
  PolicyBatch batch;
  auto add = [&](const RunKey& key, const CycleController& controller) {
    const bool push = key.scenario == kHopperPush;
    PolicyRun run;
    run.options = options.simulator;
    if (push && key.scale == 1.0 && options.record_push_runs_fully) {
      run.options.sample_interval = 0.0;
    }
    run.options.max_time = push ? options.push_time : options.multicycle_time;
    run.x0 = x0;
    run.policy = controller.policy;
    PolicyOptions scaled = run.policy.options();
    scaled.feedback_scale = push ? 1.0 : key.scale;
    run.policy.set_options(scaled);
    if (push) run.disturbance = HopperPaperPushes(params, key.scale);
    run.fall = MakeHopperFallPredicate();
    batch.Add(key, std::move(run));
  };
  for (const auto& [design, by_case] : controllers) {
    for (const auto& [case_name, controller] : by_case) {
      add({design, case_name, kHopperMulticycle, 1.0}, controller);
      add({design, case_name, kHopperPush, 1.0}, controller);
    }
  }
  const std::string one_cycle = ToString(HopperFeedback::kOneCycle);
  for (const std::string& case_name : options.gain_scan_cases) {
    const auto designed = controllers.find(one_cycle);
    if (designed == controllers.end() || !designed->second.count(case_name)) {
      throw std::invalid_argument("HopperRunOptions: gain_scan_cases holds '" + case_name +
                                  "': expected a case with a one-cycle controller");
    }
    for (const double scale : options.gain_scales) {
      if (scale == 1.0) continue;  // the base run
      add({one_cycle, case_name, kHopperMulticycle, scale}, designed->second.at(case_name));
    }
  }
  for (const auto& [design, by_case] : controllers) {
    for (const auto& [case_name, controller] : by_case) {
      for (const double scale : options.push_scales) {
        if (scale != 1.0) add({design, case_name, kHopperPush, scale}, controller);
      }
    }
  }
  return batch;
}

}  // namespace multiphase
