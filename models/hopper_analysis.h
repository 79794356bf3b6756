// The hopper's facts for the multi-cycle and push studies of the paper's Sec. IV-C
// (studies/hopper.cc): its feedback designs as options of the generic cycle design
// (hybrid/cycle_design.h), the paper's pushes, the runs of the study (hybrid/policy_batch.h),
// and what a run on the event-based dynamics did (hops, lift-off deviations, speed).
#ifndef MULTIPHASE_MODELS_HOPPER_ANALYSIS_H_
#define MULTIPHASE_MODELS_HOPPER_ANALYSIS_H_

#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "hybrid/cycle_design.h"
#include "hybrid/event_simulator.h"
#include "hybrid/policy_batch.h"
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

// The states free at lift-off, over which the hopper's lift-off-to-lift-off cycle maps are
// measured: every state but x (it only advances), r and rd (r = r0 and rd = 0 at every
// lift-off).
std::vector<int> HopperFreeStatesAtLiftoff();

// The feedback designs on a nominal cycle (hybrid/cycle_design.h): the paper's (the iLQR's own
// one-cycle gains, with time-based switching and the terminal cost), and periodic event-based
// gains from the problem's own costs or with the control weights by Bryson's rule, 1/u_max^2
// from the ASSUMED bounds (HopperBrysonWeights: u3's weight goes from 1e-7 to 1e-4. With
// docs/models.md's weight the linear design leans on the cheap hip stiffness: after the -250 N
// push its u3 sits on the bound 0 for much of the next flight while the hip torque u1 hardly
// acts). The nominal trajectory, and so T_1, T_f and J, is the same for all three; only the
// gains differ.
//
// How the paper indexes u = u_opt(k) + L(k) (x - x_opt(k)) on event-based dynamics is not
// stated. ASSUMED (docs/models.md Sec. 3): k counts the steps of the phase the robot is in,
// since the last lift-off in flight and since the last touchdown in stance, sampled at each
// phase's own step h_j from the event that started it (a Policy indexed by events), so that u
// is held exactly as in the optimization. (A single sample clock at the nominal 1 ms slides
// against h_j = tau_j / n_j by up to a step per phase; the stance stiffness u4 ramps by up to
// 2e3 N/m per step, and applied that early it put rd 0.07 m/s off the optimized stance within
// one stance.) The horizontal position x is left out of the deviation: no cost and no dynamics
// depend on x, so the optimal gains' x column is zero (max_gain_by_state[kX]), and a law that
// ignores x is the same law on every cycle wherever it starts. (x relative to the cycle's
// start, the other choice, would feed back the distance travelled since lift-off, which no
// cost asks for.)
enum class HopperFeedback {
  kOneCycle,        // the paper's: the iLQR's gains of one cycle, time-based switching
  kPeriodic,        // periodic event-based gains with the problem's own costs
  kPeriodicBryson,  // periodic event-based gains with the control weights by Bryson's rule
};
std::string ToString(HopperFeedback design);  // "one_cycle", "periodic", "periodic_bryson"

// The options of `design` on a cycle of MakeHopperProblem's problem: closed by the lift-off,
// radii over HopperFreeStatesAtLiftoff, x ignored unless feed_back_x (see above), Bryson's
// control cost for kPeriodicBryson.
CycleDesignOptions HopperCycleDesign(HopperFeedback design, const HopperTaskParameters& task,
                                     bool feed_back_x = false);

// The scenarios of the hopper's runs (RunKey::scenario): the unperturbed multi-cycle run (its
// scale multiplies the feedback: 1 the designed law, 0 the open loop) and the run under the
// paper's pushes (its scale multiplies both forces).
inline constexpr char kHopperMulticycle[] = "multicycle";
inline constexpr char kHopperPush[] = "push";

// Which runs MakeHopperRuns adds.
struct HopperRunOptions {
  // The simulator's options; max_time is each run's length below.
  EventSimulatorOptions simulator;
  double multicycle_time = 60.0;  // Length of the unperturbed runs (s); > 0.
  double push_time = 6.0;         // Length of the runs under the paper's pushes (s); > 0.
  // The runs under the paper's pushes at scale 1 record every control sample (the figures'
  // resolution).
  bool record_push_runs_fully = true;
  // The scans: the multi-cycle run of the one-cycle controller of each of gain_scan_cases with
  // its feedback scaled by each of gain_scales (0: open loop), and every controller under the
  // pushes with both forces scaled by each of push_scales. A scale of 1 is the base run itself
  // (not repeated). Empty: no scan.
  std::vector<std::string> gain_scan_cases;
  std::vector<double> gain_scales;
  std::vector<double> push_scales;

  bool IsValid(std::string* error) const;
};

// The runs of every controller ({design name: {nominal cycle: controller}}) from x0 (flight, at
// t = 0) with the hopper's fall predicate: per design and cycle the multi-cycle run and the run
// under the paper's pushes (scale 1), then the scans. Throws std::invalid_argument on invalid
// options or a gain-scan case without a one-cycle controller.
PolicyBatch MakeHopperRuns(const HopperParameters& params, const CycleControllers& controllers,
                           const Vector& x0, const HopperRunOptions& options);

}  // namespace multiphase

#endif  // MULTIPHASE_MODELS_HOPPER_ANALYSIS_H_
