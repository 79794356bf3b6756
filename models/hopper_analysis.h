// Analyses of the hopper's cycles and runs, for the multi-cycle and push studies of the paper's
// Sec. IV-C (studies/hopper.cc): the feedback designs on a nominal cycle (the paper's one-cycle
// iLQR gains, and periodic event-based gains, hybrid/periodic_gains.h) with their linearized
// lift-off-to-lift-off cycle maps, the paper's pushes, and what a run on the event-based
// dynamics did (hops, lift-off deviations, speed).
#ifndef MULTIPHASE_MODELS_HOPPER_ANALYSIS_H_
#define MULTIPHASE_MODELS_HOPPER_ANALYSIS_H_

#include <limits>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "hybrid/event_simulator.h"
#include "hybrid/periodic_gains.h"
#include "hybrid/policy.h"
#include "hybrid/rollout.h"
#include "models/hopper.h"

namespace multiphase {

// The unpowered gait from the initial condition's lift-off state: its nominal control (no
// torque or force, the passive stiffnesses) held, on `system` (MakeHopperSystem's) for
// `duration` seconds or until the hopper falls (MakeHopperFallPredicate).
SimulationResult SimulatePassiveHopper(const std::shared_ptr<const HybridSystem>& system,
                                       const HopperInitialCondition& initial,
                                       EventSimulatorOptions options, double duration);

// The paper's two pushes on the centre of mass, +150 N at 1.0 s and -250 N at 2.0 s, 50 ms each
// [PAPER], both forces multiplied by `scale`.
Disturbance HopperPaperPushes(const HopperParameters& params, double scale = 1.0);

// What a run of the hopper on the event-based dynamics did.
struct HopperRunMetrics {
  int hops = 0;  // lift-offs
  int touchdowns = 0;
  // Per lift-off: the largest |x_lo - x0| over the states free at lift-off (x advances; r = r0
  // and rd = 0 at every lift-off).
  std::vector<double> liftoff_deviations;
  // Forward speed over the run's whole cycles, lift-off to lift-off; NaN with fewer than two.
  double mean_speed = std::numeric_limits<double>::quiet_NaN();
};
// Throws std::invalid_argument if x0 is not a hopper state.
HopperRunMetrics MeasureHopperRun(const SimulationResult& run, const Vector& x0);
// Forward speed over the whole cycles (lift-off to lift-off) within [t0, t1]; NaN with fewer
// than two lift-offs there.
double HopperMeanSpeed(const SimulationResult& run, double t0, double t1);

// The spectral radius of a lift-off-to-lift-off cycle map over the states free at lift-off.
// Throws std::invalid_argument unless the map is 10 x 10.
double HopperLiftoffRadius(const Matrix& cycle_map);

// A nominal cycle of MakeHopperProblem's problem (with its durations) and its iLQR gains.
struct HopperCycle {
  HybridProblem problem;
  Trajectory trajectory;
  std::vector<std::vector<Matrix>> gains;  // per phase per step, 4 x 10
};

// The feedback designs on a nominal cycle: the paper's (the iLQR's own one-cycle gains, with
// time-based switching and the terminal cost), and periodic event-based gains from the
// problem's own costs or with the control weights by Bryson's rule, 1/u_max^2 from the ASSUMED
// bounds (HopperBrysonWeights: u3's weight goes from 1e-7 to 1e-4. With docs/models.md's
// weight the linear design leans on the cheap hip stiffness: after the -250 N push its u3 sits
// on the bound 0 for much of the next flight while the hip torque u1 hardly acts). The nominal
// trajectory, and so T_1, T_f and J, is the same for all three; only the gains differ.
//
// How the paper indexes u = u_opt(k) + L(k) (x - x_opt(k)) on event-based dynamics is not
// stated. ASSUMED (docs/models.md Sec. 3): k counts the steps of the phase the robot is in,
// since the last lift-off in flight and since the last touchdown in stance, sampled at each
// phase's own step h_j from the event that started it (a Policy indexed by events), so that u
// is held exactly as in the optimization. (A single sample clock at the nominal 1 ms slides
// against h_j = tau_j / n_j by up to a step per phase; the stance stiffness u4 ramps by up to
// 2e3 N/m per step, and applied that early it put rd 0.07 m/s off the optimized stance within
// one stance.) The horizontal position x is left out of the deviation: no cost and no dynamics
// depend on x, so the optimal gains' x column is zero (max_x_gain), and a law that ignores x is
// the same law on every cycle wherever it starts. (x relative to the cycle's start, the other
// choice, would feed back the distance travelled since lift-off, which no cost asks for.)
enum class HopperFeedback {
  kOneCycle,        // the paper's: the iLQR's gains of one cycle, time-based switching
  kPeriodic,        // periodic event-based gains with the problem's own costs
  kPeriodicBryson,  // periodic event-based gains with the control weights by Bryson's rule
};
std::string ToString(HopperFeedback design);  // "one_cycle", "periodic", "periodic_bryson"

struct HopperController {
  HopperFeedback design = HopperFeedback::kOneCycle;
  // The law on the event-based dynamics: indexed by the time since the event that started the
  // phase, cyclic; past a phase's end the reference is held (one-cycle, docs/models.md) or
  // extrapolated along the nominal flow (periodic: what their event model assumes).
  Policy policy;
  // The spectral radius of the closed-loop lift-off-to-lift-off cycle map in the event-based
  // linear model (touchdown and lift-off projections), and, for the one-cycle design, in the
  // time-based one it was designed in (NaN for the periodic designs).
  double event_based_radius = std::numeric_limits<double>::quiet_NaN();
  double time_based_radius = std::numeric_limits<double>::quiet_NaN();
  double max_gain = 0.0;         // max |L_ij| over the cycle
  double max_x_gain = 0.0;       // max |L_i,x|: the gains on the horizontal position
  PeriodicGainSummary periodic;  // the periodic designs' recursion
};

// Designs `design` on `cycle`: linearizes it with `evaluator` (with Bryson's weights for
// kPeriodicBryson, whose costs are the problem's otherwise), and computes the gains and the
// radii. feed_back_x: whether the policy feeds back the horizontal position x (no cost or
// dynamics depends on it, so by default its deviation is left out). Throws std::runtime_error
// if the linearization fails, std::invalid_argument on a cycle that is not a solution of a
// hopper problem.
HopperController DesignHopperController(HopperFeedback design, const HopperCycle& cycle,
                                        const HopperTaskParameters& task,
                                        TrajectoryEvaluator* evaluator, bool feed_back_x = false);

// Controllers by design and by case (the name of the nominal cycle they were designed on).
using HopperControllers = std::map<HopperFeedback, std::map<std::string, HopperController>>;

// How RunHopperControllers runs the controllers on the event-based dynamics.
struct HopperRunOptions {
  // The simulator's options; max_time is each run's length below.
  EventSimulatorOptions simulator;
  double multicycle_time = 60.0;  // Length of the unperturbed runs (s); > 0.
  double push_time = 6.0;         // Length of the runs under the paper's pushes (s); > 0.
  // The runs under the paper's pushes record every control sample (the figures' resolution).
  bool record_push_runs_fully = true;
  // The scans: every run of the one-cycle controller of each of gain_scan_cases with its
  // feedback scaled by each of gain_scales (0: open loop), and every controller under the
  // pushes with both forces scaled by each of push_scales. Empty: no scan.
  std::vector<std::string> gain_scan_cases;
  std::vector<double> gain_scales;
  std::vector<double> push_scales;
  int threads = 2;  // >= 1

  bool IsValid(std::string* error) const;
};

// What the runs did, by design, case and scale.
struct HopperRuns {
  std::map<HopperFeedback, std::map<std::string, SimulationResult>> multicycle, push;
  std::map<std::string, std::map<double, SimulationResult>> gain_scan;  // one-cycle, per case
  std::map<HopperFeedback, std::map<std::string, std::map<double, SimulationResult>>> push_scan;
};

// Runs every controller from x0 (flight, at t = 0) for the multi-cycle time and under the
// paper's pushes, and the scans, on `system` (MakeHopperSystem's) with the hopper's fall
// predicate, options.threads runs at a time. Throws std::invalid_argument on invalid options
// or a gain-scan case without a one-cycle controller.
HopperRuns RunHopperControllers(const std::shared_ptr<const HybridSystem>& system,
                                const HopperParameters& params,
                                const HopperControllers& controllers, const Vector& x0,
                                const HopperRunOptions& options);

}  // namespace multiphase

#endif  // MULTIPHASE_MODELS_HOPPER_ANALYSIS_H_
