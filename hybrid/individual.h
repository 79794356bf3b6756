// The paper's "individual" (sequential) optimization, (13)-(14): phase j is optimized alone,
// with its running and time costs and, as its terminal cost, the via-point cost of the switch
// that ends it (the terminal cost for the last phase), from the end state of phase j - 1
// mapped through the jump. The total is the full problem's J at the stitched controls, which
// equals the sum of the phase costs.
#ifndef MULTIPHASE_HYBRID_INDIVIDUAL_H_
#define MULTIPHASE_HYBRID_INDIVIDUAL_H_

#include <functional>
#include <string>
#include <vector>

#include "hybrid/ilqr.h"
#include "hybrid/problem.h"

namespace multiphase {

// Phase j of `problem` alone, starting from start_state.
HybridProblem PhaseSubproblem(const HybridProblem& problem, int phase, const Vector& start_state);

// Optimizes one subproblem in place: may change its duration (temporal optimization). Returns
// the summary of its last inner solve.
using PhaseSolver = std::function<IlqrSummary(HybridProblem* subproblem, IlqrSolution* solution)>;

struct IndividualSolution {
  HybridProblem problem;  // the full problem with the phase durations used
  std::vector<HybridProblem> subproblems;
  std::vector<IlqrSolution> phases;  // each phase's own solution
  std::vector<IlqrSummary> summaries;
  std::vector<double> phase_costs;  // J_j of (13)-(14)
  // The stitched solution on the full problem: trajectory and costs from a rollout of the
  // stitched controls, gains those of each phase's own optimization.
  IlqrSolution combined;
  // Empty on success; otherwise why the sequence stopped, naming the phase.
  std::string message;

  double cost() const { return combined.cost(); }
  bool IsSolutionUsable() const;
};

// Runs phase_solver on each phase in sequence. A phase whose solve fails (its summary not
// usable) ends the sequence: no later phase is attempted, that summary's message is prefixed
// with the phase, `message` says why, `combined` stays empty and IsSolutionUsable() is false.
// Throws std::runtime_error if the stitched rollout fails.
IndividualSolution SolveIndividually(const HybridProblem& problem, const Integrator& integrator,
                                     const PhaseSolver& phase_solver);
// Fixed durations: plain iLQR on each phase.
IndividualSolution SolveIndividually(const HybridProblem& problem, HybridIlqr& solver);

}  // namespace multiphase

#endif  // MULTIPHASE_HYBRID_INDIVIDUAL_H_
