// Periodic event-based gains: the fixed point of the periodic recursion is the discrete
// algebraic Riccati equation's solution on a time-invariant problem; the event projection and
// the closure give the cycle map of an exactly simulated bouncing mass; bounds, divergence
// and bad input.
#include "hybrid/periodic_gains.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "hybrid/point_costs.h"
#include "integrators/integrator_factory.h"
#include "tests/hybrid/bounce_problem.h"
#include "tests/test_support.h"

namespace multiphase {
namespace {

using testing::BounceProblem;
using testing::kGravity;
using testing::kLaunchSpeed;

struct Linearized {
  Trajectory trajectory;
  Linearization linearization;
};

// RK4 is exact on this flight (the state is a quadratic in t for u held constant).
Linearized LinearizeNominal(const HybridProblem& problem, const std::string& integrator = "rk4") {
  auto rk4 = MakeIntegrator(integrator);
  TrajectoryEvaluator evaluator(*rk4, 1);
  Linearized l;
  std::string error;
  EXPECT_TRUE(evaluator.Rollout(problem, NominalControls(problem), &l.trajectory, &error)) << error;
  EXPECT_TRUE(evaluator.Linearize(problem, l.trajectory, &l.linearization, &error)) << error;
  return l;
}

// Landing on y = 0 (falling), then the bounce v -> -v starts the next cycle.
CycleEvents BounceEvents(int phases) {
  CycleEvents events;
  events.switch_guard_gradients.assign(phases - 1, Vector());
  events.end_guard_gradient = Eigen::Vector2d(1.0, 0.0);
  events.closure_jacobian = Eigen::Vector2d(1.0, -1.0).asDiagonal();
  return events;
}

// The next launch state from x0 = (y0, v0) under u_k = L_k (x - x_ref,k) held over each step
// of length h, integrated exactly, until y falls through 0. x_ref,k is the nominal state;
// past the last step (a late landing) the last gain acts on the nominal extrapolated along its
// final flow (x_N + f_N (t - T)), so that the law's control stays the nominal one to first
// order: what the event projection assumes.
Vector ExactBounce(const Vector& x0, const std::vector<Matrix>& gains,
                   const std::vector<Vector>& nominal, double h) {
  const int n = static_cast<int>(gains.size());
  const Vector flow_end = Eigen::Vector2d(nominal[n][1], -kGravity);
  double y = x0[0], v = x0[1];
  for (int k = 0; k < 10 * n; ++k) {
    const Vector reference = k < n ? nominal[k] : Vector(nominal[n] + flow_end * ((k - n) * h));
    const double a =
        (gains[std::min(k, n - 1)] * (Eigen::Vector2d(y, v) - reference))(0) - kGravity;
    // The positive root of y + v t + a t^2 / 2 = 0 on a falling crossing.
    const double disc = v * v - 2.0 * a * y;
    const double t = disc >= 0 ? (-v - std::sqrt(disc)) / a : -1.0;
    if (t > 1e-12 && t <= h) return Eigen::Vector2d(0.0, -(v + a * t));
    y += v * h + 0.5 * a * h * h;
    v += a * h;
  }
  ADD_FAILURE() << "no landing";
  return Vector::Zero(2);
}

// The events from the system: the identity switches have no guard, the bounce closes the cycle.
TEST(MakeCycleEvents, TakesTheGuardsAndTheJumpFromTheSystem) {
  const HybridProblem problem = BounceProblem(2, 10);
  const Linearized l = LinearizeNominal(problem);
  const CycleEvents expected = BounceEvents(2);
  const CycleEvents events = MakeCycleEvents(problem, l.trajectory, 1);
  ASSERT_EQ(events.switch_guard_gradients.size(), 1u);
  EXPECT_EQ(events.switch_guard_gradients[0].size(), 0);
  EXPECT_EQ(events.end_guard_gradient, expected.end_guard_gradient);
  EXPECT_EQ(events.closure_jacobian, expected.closure_jacobian);
  const CycleEvents time_based = events.TimeBased();
  EXPECT_EQ(time_based.end_guard_gradient.size(), 0);
  EXPECT_EQ(time_based.closure_jacobian, expected.closure_jacobian);
  // Two transitions lead from flight into flight: the closing one must be named.
  EXPECT_THROW(MakeCycleEvents(problem, l.trajectory), std::invalid_argument);
  EXPECT_THROW(MakeCycleEvents(problem, l.trajectory, 2), std::invalid_argument);
  try {
    MakeCycleEvents(problem, l.trajectory, 0);
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "closing transition 0 has no guard: the cycle's end event needs one");
  }
  Trajectory short_cycle = l.trajectory;
  short_cycle.phases.pop_back();
  EXPECT_THROW(MakeCycleEvents(problem, short_cycle, 1), std::invalid_argument);
}

TEST(ClosedLoopCycleMap, UnforcedBounceMatchesTheAnalyticMap) {
  // y+ = 0, v+ = sqrt(v0^2 + 2 g y0): d(y+, v+)/d(y0, v0) = [[0, 0], [g / v0, 1]].
  const HybridProblem problem = BounceProblem(1, 40);
  const Linearized l = LinearizeNominal(problem);
  const std::vector<std::vector<Matrix>> zero(1, std::vector<Matrix>(40, Matrix::Zero(1, 2)));
  const Matrix M =
      ClosedLoopCycleMap(problem, l.trajectory, l.linearization, BounceEvents(1), zero);
  const Matrix expected = (Matrix(2, 2) << 0, 0, kGravity / kLaunchSpeed, 1).finished();
  EXPECT_TRUE(testing::MatricesClose(M, expected, 1e-12));
  // Without the projection (time-based: the cycle ends at 2 v0 / g whatever the state), the
  // height error stays: y(T) = y0 + v0 T - ... depends on y0 and v0.
  CycleEvents time_based = BounceEvents(1);
  time_based.end_guard_gradient = Vector();
  const Matrix T = ClosedLoopCycleMap(problem, l.trajectory, l.linearization, time_based, zero);
  EXPECT_NEAR(T(0, 0), 1.0, 1e-12);
  EXPECT_NEAR(T(0, 1), 2.0 * kLaunchSpeed / kGravity, 1e-12);
}

TEST(ClosedLoopCycleMap, MatchesExactEventBasedSimulationWithFeedback) {
  const int steps = 40;
  for (const int phases : {1, 2}) {  // two phases: an identity switch at its time in between
    const HybridProblem problem = BounceProblem(phases, steps / phases);
    const Linearized l = LinearizeNominal(problem);
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> gain(-3.0, 3.0);
    std::vector<std::vector<Matrix>> gains(phases);
    std::vector<Matrix> all_gains;
    std::vector<Vector> nominal;
    for (int j = 0; j < phases; ++j) {
      for (int k = 0; k < steps / phases; ++k) {
        gains[j].push_back((Matrix(1, 2) << gain(rng), gain(rng)).finished());
        all_gains.push_back(gains[j].back());
        nominal.push_back(l.trajectory.phases[j].x[k]);
      }
    }
    nominal.push_back(l.trajectory.final_state());
    const double h = problem.phases[0].step_length();
    const Matrix M =
        ClosedLoopCycleMap(problem, l.trajectory, l.linearization, BounceEvents(phases), gains);
    const Matrix fd = testing::CentralDifferences(
        [&](const Vector& x0) { return ExactBounce(x0, all_gains, nominal, h); },
        problem.initial_state, 1e-6);
    EXPECT_TRUE(testing::MatricesClose(M, fd, 1e-7)) << "phases " << phases << "\nmap\n"
                                                     << M << "\nfd\n"
                                                     << fd;
  }
}

TEST(ComputePeriodicGains, TimeInvariantCycleGivesTheAlgebraicRiccatiSolution) {
  // Without gravity, events or a terminal cost, every step is the same linear-quadratic step:
  // the periodic fixed point is the discrete algebraic Riccati equation's, at every step.
  HybridProblem problem = BounceProblem(1, 7, 0.0);
  problem.terminal_cost = nullptr;
  problem.phases[0].running_cost = std::make_shared<QuadraticRunningCost>(
      Eigen::Vector2d(1.0, 0.5).asDiagonal(), Vector::Zero(2), Matrix::Constant(1, 1, 0.1),
      Vector::Zero(1));
  const Linearized l = LinearizeNominal(problem, "euler");
  CycleEvents events;
  events.end_guard_gradient = Vector();
  Policy policy;
  const PeriodicGainSummary summary =
      ComputePeriodicGains(problem, l.trajectory, l.linearization, events, {}, &policy);
  ASSERT_TRUE(summary.converged) << summary.BriefReport();
  const std::vector<std::vector<Matrix>> gains = policy.gains();

  // The same step's matrices, iterated as the Riccati difference equation to its fixed point.
  const StepResult& s = l.linearization.steps[0][0];
  Matrix S = Matrix::Zero(2, 2), K;
  for (int i = 0; i < 100000; ++i) {
    const Matrix H = s.cost_uu + s.B.transpose() * S * s.B;
    K = -H.ldlt().solve(s.cost_ux + s.B.transpose() * S * s.A);
    S = s.cost_xx + s.A.transpose() * S * s.A +
        (s.cost_ux + s.B.transpose() * S * s.A).transpose() * K;
  }
  EXPECT_TRUE(testing::MatricesClose(summary.start_hessian, S, 1e-8));
  for (const Matrix& L : gains[0]) EXPECT_TRUE(testing::MatricesClose(L, K, 1e-8));
}

TEST(ComputePeriodicGains, StabilizesTheBounceThatIsNeutrallyStableUnforced) {
  const HybridProblem problem = BounceProblem(2, 20);
  const Linearized l = LinearizeNominal(problem);
  const CycleEvents events = BounceEvents(2);
  Policy policy;
  const PeriodicGainSummary summary =
      ComputePeriodicGains(problem, l.trajectory, l.linearization, events, {}, &policy);
  ASSERT_TRUE(summary.converged) << summary.BriefReport();
  const std::vector<std::vector<Matrix>> gains = policy.gains();
  ASSERT_EQ(gains.size(), 2u);
  // The policy is the periodic one: phases started by their events, cyclic, extrapolated.
  EXPECT_EQ(policy.options().indexing, PolicyIndexing::kTimeSinceEvent);
  EXPECT_EQ(policy.options().past_end, PastPhaseEnd::kExtrapolate);
  EXPECT_EQ(policy.NextPhase(1), 0);
  EXPECT_EQ(policy.feedforward(0), l.trajectory.phases[0].u);
  const Matrix M = ClosedLoopCycleMap(problem, l.trajectory, l.linearization, events, gains);
  EXPECT_LT(M.eigenvalues().cwiseAbs().maxCoeff(), 0.9);
  // The unforced bounce keeps any change of energy: an eigenvalue 1.
  const std::vector<std::vector<Matrix>> zero = {std::vector<Matrix>(20, Matrix::Zero(1, 2)),
                                                 std::vector<Matrix>(20, Matrix::Zero(1, 2))};
  EXPECT_NEAR(ClosedLoopCycleMap(problem, l.trajectory, l.linearization, events, zero)
                  .eigenvalues()
                  .cwiseAbs()
                  .maxCoeff(),
              1.0, 1e-12);
}

TEST(ComputePeriodicGains, ControlsAtABoundGetNoGainAndTheCostToGoDiverges) {
  HybridProblem problem = BounceProblem(1, 20);
  problem.phases[0].control_lower = Vector::Zero(1);  // the nominal u = 0 sits on it
  const Linearized l = LinearizeNominal(problem);
  Policy policy;
  PeriodicGainOptions options;
  options.max_cycles = 50;
  const PeriodicGainSummary summary = ComputePeriodicGains(problem, l.trajectory, l.linearization,
                                                           BounceEvents(1), options, &policy);
  const std::vector<std::vector<Matrix>> gains = policy.gains();
  EXPECT_FALSE(summary.converged);
  EXPECT_EQ(summary.cycles, 50);
  EXPECT_NE(summary.message.find("stabilizable"), std::string::npos) << summary.message;
  for (const Matrix& L : gains[0]) EXPECT_EQ(L.norm(), 0.0);
}

TEST(ComputePeriodicGains, RejectsBadInput) {
  const HybridProblem problem = BounceProblem(2, 10);
  const Linearized l = LinearizeNominal(problem);
  Policy policy;
  CycleEvents events = BounceEvents(2);
  auto compute = [&](const CycleEvents& e, const PeriodicGainOptions& o = {}) {
    return ComputePeriodicGains(problem, l.trajectory, l.linearization, e, o, &policy);
  };
  EXPECT_NO_THROW(compute(events));
  // A guard along which the flow runs: the event time is not defined by the state.
  CycleEvents tangent = events;
  const Vector& x_end = l.trajectory.final_state();
  tangent.end_guard_gradient = Eigen::Vector2d(kGravity, x_end[1]);  // orthogonal to f = (v, -g)
  EXPECT_THROW(compute(tangent), std::invalid_argument);
  CycleEvents wrong = events;
  wrong.switch_guard_gradients.clear();
  EXPECT_THROW(compute(wrong), std::invalid_argument);
  wrong = events;
  wrong.end_guard_gradient = Vector::Ones(3);
  EXPECT_THROW(compute(wrong), std::invalid_argument);
  wrong = events;
  wrong.closure_jacobian = Matrix::Identity(3, 2);
  EXPECT_THROW(compute(wrong), std::invalid_argument);
  PeriodicGainOptions bad;
  bad.tolerance = 0.0;
  EXPECT_THROW(compute(events, bad), std::invalid_argument);
  bad = {};
  bad.max_cycles = 0;
  EXPECT_THROW(compute(events, bad), std::invalid_argument);
  bad = {};
  bad.policy.feedback_scale = NAN;
  EXPECT_THROW(compute(events, bad), std::invalid_argument);
  EXPECT_THROW(ComputePeriodicGains(problem, l.trajectory, l.linearization, events, {}, nullptr),
               std::invalid_argument);
  Trajectory short_trajectory = l.trajectory;
  short_trajectory.phases.pop_back();
  EXPECT_THROW(
      ComputePeriodicGains(problem, short_trajectory, l.linearization, events, {}, &policy),
      std::invalid_argument);
  const std::vector<std::vector<Matrix>> one_phase(1, std::vector<Matrix>(10, Matrix::Zero(1, 2)));
  EXPECT_THROW(ClosedLoopCycleMap(problem, l.trajectory, l.linearization, events, one_phase),
               std::invalid_argument);
}

}  // namespace
}  // namespace multiphase
