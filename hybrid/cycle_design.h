// The feedback design of a cycle that a gait repeats on event-based dynamics: the iLQR's own
// gains of one cycle (time-based switching, ending in the terminal cost: the paper's), or
// periodic event-based gains (hybrid/periodic_gains.h), each with the spectral radius of its
// linearized closed-loop cycle map. Written once for every cyclic model: a model supplies only
// its options (the states its law ignores, the states free at the closure, the closing
// transition, a design's own running cost); models/hopper_analysis.h holds the hopper's.
#ifndef MULTIPHASE_HYBRID_CYCLE_DESIGN_H_
#define MULTIPHASE_HYBRID_CYCLE_DESIGN_H_

#include <limits>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "hybrid/periodic_gains.h"
#include "hybrid/policy.h"
#include "hybrid/problem.h"
#include "hybrid/rollout.h"
#include "hybrid/trajectory.h"

namespace multiphase {

// A nominal cycle: a problem (with its durations), its optimal trajectory and the iLQR's gains
// L[j][k] (m_j x n_j) along it.
struct NominalCycle {
  HybridProblem problem;
  Trajectory trajectory;
  std::vector<std::vector<Matrix>> gains;
};

enum class CycleFeedback {
  kOneCycle,  // the iLQR's gains of one cycle (time-based switching, terminal cost)
  kPeriodic,  // periodic event-based gains (ComputePeriodicGains)
};
const char* ToString(CycleFeedback feedback);  // "one_cycle", "periodic"

struct CycleDesignOptions {
  // The design: kOneCycle (the cycle's own iLQR gains) or kPeriodic.
  CycleFeedback feedback = CycleFeedback::kOneCycle;
  // States the law leaves out of its deviation x - x_opt (PolicyOptions::ignored_states), e.g.
  // a position that advances every cycle and that no cost or dynamics depends on. They replace
  // the ignored_states of both policies below. Each in [0, n).
  std::vector<int> ignored_states;
  // The states the cycle map's spectral radius is taken over: those the closure leaves free (a
  // reset that fixes a state, or a state that only advances, adds an eigenvalue that says
  // nothing of stability). Empty: every state. Each in [0, n), no repeats.
  std::vector<int> free_states;
  // The transition that closes the cycle (MakeCycleEvents); -1: the one transition from the
  // last phase's mode to the first phase's.
  int closing_transition = -1;
  // kPeriodic: the running cost of every phase in the design's quadratic model (e.g. other
  // control weights); null: each phase's own. The nominal cycle is the same either way.
  std::shared_ptr<const RunningCost> running_cost;
  // kOneCycle: how its policy is indexed and run. By default as on a gait: each phase's step
  // from the event that started it, cyclic, the reference held past a phase's end.
  PolicyOptions one_cycle_policy = [] {
    PolicyOptions o;
    o.indexing = PolicyIndexing::kTimeSinceEvent;
    o.cyclic = true;
    return o;
  }();
  // kPeriodic: the recursion and its policy (by default the reference extrapolated past a
  // phase's end: what its event model assumes).
  PeriodicGainOptions periodic;

  bool IsValid(std::string* error) const;
};

struct CycleController {
  // The law on the event-based dynamics.
  Policy policy;
  // The spectral radius, over options.free_states, of the closed-loop cycle map in the
  // event-based linear model (the guards' projections, the closure), and, for kOneCycle, in
  // the time-based one its gains were designed in (NaN for kPeriodic).
  double event_based_radius = std::numeric_limits<double>::quiet_NaN();
  double time_based_radius = std::numeric_limits<double>::quiet_NaN();
  double max_gain = 0.0;         // max |L_ij| over the cycle
  Vector max_gain_by_state;      // per state s of the first phase: max |L_is| over the cycle
  PeriodicGainSummary periodic;  // kPeriodic's recursion
};

// Controllers by design name and by the name of the nominal cycle they were designed on.
using CycleControllers = std::map<std::string, std::map<std::string, CycleController>>;

// Designs options.feedback on `cycle`: linearizes it with `evaluator` (with options.running_cost
// for kPeriodic), computes the gains (kPeriodic) or takes the cycle's own (kOneCycle), and the
// radii. Throws std::invalid_argument on a null evaluator, invalid options, a state index
// outside the cycle's states or gains that do not match it (and MakeCycleEvents's throws),
// std::runtime_error if the linearization fails.
CycleController DesignCycleController(const NominalCycle& cycle, const CycleDesignOptions& options,
                                      TrajectoryEvaluator* evaluator);

// The spectral radius of a cycle map restricted to `states` (empty: all of them). Throws
// std::invalid_argument unless the map is square and every index is inside it.
double CycleMapRadius(const Matrix& cycle_map, const std::vector<int>& states);

}  // namespace multiphase

#endif  // MULTIPHASE_HYBRID_CYCLE_DESIGN_H_
