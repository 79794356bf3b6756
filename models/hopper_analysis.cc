#include "models/hopper_analysis.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

#include "integrators/validation.h"

namespace multiphase {
namespace {

using namespace hopper;

double MaxAbsGain(const std::vector<std::vector<Matrix>>& gains, int column) {
  double m = 0.0;
  for (const auto& phase : gains) {
    for (const Matrix& L : phase) {
      m = std::max(m, column < 0 ? L.cwiseAbs().maxCoeff() : L.col(column).cwiseAbs().maxCoeff());
    }
  }
  return m;
}

Linearization Linearize(const HybridProblem& problem, const Trajectory& trajectory,
                        TrajectoryEvaluator* evaluator) {
  Linearization linearization;
  std::string error;
  if (!evaluator->Linearize(problem, trajectory, &linearization, &error)) {
    throw std::runtime_error("hopper cycle linearization: " + error);
  }
  return linearization;
}

}  // namespace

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
  for (const SimulationEvent& e : run.events) {
    if (e.transition == kHopperTouchdown) ++m.touchdowns;
    if (e.transition != kHopperLiftoff) continue;
    Vector dx = e.state_after - x0;
    dx[kX] = dx[kR] = dx[kRd] = 0.0;
    m.liftoff_deviations.push_back(dx.cwiseAbs().maxCoeff());
  }
  m.mean_speed = HopperMeanSpeed(run, 0.0, run.final_time);
  return m;
}

double HopperLiftoffRadius(const Matrix& cycle_map) {
  CheckSize("hopper cycle map", cycle_map, kStates, kStates);
  const int free_states[] = {kY, kTh, kPhi, kXd, kYd, kThd, kPhid};
  Matrix P(7, 7);
  for (int i = 0; i < 7; ++i)
    for (int j = 0; j < 7; ++j) P(i, j) = cycle_map(free_states[i], free_states[j]);
  return P.eigenvalues().cwiseAbs().maxCoeff();
}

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

HopperController DesignHopperController(HopperFeedback design, const HopperCycle& cycle,
                                        const HopperTaskParameters& task,
                                        TrajectoryEvaluator* evaluator, bool feed_back_x) {
  if (!evaluator) throw std::invalid_argument("DesignHopperController: evaluator is null");
  const HybridProblem& problem = cycle.problem;
  const Trajectory& trajectory = cycle.trajectory;
  const CycleEvents events = MakeCycleEvents(problem, trajectory, kHopperLiftoff);
  PolicyOptions options;
  options.indexing = PolicyIndexing::kTimeSinceEvent;
  options.cyclic = true;
  if (!feed_back_x) options.ignored_states = {kX};

  HopperController c;
  c.design = design;
  if (design == HopperFeedback::kOneCycle) {
    const Linearization own = Linearize(problem, trajectory, evaluator);
    c.policy = Policy(problem, trajectory, cycle.gains, options);
    c.time_based_radius = HopperLiftoffRadius(
        ClosedLoopCycleMap(problem, trajectory, own, events.TimeBased(), cycle.gains));
    c.event_based_radius =
        HopperLiftoffRadius(ClosedLoopCycleMap(problem, trajectory, own, events, cycle.gains));
    c.max_gain = MaxAbsGain(cycle.gains, -1);
    c.max_x_gain = MaxAbsGain(cycle.gains, kX);
    return c;
  }
  HybridProblem feedback_problem = problem;
  if (design == HopperFeedback::kPeriodicBryson) {
    const auto bryson = MakeHopperControlCost(HopperBrysonWeights(task));
    for (Phase& phase : feedback_problem.phases) phase.running_cost = bryson;
  }
  const Linearization linearization = Linearize(feedback_problem, trajectory, evaluator);
  PeriodicGainOptions periodic;
  options.past_end = PastPhaseEnd::kExtrapolate;  // what the event model assumes
  periodic.policy = options;
  c.periodic = ComputePeriodicGains(feedback_problem, trajectory, linearization, events, periodic,
                                    &c.policy);
  const std::vector<std::vector<Matrix>> gains = c.policy.gains();
  c.event_based_radius =
      HopperLiftoffRadius(ClosedLoopCycleMap(problem, trajectory, linearization, events, gains));
  c.max_gain = MaxAbsGain(gains, -1);
  c.max_x_gain = MaxAbsGain(gains, kX);
  return c;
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
  if (threads < 1) {
    *error = "threads = " + std::to_string(threads) + ": must be >= 1";
    return false;
  }
  return true;
}

HopperRuns RunHopperControllers(const std::shared_ptr<const HybridSystem>& system,
                                const HopperParameters& params,
                                const HopperControllers& controllers, const Vector& x0,
                                const HopperRunOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument("HopperRunOptions: " + error);
  // Where each run's result goes, in the order of the runs.
  std::vector<SimulationResult*> destinations;
  std::vector<PolicyRun> runs;
  HopperRuns out;
  auto add = [&](const HopperController& controller, double gain_scale, bool push,
                 double push_scale, SimulationResult* destination) {
    PolicyRun run;
    run.options = options.simulator;
    if (push && push_scale == 1.0 && options.record_push_runs_fully) {
      run.options.sample_interval = 0.0;
    }
    run.options.max_time = push ? options.push_time : options.multicycle_time;
    run.x0 = x0;
    run.policy = controller.policy;
    PolicyOptions scaled = run.policy.options();
    scaled.feedback_scale = gain_scale;
    run.policy.set_options(scaled);
    if (push) run.disturbance = HopperPaperPushes(params, push_scale);
    run.fall = MakeHopperFallPredicate();
    runs.push_back(std::move(run));
    destinations.push_back(destination);
  };
  for (const auto& [design, by_case] : controllers) {
    for (const auto& [case_name, controller] : by_case) {
      add(controller, 1.0, false, 1.0, &out.multicycle[design][case_name]);
      add(controller, 1.0, true, 1.0, &out.push[design][case_name]);
    }
  }
  for (const std::string& case_name : options.gain_scan_cases) {
    const auto one_cycle = controllers.find(HopperFeedback::kOneCycle);
    if (one_cycle == controllers.end() || !one_cycle->second.count(case_name)) {
      throw std::invalid_argument("HopperRunOptions: gain_scan_cases holds '" + case_name +
                                  "': expected a case with a one-cycle controller");
    }
    for (const double scale : options.gain_scales) {
      add(one_cycle->second.at(case_name), scale, false, 1.0, &out.gain_scan[case_name][scale]);
    }
  }
  for (const auto& [design, by_case] : controllers)
    for (const auto& [case_name, controller] : by_case)
      for (const double scale : options.push_scales)
        add(controller, 1.0, true, scale, &out.push_scan[design][case_name][scale]);
  std::vector<SimulationResult> results = SimulatePolicies(system, runs, options.threads);
  for (std::size_t i = 0; i < results.size(); ++i) *destinations[i] = std::move(results[i]);
  return out;
}

}  // namespace multiphase
