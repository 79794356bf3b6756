// The four ways of solving a multi-phase problem that the paper compares (Table I, Secs. IV-B
// and IV-C): as a whole (complete) or phase after phase (individual, (13)-(14) of
// hybrid/individual.h), each at the problem's durations (fixed) or with the durations optimized
// (timed, temporal_optimizer.h). Every study that compares them, and the sweeps through the
// Python bindings, run this one recipe, so that they cannot drift apart.
#ifndef MULTIPHASE_TEMPORAL_METHOD_COMPARISON_H_
#define MULTIPHASE_TEMPORAL_METHOD_COMPARISON_H_

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "hybrid/ilqr.h"
#include "hybrid/individual.h"
#include "hybrid/problem.h"
#include "temporal/temporal_optimizer.h"

namespace multiphase {

// Where a timed solve starts.
enum class TimedStart {
  kNominal,          // the problem's nominal controls (Table I: from scratch)
  kFixedSolution,    // the same way's fixed solution (the hopper)
  kIndividualFixed,  // complete only: the individual fixed solution (brachiation: the sequential
                     // method of the paper's [6] as the complete solve's first guess)
  kGiven,            // complete only: MethodComparisonOptions::given_controls (brachiation on
                     // CVODES: Euler's solution resampled)
};
const char* ToString(TimedStart start);

struct MethodComparisonOptions {
  // Which ways run. A timed way that starts from a fixed solution needs that way to run.
  bool complete_fixed = true;
  bool complete_timed = true;
  bool individual_fixed = true;
  bool individual_timed = true;
  // Where the complete timed way starts.
  TimedStart complete_timed_start = TimedStart::kFixedSolution;
  // Where the individual timed way starts: kNominal or kFixedSolution.
  TimedStart individual_timed_start = TimedStart::kFixedSolution;
  // complete_timed_start = kGiven: the controls per phase of the problem to start from.
  Controls given_controls;
  // The first guess of phase `phase` of the individual fixed solve, from its subproblem (its
  // start state is the previous phase's end mapped through the jump); empty: the nominal
  // controls. E.g. BrachiationGuessControls: the brachiation robot cannot start at u = 0.
  std::function<std::vector<Vector>(const HybridProblem& subproblem, int phase)> phase_guess;
  // The curvature of J*(tau) (AnalyzeCurvature) at the complete timed solution and at each
  // phase's duration of the individual timed one: what kind of point each stopped at.
  bool analyze_complete_curvature = false;
  bool analyze_individual_curvature = false;

  bool IsValid(std::string* error) const;
};

// One way of solving, and what it gave. `ran` is false for a way not asked for, or not reached
// after an earlier way failed.
struct CompleteFixedResult {
  bool ran = false;
  IlqrSummary summary;
  IlqrSolution solution;  // of the problem as given
};
struct CompleteTimedResult {
  bool ran = false;
  TemporalSummary summary;
  TemporalSolution solution;  // its problem has the optimized durations
  std::optional<CurvatureReport> curvature;
};
struct IndividualResult {
  bool ran = false;
  IndividualSolution solution;  // its problem has the durations used
  // Timed only: each phase's time optimization, and its curvature if asked for.
  std::vector<TemporalSummary> phase_summaries;
  std::vector<CurvatureReport> phase_curvatures;
};

struct MethodComparison {
  CompleteFixedResult complete_fixed;
  CompleteTimedResult complete_timed;
  IndividualResult individual_fixed;
  IndividualResult individual_timed;
  // Empty if every way asked for gave a usable solution; otherwise the way that did not and
  // why (the later ways did not run).
  std::string message;

  bool IsSolutionUsable() const { return message.empty(); }
};

// Runs the ways asked for in the order complete fixed, individual fixed, complete timed,
// individual timed (each timed way after the solution it may start from): the fixed ways by a
// HybridIlqr with `ilqr`, the timed ones by one TemporalOptimizer with `temporal` (whose `inner` is
// their iLQR). A way whose solution is not usable ends the comparison, named in `message`:
// numerical failures are recorded, not thrown. Throws std::invalid_argument on invalid options (or
// a bad problem, as the solvers do).
MethodComparison CompareMethods(const HybridProblem& problem, const Integrator& integrator,
                                const IlqrOptions& ilqr, const TemporalOptions& temporal,
                                const MethodComparisonOptions& options = {});

}  // namespace multiphase

#endif  // MULTIPHASE_TEMPORAL_METHOD_COMPARISON_H_
