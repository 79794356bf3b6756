// CompareMethods: each of the four ways is the library's own solve with the warm start it names
// (to the bit), the ways not asked for do not run, the curvatures are those of the solutions, and
// inconsistent options are refused. The ways against Table I's study numbers:
// python/tests/test_table1.py (the study's quick result file).
#include "temporal/method_comparison.h"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "integrators/integrator_factory.h"
#include "models/linear_switching.h"

namespace multiphase {
namespace {

// Table I's problem at a coarse step, with the model's settings on one thread and a short
// descent.
struct Table1Case {
  HybridProblem problem;
  LinearSwitchingSolverSettings settings;
  TemporalOptions descent;
  Table1Case() {
    LinearSwitchingParameters parameters;
    parameters.step = 0.05;
    problem = MakeLinearSwitchingProblem(parameters);
    settings.ilqr.num_threads = 1;
    descent = settings.TimeOptimization(TemporalMethod::kGradientDescent);
    descent.max_iterations = 20;
  }
};

void ExpectSameControls(const Trajectory& a, const Trajectory& b, const std::string& what) {
  ASSERT_EQ(a.phases.size(), b.phases.size()) << what;
  for (size_t j = 0; j < a.phases.size(); ++j) {
    ASSERT_EQ(a.phases[j].u.size(), b.phases[j].u.size()) << what;
    for (size_t k = 0; k < a.phases[j].u.size(); ++k)
      ASSERT_EQ(a.phases[j].u[k], b.phases[j].u[k]) << what << ", phase " << j << " step " << k;
  }
}

TEST(CompareMethods, EachWayIsTheLibrarysSolveFromTheStartItNames) {
  const Table1Case t;
  auto euler = MakeIntegrator("euler");
  MethodComparisonOptions ways;  // each timed way from its fixed solution
  ways.analyze_complete_curvature = ways.analyze_individual_curvature = true;
  const MethodComparison c = CompareMethods(t.problem, *euler, t.settings.ilqr, t.descent, ways);
  ASSERT_TRUE(c.IsSolutionUsable()) << c.message;
  ASSERT_TRUE(c.complete_fixed.ran && c.complete_timed.ran && c.individual_fixed.ran &&
              c.individual_timed.ran);

  HybridIlqr solver(*euler, t.settings.ilqr);
  IlqrSolution fixed;
  solver.Solve(t.problem, nullptr, &fixed);
  EXPECT_EQ(c.complete_fixed.solution.cost(), fixed.cost());
  ExpectSameControls(c.complete_fixed.solution.trajectory, fixed.trajectory, "complete fixed");
  const IndividualSolution ind_fixed = SolveIndividually(t.problem, solver);
  EXPECT_EQ(c.individual_fixed.solution.cost(), ind_fixed.cost());
  EXPECT_EQ(c.individual_fixed.solution.phase_costs, ind_fixed.phase_costs);

  TemporalOptimizer optimizer(*euler, t.descent);
  const Controls fixed_controls = fixed.trajectory.controls();
  TemporalSolution timed;
  const TemporalSummary timed_summary = optimizer.Solve(t.problem, &fixed_controls, &timed);
  EXPECT_EQ(c.complete_timed.solution.solution.cost(), timed.solution.cost());
  EXPECT_EQ(c.complete_timed.solution.problem.durations(), timed.problem.durations());
  EXPECT_EQ(c.complete_timed.summary.iterations.size(), timed_summary.iterations.size());
  const Controls ind_controls = ind_fixed.combined.trajectory.controls();
  std::vector<TemporalSummary> phase_summaries;
  const IndividualSolution ind_timed =
      SolveIndividuallyWithTimeOptimization(t.problem, optimizer, &phase_summaries, &ind_controls);
  EXPECT_EQ(c.individual_timed.solution.cost(), ind_timed.cost());
  EXPECT_EQ(c.individual_timed.solution.problem.durations(), ind_timed.problem.durations());
  ASSERT_EQ(c.individual_timed.phase_summaries.size(), 3u);
  for (int j = 0; j < 3; ++j) {
    EXPECT_EQ(c.individual_timed.phase_summaries[j].final_cost, phase_summaries[j].final_cost);
  }

  // The curvatures are those of the solutions returned.
  ASSERT_TRUE(c.complete_timed.curvature.has_value());
  const CurvatureReport complete = AnalyzeCurvature(optimizer, c.complete_timed.solution);
  EXPECT_EQ(c.complete_timed.curvature->eigenvalues, complete.eigenvalues);
  ASSERT_EQ(c.individual_timed.phase_curvatures.size(), 3u);
  for (const CurvatureReport& r : c.individual_timed.phase_curvatures)
    EXPECT_EQ(r.eigenvalues.size(), 1);
}

// Table I's starts: every timed way from the nominal controls, and the brachiation study's: the
// complete timed way from the individual fixed solution, the other ways not run.
TEST(CompareMethods, TimedWaysStartWhereAskedAndSkippedWaysDoNotRun) {
  const Table1Case t;
  auto euler = MakeIntegrator("euler");
  TemporalOptimizer optimizer(*euler, t.descent);
  MethodComparisonOptions nominal;
  nominal.complete_fixed = nominal.individual_fixed = false;
  nominal.complete_timed_start = nominal.individual_timed_start = TimedStart::kNominal;
  const MethodComparison a = CompareMethods(t.problem, *euler, t.settings.ilqr, t.descent, nominal);
  ASSERT_TRUE(a.IsSolutionUsable()) << a.message;
  EXPECT_FALSE(a.complete_fixed.ran);
  EXPECT_FALSE(a.individual_fixed.ran);
  EXPECT_FALSE(a.complete_timed.curvature.has_value());
  EXPECT_TRUE(a.individual_timed.phase_curvatures.empty());
  TemporalSolution from_nominal;
  optimizer.Solve(t.problem, nullptr, &from_nominal);
  EXPECT_EQ(a.complete_timed.solution.solution.cost(), from_nominal.solution.cost());
  const IndividualSolution ind = SolveIndividuallyWithTimeOptimization(t.problem, optimizer);
  EXPECT_EQ(a.individual_timed.solution.cost(), ind.cost());

  MethodComparisonOptions sequential;
  sequential.complete_fixed = sequential.individual_timed = false;
  sequential.complete_timed_start = TimedStart::kIndividualFixed;
  const MethodComparison b =
      CompareMethods(t.problem, *euler, t.settings.ilqr, t.descent, sequential);
  ASSERT_TRUE(b.IsSolutionUsable()) << b.message;
  EXPECT_FALSE(b.complete_fixed.ran);
  EXPECT_FALSE(b.individual_timed.ran);
  const Controls start = b.individual_fixed.solution.combined.trajectory.controls();
  TemporalSolution from_individual;
  optimizer.Solve(t.problem, &start, &from_individual);
  EXPECT_EQ(b.complete_timed.solution.solution.cost(), from_individual.solution.cost());
  // kGiven with those controls is the same solve.
  MethodComparisonOptions given;
  given.complete_fixed = given.individual_fixed = given.individual_timed = false;
  given.complete_timed_start = TimedStart::kGiven;
  given.given_controls = start;
  const MethodComparison g = CompareMethods(t.problem, *euler, t.settings.ilqr, t.descent, given);
  ASSERT_TRUE(g.IsSolutionUsable()) << g.message;
  EXPECT_EQ(g.complete_timed.solution.solution.cost(), from_individual.solution.cost());
}

// The individual fixed way from a first guess per phase: the guess is asked for with each
// phase's subproblem and index, and the solve starts there.
TEST(CompareMethods, TheIndividualWayStartsFromThePhaseGuess) {
  const Table1Case t;
  auto euler = MakeIntegrator("euler");
  MethodComparisonOptions ways;
  ways.complete_fixed = ways.complete_timed = ways.individual_timed = false;
  std::vector<int> asked;
  ways.phase_guess = [&asked](const HybridProblem& subproblem, int phase) {
    asked.push_back(phase);
    EXPECT_EQ(subproblem.phase_count(), 1);
    return std::vector<Vector>(subproblem.phases[0].steps, Vector::Constant(1, 0.5));
  };
  const MethodComparison c = CompareMethods(t.problem, *euler, t.settings.ilqr, t.descent, ways);
  ASSERT_TRUE(c.IsSolutionUsable()) << c.message;
  EXPECT_EQ(asked, (std::vector<int>{0, 1, 2}));
  for (const IlqrSummary& s : c.individual_fixed.solution.summaries) {
    ASSERT_TRUE(s.IsSolutionUsable());
    EXPECT_NE(s.initial_cost, 0.0);
  }
  // From u = 0.5 the first phase starts elsewhere than from the nominal u = 0.
  HybridIlqr solver(*euler, t.settings.ilqr);
  const IndividualSolution from_nominal = SolveIndividually(t.problem, solver);
  EXPECT_NE(c.individual_fixed.solution.summaries[0].initial_cost,
            from_nominal.summaries[0].initial_cost);
}

TEST(CompareMethods, RefusesATimedWayWithoutTheSolutionItStartsFrom) {
  const Table1Case t;
  auto euler = MakeIntegrator("euler");
  auto expect_refused = [&](const MethodComparisonOptions& ways, const std::string& naming) {
    try {
      CompareMethods(t.problem, *euler, t.settings.ilqr, t.descent, ways);
      ADD_FAILURE() << "no throw; expected one naming " << naming;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(naming), std::string::npos) << e.what();
    }
  };
  MethodComparisonOptions ways;
  ways.complete_fixed = false;
  expect_refused(ways, "complete_timed_start = fixed_solution needs complete_fixed = true");
  ways = {};
  ways.individual_fixed = false;
  expect_refused(ways, "individual_timed_start = fixed_solution needs individual_fixed = true");
  ways = {};
  ways.individual_timed_start = TimedStart::kIndividualFixed;
  expect_refused(ways, "individual_timed_start = individual_fixed: expected nominal or");
  ways = {};
  ways.complete_timed_start = TimedStart::kGiven;
  expect_refused(ways, "complete_timed_start = given needs given_controls");
  ways = {};
  ways.complete_timed = false;
  ways.analyze_complete_curvature = true;
  expect_refused(ways, "analyze_complete_curvature needs complete_timed = true");
}

}  // namespace
}  // namespace multiphase
