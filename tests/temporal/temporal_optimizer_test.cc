#include "temporal/temporal_optimizer.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <string>
#include <vector>

#include "integrators/integrator_factory.h"
#include "models/linear_switching.h"
#include "tests/hybrid/hybrid_test_problems.h"

namespace multiphase {
namespace {

// A problem with a true interior minimum in tau: the linear problem with a time cost on every
// phase (without one, J* keeps falling as the phases lengthen).
HybridProblem TimedLinearProblem() {
  LinearSwitchingParameters parameters;
  parameters.step = 0.02;
  HybridProblem p = MakeLinearSwitchingProblem(parameters);
  for (Phase& phase : p.phases) phase.time_cost_weight = 1.0;
  return p;
}

TEST(TemporalOptimizer, LbfgsReachesAStationaryPoint) {
  auto euler = MakeIntegrator("euler");
  TemporalOptimizer optimizer(*euler);
  TemporalSolution solution;
  const TemporalSummary summary = optimizer.Solve(TimedLinearProblem(), nullptr, &solution);
  ASSERT_EQ(summary.termination, TemporalTermination::kConvergence) << summary.BriefReport();
  EXPECT_LE(summary.final_gradient_norm, 1e-6 * (1.0 + summary.final_cost));
  EXPECT_LT(summary.final_cost, summary.initial_cost);
  EXPECT_TRUE(solution.problem.durations().isApprox(summary.final_durations));
  // The inner solution keeps the problem at the optimized durations, not the one given.
  ASSERT_TRUE(solution.solution.problem);
  EXPECT_EQ(solution.solution.problem->durations(), solution.problem.durations());
  EXPECT_EQ(solution.MakePolicy().duration(1), solution.problem.phases[1].duration);
  EXPECT_EQ(solution.solution.MakePolicy().duration(1), solution.problem.phases[1].duration);
  const CurvatureReport curvature = AnalyzeCurvature(optimizer, solution);
  EXPECT_EQ(curvature.classification, "strict local minimum") << curvature.eigenvalues.transpose();
}

// With a small enough learning rate (a large one jumps into another basin on its first step) the
// paper's update follows the descent to the same local minimum, in far more iterations.
TEST(TemporalOptimizer, PapersGradientDescentDecreasesTheCostToTheSamePoint) {
  auto euler = MakeIntegrator("euler");
  TemporalOptions options;
  options.method = TemporalMethod::kGradientDescent;
  options.learning_rate = 1e-3;
  options.max_iterations = 3000;
  options.gradient_tolerance = 1e-5;
  TemporalOptimizer gd(*euler, options);
  TemporalSolution by_gd, by_lbfgs;
  const TemporalSummary s = gd.Solve(TimedLinearProblem(), nullptr, &by_gd);
  ASSERT_TRUE(s.IsSolutionUsable()) << s.BriefReport();
  for (size_t i = 1; i < s.iterations.size(); ++i)
    EXPECT_LE(s.iterations[i].cost, s.iterations[i - 1].cost);
  TemporalOptimizer lbfgs(*euler);
  const TemporalSummary lbfgs_summary = lbfgs.Solve(TimedLinearProblem(), nullptr, &by_lbfgs);
  EXPECT_NEAR(by_gd.solution.cost(), by_lbfgs.solution.cost(), 1e-6 * by_lbfgs.solution.cost());
  EXPECT_LT((by_gd.problem.durations() - by_lbfgs.problem.durations()).norm(), 1e-3);
  EXPECT_GT(s.iterations.size(), 10 * lbfgs_summary.iterations.size());
}

TEST(TemporalOptimizer, FixedFinalTimeKeepsTf) {
  auto rk4 = MakeIntegrator("rk4");
  TemporalOptions options;
  options.final_time = FinalTime::kFixed;
  TemporalOptimizer optimizer(*rk4, options);
  TemporalSolution solution;
  const HybridProblem problem = MakeLinearSwitchingProblem();
  const TemporalSummary summary = optimizer.Solve(problem, nullptr, &solution);
  ASSERT_TRUE(summary.IsSolutionUsable()) << summary.BriefReport();
  EXPECT_NEAR(solution.problem.switch_times()[2], 3.0, 1e-12);
  EXPECT_LT(summary.final_cost, summary.initial_cost);
  // Stationary on sum(dtau) = 0: the gradient entries are equal.
  const Vector g = solution.gradient.duration;
  EXPECT_LT((g.array() - g.mean()).abs().maxCoeff(), 1e-5 * summary.final_cost);
}

TEST(TemporalOptimizer, RespectsDurationBounds) {
  auto euler = MakeIntegrator("euler");
  TemporalOptions options;
  options.lower_durations = Eigen::Vector3d(0.5, 0.5, 0.5);
  options.upper_durations = Eigen::Vector3d(1.2, 1.3, 1.4);
  TemporalOptimizer optimizer(*euler, options);
  TemporalSolution solution;
  const TemporalSummary summary = optimizer.Solve(MakeLinearSwitchingProblem(), nullptr, &solution);
  ASSERT_TRUE(summary.IsSolutionUsable()) << summary.BriefReport();
  const Vector tau = solution.problem.durations();
  EXPECT_TRUE((tau.array() <= options.upper_durations.array()).all()) << tau.transpose();
  EXPECT_TRUE((tau.array() >= options.lower_durations.array()).all()) << tau.transpose();
}

TEST(TemporalOptimizer, IndividualTimeOptimizationOptimizesEachPhase) {
  auto euler = MakeIntegrator("euler");
  TemporalOptimizer optimizer(*euler);
  std::vector<TemporalSummary> summaries;
  const HybridProblem problem = TimedLinearProblem();
  const IndividualSolution individual =
      SolveIndividuallyWithTimeOptimization(problem, optimizer, &summaries);
  ASSERT_TRUE(individual.IsSolutionUsable());
  ASSERT_EQ(summaries.size(), 3u);
  for (const auto& s : summaries)
    EXPECT_EQ(s.termination, TemporalTermination::kConvergence) << s.BriefReport();
  EXPECT_NEAR(individual.cost(),
              individual.phase_costs[0] + individual.phase_costs[1] + individual.phase_costs[2],
              1e-9 * individual.cost());
  for (int j = 0; j < 3; ++j) {
    EXPECT_DOUBLE_EQ(individual.problem.phases[j].duration, summaries[j].final_durations[0]);
  }
  ASSERT_TRUE(individual.combined.problem);
  EXPECT_EQ(individual.combined.problem->durations(), individual.problem.durations());
  HybridIlqr fixed(*euler);
  EXPECT_LT(individual.cost(), SolveIndividually(problem, fixed).cost());
}

// A start from which Ceres's line search used to stop ("Parameter tolerance reached. Relative
// step_norm: 0") far from any stationary point, |dJ/dtau| = 11.4 at tau = (18.17, 1.49, 1.36),
// where a small step along -g still lowered J from 1.217 to 0.748.
TEST(TemporalOptimizer, LbfgsDoesNotStopAtAFailedLineSearch) {
  auto euler = MakeIntegrator("euler");
  TemporalOptimizer optimizer(*euler);
  HybridProblem problem = MakeLinearSwitchingProblem();
  problem.set_durations(Eigen::Vector3d(0.7330856429608027, 1.412710798926224, 1.2859364023717088));
  TemporalSolution solution;
  const TemporalSummary summary = optimizer.Solve(problem, nullptr, &solution);
  ASSERT_EQ(summary.termination, TemporalTermination::kConvergence) << summary.BriefReport();
  EXPECT_LE(summary.final_gradient_norm, 1e-6 * (1.0 + summary.final_cost))
      << summary.BriefReport();
  EXPECT_LT(summary.final_cost, 0.748);
}

// Table I, row (4) on an exact-derivative discretization: every exact descent from (1, 2, 3)
// ends at the stationary point near (1.509, 2.730, 4.135), J* = 6.5876 (rk4 is within 1e-9 of
// the exact flow here), and says so.
TEST(TemporalOptimizer, TableOneCompleteProblemConvergesToItsStationaryPoint) {
  auto rk4 = MakeIntegrator("rk4");
  TemporalOptimizer optimizer(*rk4);
  TemporalSolution solution;
  const TemporalSummary summary = optimizer.Solve(MakeLinearSwitchingProblem(), nullptr, &solution);
  ASSERT_EQ(summary.termination, TemporalTermination::kConvergence) << summary.BriefReport();
  EXPECT_NEAR(summary.final_cost, 6.58762, 1e-4);
  const Vector T = solution.problem.switch_times();
  EXPECT_NEAR(T[0], 1.509, 5e-3);
  EXPECT_NEAR(T[1], 2.730, 5e-3);
  EXPECT_NEAR(T[2], 4.135, 5e-3);
  const CurvatureReport curvature = AnalyzeCurvature(optimizer, solution);
  EXPECT_EQ(curvature.classification, "strict local minimum") << curvature.eigenvalues.transpose();
  EXPECT_GT(curvature.eigenvalues[0], 0.0);
}

// On an adaptive integrator the gradient is known only to its error floor (GradientFloor():
// 1e3 rtol (1 + |J|); measured 2.3e-4 on this problem at rtol 1e-6,
// tests/temporal/gradient_accuracy_test.cc), far above gradient_tolerance = 1e-6: the solve
// stops once the gradient is below the floor, says so, and asks no inner solve for more
// accuracy than that (measured: 18 inner solves). Fixed-step integrators have no floor (their
// results must not change).
TEST(TemporalOptimizer, StopsAtTheIntegratorsGradientFloor) {
  EXPECT_EQ(TemporalOptimizer(*MakeIntegrator("euler")).GradientFloor(), 0.0);
  EXPECT_EQ(TemporalOptimizer(*MakeIntegrator("rk4")).GradientFloor(), 0.0);
  IntegratorOptions coarse;
  coarse.rtol = 1e-6;
  coarse.atol = 1e-8;
  auto cvodes = MakeIntegrator("cvodes_bdf", coarse);
  TemporalOptions options;
  options.inner.num_threads = 1;
  TemporalOptimizer optimizer(*cvodes, options);
  EXPECT_DOUBLE_EQ(optimizer.GradientFloor(), 1e-3);
  TemporalSolution solution;
  const TemporalSummary summary = optimizer.Solve(MakeLinearSwitchingProblem(), nullptr, &solution);
  ASSERT_EQ(summary.termination, TemporalTermination::kConvergence) << summary.BriefReport();
  EXPECT_NE(summary.message.find("converged to the integrator's accuracy"), std::string::npos)
      << summary.BriefReport();
  EXPECT_LE(summary.final_gradient_norm, 1e-3 * (1.0 + summary.final_cost));
  EXPECT_GT(summary.final_gradient_norm, 1e-6 * (1.0 + summary.final_cost));
  EXPECT_LE(summary.num_inner_solves, 30) << summary.BriefReport();
  // Still Table I's stationary point, to what a gradient error of 1e-3 (1 + |J|) allows.
  EXPECT_NEAR(summary.final_cost, 6.58762, 1e-3);
  const Vector T = solution.problem.switch_times();
  EXPECT_NEAR(T[0], 1.509, 2e-2);
  EXPECT_NEAR(T[1], 2.730, 2e-2);
  EXPECT_NEAR(T[2], 4.135, 2e-2);
  std::printf("%s\n", summary.BriefReport().c_str());
}

// An optimum on an active bound: phase 1 costs time heavily, so its duration goes to its
// lower bound, where the gradient stays positive. The projected gradient is what vanishes.
TEST(TemporalOptimizer, ConvergesOnAnActiveDurationBound) {
  auto rk4 = MakeIntegrator("rk4");
  TemporalOptions options;
  options.lower_durations = Eigen::Vector3d(0.8, 0.1, 0.1);
  TemporalOptimizer optimizer(*rk4, options);
  HybridProblem problem = TimedLinearProblem();
  problem.phases[0].time_cost_weight = 200.0;
  TemporalSolution solution;
  const TemporalSummary summary = optimizer.Solve(problem, nullptr, &solution);
  ASSERT_EQ(summary.termination, TemporalTermination::kConvergence) << summary.BriefReport();
  EXPECT_NEAR(solution.problem.durations()[0], 0.8, 1e-4);
  EXPECT_GT(solution.gradient.duration[0], 1.0);  // pushing into the bound
  EXPECT_LE(summary.final_gradient_norm, 1e-6 * (1.0 + summary.final_cost));
}

// An inner solve that fails on its first linearization has made no iteration: its J is that
// of the initial controls, not J*(tau), so the evaluation fails and the solve says FAILURE
// with the inner solve's reason instead of a converged J.
TEST(TemporalOptimizer, AnInnerSolveWithoutIterationsIsAFailedEvaluation) {
  IntegratorOptions hopeless;
  hopeless.max_internal_steps = 1;
  auto cvodes = MakeIntegrator("cvodes_bdf", hopeless);
  for (const TemporalMethod method : {TemporalMethod::kLbfgs, TemporalMethod::kGradientDescent}) {
    TemporalOptions options;
    options.method = method;
    TemporalOptimizer optimizer(*cvodes, options);
    TemporalSolution solution;
    const TemporalSummary summary =
        optimizer.Solve(MakeLinearSwitchingProblem(), nullptr, &solution);
    EXPECT_EQ(summary.termination, TemporalTermination::kFailure) << summary.BriefReport();
    EXPECT_NE(summary.message.find("iLQR"), std::string::npos) << summary.message;
    EXPECT_GT(summary.num_failed_inner_solves, 0);
  }
}

// Without a lower bound a phase that the optimum removes collapses towards 0; the message says
// which one.
TEST(TemporalOptimizer, NamesAPhaseWhoseDurationCollapses) {
  auto rk4 = MakeIntegrator("rk4");
  TemporalOptimizer optimizer(*rk4);
  HybridProblem problem = TimedLinearProblem();
  problem.phases[1].time_cost_weight = 1e7;
  TemporalSolution solution;
  const TemporalSummary summary = optimizer.Solve(problem, nullptr, &solution);
  ASSERT_TRUE(summary.IsSolutionUsable()) << summary.BriefReport();
  ASSERT_LT(solution.problem.durations()[1], 1e-6) << summary.BriefReport();
  EXPECT_NE(summary.message.find("phase 1's duration collapsed"), std::string::npos)
      << summary.message;
}

// ---- Stopping tests that scale alone cannot meet (issue 25). ----

// Phases of x1' = x2, x2' = -x1 + u (one mode, an identity switch between phases), running
// cost 0.1 u^2, terminal 100 |x - (1, 0)|^2, 50 steps and 1 s each, time weights as given.
HybridProblem OscillatorProblem(const std::vector<double>& time_weights) {
  auto system = std::make_shared<HybridSystem>();
  system->AddMode("oscillator", std::make_shared<LinearOscillator>(LinearOscillatorModel{1.0}));
  Transition same;
  same.from_mode = same.to_mode = 0;
  if (time_weights.size() > 1) system->AddTransition(same);
  HybridProblem problem;
  problem.system = system;
  problem.initial_state = Vector::Zero(2);
  for (const double w : time_weights) {
    Phase phase;
    phase.running_cost = std::make_shared<QuadraticRunningCost>(
        Matrix::Zero(2, 2), Vector::Zero(2), Matrix::Constant(1, 1, 0.1), Vector::Zero(1));
    phase.steps = 50;
    phase.duration = 1.0;
    phase.time_cost_weight = w;
    problem.phases.push_back(phase);
  }
  problem.switches.resize(time_weights.size() - 1);
  problem.terminal_cost = std::make_shared<QuadraticPointCost>(100.0 * Matrix::Identity(2, 2),
                                                               Eigen::Vector2d(1.0, 0.0));
  return problem;
}

// J* at given durations: the inner problem is linear-quadratic on euler, solved with every
// tolerance at 0 (it ends on max_iterations, at the optimum to rounding).
double OptimalCostAt(HybridProblem problem, const Vector& durations) {
  problem.set_durations(durations);
  auto euler = MakeIntegrator("euler");
  IlqrOptions exact;
  exact.function_tolerance = exact.expected_reduction_tolerance = exact.gradient_tolerance = 0.0;
  exact.max_iterations = 10;
  HybridIlqr solver(*euler, exact);
  IlqrSolution solution;
  solver.Solve(problem, nullptr, &solution);
  return solution.cost();
}

// The probe: a time weight of 1e8 makes dJ/dtau ~ 1e8, and the optimum is the duration's lower
// bound. The old measure, tau - P(tau - g), was the 0.5 s left to the bound and passed
// 1e-6 (1 + |J|) at the first point; the projected gradient is 1e8 there.
TEST(TemporalOptimizerStopping, AHeavyTimeWeightDrivesTheDurationToItsBound) {
  auto euler = MakeIntegrator("euler");
  TemporalOptions options;
  options.lower_durations = Vector::Constant(1, 0.5);
  TemporalOptimizer optimizer(*euler, options);
  TemporalSolution solution;
  const HybridProblem problem = OscillatorProblem({1e8});
  const TemporalSummary summary = optimizer.Solve(problem, nullptr, &solution);
  ASSERT_FALSE(summary.iterations.empty());
  EXPECT_NEAR(summary.iterations.front().gradient_norm, 1e8, 1e6);  // the real gradient
  EXPECT_EQ(summary.termination, TemporalTermination::kConvergence) << summary.BriefReport();
  EXPECT_GT(summary.iterations.size(), 1u) << summary.BriefReport();
  EXPECT_NEAR(solution.problem.durations()[0], 0.5, 1e-7) << summary.BriefReport();
  const double optimum = OptimalCostAt(problem, Vector::Constant(1, 0.5));
  EXPECT_NEAR(summary.final_cost, optimum, 1e-7 * optimum) << summary.BriefReport();
  EXPECT_LE(summary.final_gradient_norm, 1e-6 * (1.0 + summary.final_cost));
}

// The probe: a fixed final time of 2 s with time weights (1e6, 0). The first phase shrinks to
// its lower bound and the second takes the rest; the old measure passed at (1, 1).
TEST(TemporalOptimizerStopping, AFixedFinalTimeMovesTheTimeToTheCheapPhase) {
  auto euler = MakeIntegrator("euler");
  TemporalOptions options;
  options.final_time = FinalTime::kFixed;
  options.lower_durations = Eigen::Vector2d(0.2, 0.2);
  TemporalOptimizer optimizer(*euler, options);
  TemporalSolution solution;
  const HybridProblem problem = OscillatorProblem({1e6, 0.0});
  const TemporalSummary summary = optimizer.Solve(problem, nullptr, &solution);
  ASSERT_FALSE(summary.iterations.empty());
  EXPECT_GT(summary.iterations.front().gradient_norm, 1e5);  // (g0 - g1) / 2 ~ 5e5
  EXPECT_EQ(summary.termination, TemporalTermination::kConvergence) << summary.BriefReport();
  const Vector tau = solution.problem.durations();
  EXPECT_NEAR(tau[0], 0.2, 1e-7) << summary.BriefReport();
  EXPECT_NEAR(tau.sum(), 2.0, 1e-12);
  const double optimum = OptimalCostAt(problem, Eigen::Vector2d(0.2, 1.8));
  EXPECT_NEAR(summary.final_cost, optimum, 2e-7 * optimum) << summary.BriefReport();
}

TEST(TemporalOptimizerStopping, ANegativeTimeWeightIsRejectedNamingThePhase) {
  auto euler = MakeIntegrator("euler");
  TemporalOptimizer optimizer(*euler);
  TemporalSolution solution;
  HybridProblem problem = OscillatorProblem({0.0, -1.0});
  try {
    optimizer.Solve(problem, nullptr, &solution);
    FAIL() << "a negative time weight was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("phase 1 time_cost_weight = -1: must be >= 0"),
              std::string::npos)
        << e.what();
  }
}

// The iLQR's decision for a failure after progress (IlqrSummary::failed_after_progress), in
// the outer loop: never CONVERGENCE at such a point, and not FAILURE either: NO_CONVERGENCE
// with the best point found and the inner solve's cause.
TEST(TemporalOptimizerStopping, InnerFailuresAfterProgressEndInNoConvergenceNamingThem) {
  auto euler = MakeIntegrator("euler");
  TemporalOptions options;
  options.max_iterations = 3;
  TemporalOptimizer optimizer(*euler, options);
  TemporalSolution solution;
  const HybridProblem problem = testing::WithFaultyDynamics(
      MakeLinearSwitchingProblem(), 0, testing::FaultyDynamics::Fault::kNanBeyondUnitPosition);
  const TemporalSummary summary = optimizer.Solve(problem, nullptr, &solution);
  EXPECT_EQ(summary.termination, TemporalTermination::kNoConvergence) << summary.BriefReport();
  EXPECT_TRUE(summary.IsSolutionUsable());
  EXPECT_TRUE(solution.inner_summary.failed_after_progress) << summary.BriefReport();
  EXPECT_NE(summary.message.find("the inner solve at the final durations stopped on a failure"),
            std::string::npos)
      << summary.message;
  EXPECT_NE(summary.message.find("trial rollouts failed"), std::string::npos) << summary.message;
}

TEST(TemporalOptimizer, RejectsInvalidOptions) {
  auto euler = MakeIntegrator("euler");
  TemporalOptions options;
  options.max_iterations = 0;
  EXPECT_THROW(TemporalOptimizer(*euler, options), std::invalid_argument);
  options = {};
  options.method = TemporalMethod::kGradientDescent;
  options.final_time = FinalTime::kFixed;
  EXPECT_THROW(TemporalOptimizer(*euler, options), std::invalid_argument);
  options = {};
  options.learning_rate = -1;
  EXPECT_THROW(TemporalOptimizer(*euler, options), std::invalid_argument);
  options = {};
  options.inner.num_threads = 0;
  try {
    TemporalOptimizer optimizer(*euler, options);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "temporal options: inner: num_threads = 0: must be >= 1");
  }
  TemporalOptimizer optimizer(*euler, TemporalOptions{});
  TemporalSolution solution;
  HybridProblem bad = MakeLinearSwitchingProblem();
  bad.phases[0].steps = -1;
  EXPECT_THROW(optimizer.Solve(bad, nullptr, &solution), std::invalid_argument);
}

// The callback sees every outer iteration, the start included, in order, with the records
// the summary keeps; each of its stops ends the solve at once, at the iterate it saw.
class TemporalCallbackTest : public ::testing::TestWithParam<TemporalMethod> {
 protected:
  TemporalOptions Options() const {
    TemporalOptions options;
    options.method = GetParam();
    options.learning_rate = 1e-3;  // small enough to stay in the basin (see above)
    options.inner.num_threads = 1;
    return options;
  }
};

TEST_P(TemporalCallbackTest, SeesEveryOuterIteration) {
  auto euler = MakeIntegrator("euler");
  TemporalOptions options = Options();
  options.max_iterations = 5;
  std::vector<TemporalIteration> seen;
  options.callback = [&seen](const TemporalIteration& it) {
    seen.push_back(it);
    return CallbackReturn::kContinue;
  };
  TemporalOptimizer optimizer(*euler, options);
  TemporalSolution solution;
  const TemporalSummary summary = optimizer.Solve(TimedLinearProblem(), nullptr, &solution);
  ASSERT_TRUE(summary.IsSolutionUsable()) << summary.BriefReport();
  ASSERT_EQ(seen.size(), summary.iterations.size());
  ASSERT_GE(seen.size(), 3u);
  for (size_t i = 0; i < seen.size(); ++i) {
    EXPECT_EQ(seen[i].iteration, static_cast<int>(i));
    EXPECT_EQ(seen[i].cost, summary.iterations[i].cost);
    EXPECT_EQ(seen[i].durations, summary.iterations[i].durations);
  }
}

TEST_P(TemporalCallbackTest, AStopReturnsAtOnceWithItsTermination) {
  auto euler = MakeIntegrator("euler");
  for (const CallbackReturn stop :
       {CallbackReturn::kAbort, CallbackReturn::kTerminateSuccessfully}) {
    SCOPED_TRACE(ToString(stop));
    TemporalOptions options = Options();
    int calls = 0;
    options.callback = [&calls, stop](const TemporalIteration& it) {
      ++calls;
      return it.iteration < 2 ? CallbackReturn::kContinue : stop;
    };
    TemporalOptimizer optimizer(*euler, options);
    TemporalSolution solution;
    const TemporalSummary summary = optimizer.Solve(TimedLinearProblem(), nullptr, &solution);
    EXPECT_EQ(calls, 3);
    ASSERT_EQ(summary.iterations.size(), 3u);  // nothing recorded after the stop
    EXPECT_EQ(summary.termination, stop == CallbackReturn::kAbort
                                       ? TemporalTermination::kUserAbort
                                       : TemporalTermination::kUserSuccess);
    EXPECT_EQ(summary.IsSolutionUsable(), stop != CallbackReturn::kAbort);
    EXPECT_EQ(summary.message, std::string("the iteration callback returned ") + ToString(stop) +
                                   " at outer iteration 2");
    // The solution is the iterate the callback saw last.
    EXPECT_EQ(solution.problem.durations(), summary.iterations.back().durations);
    EXPECT_EQ(summary.final_durations, summary.iterations.back().durations);
    EXPECT_EQ(summary.final_cost, summary.iterations.back().cost);
  }
}

INSTANTIATE_TEST_SUITE_P(Methods, TemporalCallbackTest,
                         ::testing::Values(TemporalMethod::kLbfgs,
                                           TemporalMethod::kGradientDescent),
                         [](const ::testing::TestParamInfo<TemporalMethod>& param_info) {
                           return std::string(ToString(param_info.param));
                         });

TEST(TemporalOptimizer, ProgressLinesGoToTheLogSink) {
  auto euler = MakeIntegrator("euler");
  TemporalOptions options;
  options.max_iterations = 2;
  options.log_to_stderr = true;
  options.inner.log_to_stderr = true;
  std::vector<std::string> outer, inner;
  options.log_sink = [&outer](const std::string& line) { outer.push_back(line); };
  options.inner.log_sink = [&inner](const std::string& line) { inner.push_back(line); };
  TemporalOptimizer optimizer(*euler, options);
  TemporalSolution solution;
  const TemporalSummary summary = optimizer.Solve(TimedLinearProblem(), nullptr, &solution);
  ASSERT_EQ(outer.size(), summary.iterations.size() + 1);  // a line each, then the report
  EXPECT_EQ(outer[0].rfind("  time-opt   0  J ", 0), 0u) << outer[0];
  EXPECT_EQ(outer.back(), "  " + summary.BriefReport());
  ASSERT_FALSE(inner.empty());
  EXPECT_EQ(inner[0].rfind("  iLQR   1  J ", 0), 0u) << inner[0];
  for (const std::string& line : outer) EXPECT_EQ(line.find('\n'), std::string::npos);
}

}  // namespace
}  // namespace multiphase
