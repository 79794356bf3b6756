// The hybrid iLQR: exact on the linear-quadratic problem (against an independent Riccati
// recursion), feedback gains that are locally optimal, jumps, bounds, options.
#include "hybrid/ilqr.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "integrators/integrator_factory.h"
#include "models/linear_switching.h"
#include "tests/hybrid/hybrid_test_problems.h"
#include "tests/test_support.h"

namespace multiphase {
namespace {

// The optimal cost of the linear switching problem by an affine-quadratic dynamic programming
// written from the problem's definition: V(x) = x'Px + 2p'x + c; x+ = Ad x + Bd u per step;
// step cost R h u^2 (exact for u held constant); via costs before each jump.
struct Riccati {
  double cost;
  std::vector<double> first_controls;  // u_0 of each phase along the optimal trajectory
};

Riccati SolveByRiccati(const LinearSwitchingParameters& p, bool exact_flow) {
  const int phases = 3;
  std::vector<Matrix> Ad(phases), Bd(phases);
  std::vector<int> steps(phases);
  std::vector<double> h(phases);
  for (int j = 0; j < phases; ++j) {
    steps[j] = static_cast<int>(std::lround(p.durations[j] / p.step));
    h[j] = p.durations[j] / steps[j];
    const double k = p.stiffness[j];
    Matrix Ac(2, 2);
    Ac << 0, 1, -k, 0;
    if (exact_flow) {
      Ad[j].resize(2, 2);
      Ad[j] << LinearOscillatorFlow(k, Eigen::Vector2d(1, 0), 0, h[j]),
          LinearOscillatorFlow(k, Eigen::Vector2d(0, 1), 0, h[j]);
      Bd[j] = LinearOscillatorFlow(k, Eigen::Vector2d(0, 0), 1.0, h[j]);
    } else {
      Ad[j] = Matrix::Identity(2, 2) + h[j] * Ac;
      Bd[j] = h[j] * Eigen::Vector2d(0, 1);
    }
  }
  const Matrix Gamma = Eigen::Vector2d(p.jump_diagonal[0], p.jump_diagonal[1]).asDiagonal();
  // Terminal.
  Matrix P = p.final_weight * Matrix::Identity(2, 2);
  Vector q = -P * p.final_target;
  double c = p.final_target.dot(P * p.final_target);
  std::vector<std::vector<Matrix>> K(phases);
  std::vector<std::vector<double>> kff(phases);
  for (int j = phases - 1; j >= 0; --j) {
    K[j].resize(steps[j]);
    kff[j].resize(steps[j]);
    for (int k = steps[j] - 1; k >= 0; --k) {
      const Matrix& A = Ad[j];
      const Matrix& B = Bd[j];
      const double r = p.control_weight * h[j] + (B.transpose() * P * B)(0, 0);
      const Matrix BPA = B.transpose() * P * A;
      const double Bq = (B.transpose() * q)(0, 0);
      K[j][k] = -BPA / r;
      kff[j][k] = -Bq / r;
      // V(x) = min_u r u^2 + 2 u (BPA x + Bq) + x'A'PAx + 2 q'Ax + c
      const Matrix P_new = A.transpose() * P * A - BPA.transpose() * BPA / r;
      const Vector q_new = A.transpose() * q - BPA.transpose() * Bq / r;
      c = c - Bq * Bq / r;
      P = P_new;
      q = q_new;
    }
    if (j > 0) {  // V-(x) = Qv (x1 - target)^2 + V+(Gamma x)
      const double target = p.via_targets[j - 1];
      Matrix Qv = Matrix::Zero(2, 2);
      Qv(0, 0) = p.via_weight;
      P = Gamma.transpose() * P * Gamma + Qv;
      q = Gamma.transpose() * q + Qv * Eigen::Vector2d(-target, 0);
      c = c + p.via_weight * target * target;
    }
  }
  Riccati result;
  result.cost = p.initial_state.dot(P * p.initial_state) + 2 * q.dot(p.initial_state) + c;
  Vector x = p.initial_state;
  for (int j = 0; j < phases; ++j) {
    for (int k = 0; k < steps[j]; ++k) {
      const double u = (K[j][k] * x)(0, 0) + kff[j][k];
      if (k == 0) result.first_controls.push_back(u);
      x = Ad[j] * x + Bd[j] * u;
    }
    if (j + 1 < phases) x = Gamma * x;
  }
  return result;
}

TEST(HybridIlqr, LinearProblemMatchesRiccatiWithEuler) {
  const LinearSwitchingParameters parameters;
  const Riccati riccati = SolveByRiccati(parameters, /*exact_flow=*/false);
  auto euler = MakeIntegrator("euler");
  HybridIlqr solver(*euler);
  IlqrSolution solution;
  const IlqrSummary summary =
      solver.Solve(MakeLinearSwitchingProblem(parameters), nullptr, &solution);
  EXPECT_EQ(summary.termination, IlqrTermination::kConvergence) << summary.BriefReport();
  EXPECT_LE(summary.iterations.size(), 2u) << summary.BriefReport();
  EXPECT_NEAR(solution.cost(), riccati.cost, 1e-9 * riccati.cost);
  for (int j = 0; j < 3; ++j) {
    EXPECT_NEAR(solution.trajectory.phases[j].u[0][0], riccati.first_controls[j],
                1e-9 * (1 + std::abs(riccati.first_controls[j])));
  }
}

TEST(HybridIlqr, LinearProblemMatchesExactFlowRiccatiWithCvodes) {
  const LinearSwitchingParameters parameters;
  const Riccati riccati = SolveByRiccati(parameters, /*exact_flow=*/true);
  IntegratorOptions tight;
  tight.rtol = 1e-10;
  tight.atol = 1e-12;
  auto cvodes = MakeIntegrator("cvodes_bdf", tight);
  HybridIlqr solver(*cvodes);
  IlqrSolution solution;
  const IlqrSummary summary =
      solver.Solve(MakeLinearSwitchingProblem(parameters), nullptr, &solution);
  EXPECT_TRUE(summary.IsSolutionUsable()) << summary.BriefReport();
  EXPECT_LE(summary.iterations.size(), 3u) << summary.BriefReport();
  EXPECT_NEAR(solution.cost(), riccati.cost, 1e-7 * riccati.cost);
}

// u = u_opt + L (x - x_opt) from a perturbed start. On the LQ problem the gains are the exact
// optimal policy: the closed loop reaches the re-optimized cost.
TEST(HybridIlqr, FeedbackGainsAreExactOnTheLinearProblem) {
  auto euler = MakeIntegrator("euler");
  HybridIlqr solver(*euler);
  const HybridProblem problem = MakeLinearSwitchingProblem();
  IlqrSolution nominal, best;
  solver.Solve(problem, nullptr, &nominal);
  HybridProblem perturbed = problem;
  perturbed.initial_state = Eigen::Vector2d(0.3, -0.2);
  solver.Solve(perturbed, nullptr, &best);
  TrajectoryEvaluator evaluator(*euler, 1);
  Trajectory closed;
  std::string error;
  ASSERT_TRUE(evaluator.Rollout(perturbed, nominal.MakePolicy(perturbed), &closed, &error));
  EXPECT_NEAR(closed.cost.total(), best.cost(), 1e-9 * best.cost());
  EXPECT_GT(std::abs(best.cost() - nominal.cost()), 0.1);  // the perturbation matters
}

// On a nonlinear problem with a nonlinear jump the closed-loop cost agrees with the
// re-optimized one to second order in the perturbation, with a far smaller constant than the
// open loop. (iLQR's gains omit the dynamics' second derivatives, so the agreement is second
// order, not higher.)
TEST(HybridIlqr, FeedbackGainsAreLocallyOptimal) {
  HybridProblem problem = testing::PendulumSwingProblem();
  auto rk4 = MakeIntegrator("rk4");
  IlqrOptions options;
  options.function_tolerance = 1e-14;
  options.expected_reduction_tolerance = 1e-15;
  HybridIlqr solver(*rk4, options);
  IlqrSolution nominal;
  ASSERT_TRUE(solver.Solve(problem, nullptr, &nominal).IsSolutionUsable());
  TrajectoryEvaluator evaluator(*rk4, 1);
  std::vector<double> deltas, closed_errors, open_errors;
  for (double delta : {0.04, 0.02, 0.01}) {
    HybridProblem perturbed = problem;
    perturbed.initial_state += Eigen::Vector2d(delta, -delta);
    IlqrSolution best;
    const Controls warm = nominal.trajectory.controls();
    ASSERT_TRUE(solver.Solve(perturbed, &warm, &best).IsSolutionUsable());
    Trajectory closed, open;
    std::string error;
    ASSERT_TRUE(evaluator.Rollout(perturbed, nominal.MakePolicy(perturbed), &closed, &error));
    ASSERT_TRUE(evaluator.Rollout(perturbed, warm, &open, &error));
    deltas.push_back(delta);
    closed_errors.push_back(closed.cost.total() - best.cost());
    open_errors.push_back(open.cost.total() - best.cost());
    EXPECT_GE(closed_errors.back(), -1e-9);
    EXPECT_LT(closed_errors.back(), 0.05 * open_errors.back());
  }
  EXPECT_NEAR(testing::LogLogSlope(deltas, open_errors), 2.0, 0.3);
  EXPECT_GT(testing::LogLogSlope(deltas, closed_errors), 1.8);
}

TEST(HybridIlqr, IdentityJumpReproducesTheProblemWithoutASwitch) {
  HybridProblem split = testing::PendulumSwingProblem(50);
  split.phases[1] = split.phases[0];
  split.switches[0].via_cost = nullptr;
  // A transition from the first mode back into it: an identity jump, or none (also identity).
  auto system = std::make_shared<HybridSystem>(*split.system);
  Transition same;
  same.jump = std::make_shared<AffineJump>(AffineJump::Identity(2));
  split.switches[0].transition = system->AddTransition(same);
  HybridProblem with_identity = split;
  with_identity.system = system;
  auto without_jump = std::make_shared<HybridSystem>(*system);
  without_jump->transitions.back().jump = nullptr;
  split.system = without_jump;
  HybridProblem whole = split;
  whole.phases.resize(1);
  whole.phases[0].steps = 100;
  whole.phases[0].duration = 2.0;
  whole.switches.clear();

  auto rk4 = MakeIntegrator("rk4");
  HybridIlqr solver(*rk4);
  IlqrSolution a, b, c;
  solver.Solve(split, nullptr, &a);
  solver.Solve(with_identity, nullptr, &b);
  solver.Solve(whole, nullptr, &c);
  EXPECT_NEAR(a.cost(), c.cost(), 1e-10 * c.cost());
  EXPECT_NEAR(b.cost(), c.cost(), 1e-10 * c.cost());
  for (int k = 0; k < 50; ++k) {
    EXPECT_NEAR(a.trajectory.phases[1].u[k][0], c.trajectory.phases[0].u[50 + k][0], 1e-7);
  }
}

TEST(HybridIlqr, NonlinearJumpJacobianMatchesCentralDifferences) {
  const AutoDiffJump<testing::PendulumImpact, 2> jump(testing::PendulumImpact{});
  const Vector x = Eigen::Vector2d(0.7, -1.3);
  Vector y;
  Matrix Gamma;
  jump.Evaluate(x, &y, &Gamma);
  const Matrix numeric = testing::CentralDifferences(
      [&](const Vector& z) {
        Vector out;
        jump.Evaluate(z, &out, nullptr);
        return out;
      },
      x, 1e-6);
  EXPECT_TRUE(testing::MatricesClose(Gamma, numeric, 1e-8));
}

// At a bound-constrained optimum no small feasible change of the controls lowers J.
TEST(HybridIlqr, RespectsControlBoundsAtALocalOptimum) {
  HybridProblem problem = MakeLinearSwitchingProblem();
  for (Phase& p : problem.phases) {
    p.control_lower = Vector::Constant(1, -4.0);
    p.control_upper = Vector::Constant(1, 6.0);
  }
  auto euler = MakeIntegrator("euler");
  HybridIlqr solver(*euler);
  IlqrSolution solution;
  const IlqrSummary summary = solver.Solve(problem, nullptr, &solution);
  ASSERT_EQ(summary.termination, IlqrTermination::kConvergence) << summary.BriefReport();
  int saturated = 0;
  for (const auto& phase : solution.trajectory.phases) {
    for (const auto& u : phase.u) {
      EXPECT_GE(u[0], -4.0);
      EXPECT_LE(u[0], 6.0);
      saturated += (u[0] <= -4.0 + 1e-12 || u[0] >= 6.0 - 1e-12);
    }
  }
  EXPECT_GT(saturated, 0) << "the bounds should be active in this test";
  std::mt19937 random(7);
  std::normal_distribution<double> normal;
  TrajectoryEvaluator evaluator(*euler, 1);
  for (int trial = 0; trial < 20; ++trial) {
    Controls u = solution.trajectory.controls();
    for (int j = 0; j < 3; ++j)
      for (auto& v : u[j])
        v = ClampToBounds(problem.phases[j], v + 1e-3 * normal(random) * Vector::Ones(1));
    Trajectory t;
    std::string error;
    ASSERT_TRUE(evaluator.Rollout(problem, u, &t, &error));
    EXPECT_GE(t.cost.total(), solution.cost() - 1e-10 * solution.cost());
  }
}

TEST(HybridIlqr, CostIsSplitIntoItsParts) {
  auto euler = MakeIntegrator("euler");
  HybridIlqr solver(*euler);
  IlqrSolution solution;
  HybridProblem problem = MakeLinearSwitchingProblem();
  problem.phases[0].time_cost_weight = 2.0;
  solver.Solve(problem, nullptr, &solution);
  const CostBreakdown& c = solution.trajectory.cost;
  EXPECT_NEAR(c.time, 2.0, 1e-15);
  EXPECT_NEAR(c.running, c.phase_running[0] + c.phase_running[1] + c.phase_running[2], 1e-12);
  EXPECT_NEAR(c.via, c.switch_via[0] + c.switch_via[1], 1e-12);
  EXPECT_NEAR(c.total(), c.running + c.via + c.terminal + c.time, 1e-12);
  const auto& x1 = solution.trajectory.phases[0].x.back();
  EXPECT_NEAR(c.switch_via[0], 500.0 * (x1[0] - 2.0) * (x1[0] - 2.0), 1e-9);
}

TEST(HybridIlqr, LinearizationIsTheSameOnOneAndTwoThreads) {
  const HybridProblem problem = testing::PendulumSwingProblem();
  auto cvodes = MakeIntegrator("cvodes_bdf");
  TrajectoryEvaluator one(*cvodes, 1), two(*cvodes, 2);
  two.set_min_parallel_seconds(0.0);  // threads however small the problem (after the first call)
  Trajectory t;
  std::string error;
  ASSERT_TRUE(one.Rollout(problem, NominalControls(problem), &t, &error));
  Linearization a, b;
  ASSERT_TRUE(one.Linearize(problem, t, &a, &error));
  for (int call = 0; call < 3; ++call) {
    ASSERT_TRUE(two.Linearize(problem, t, &b, &error));
    for (int j = 0; j < 2; ++j) {
      for (int k = 0; k < problem.phases[j].steps; ++k) {
        EXPECT_EQ(a.steps[j][k].A, b.steps[j][k].A);
        EXPECT_EQ(a.steps[j][k].F_h, b.steps[j][k].F_h);
      }
    }
  }
}

// The definition: V max(D, 0) V' + lambda diag(max(diag, floor)), with floor 1e-12 of the
// largest diagonal entry (1 if none is positive).
Matrix ClippedMarquardt(const Matrix& Quu, double lambda) {
  const Eigen::SelfAdjointEigenSolver<Matrix> eigen(0.5 * (Quu + Quu.transpose()));
  Matrix H = eigen.eigenvectors() * eigen.eigenvalues().cwiseMax(0.0).asDiagonal() *
             eigen.eigenvectors().transpose();
  const double largest = H.diagonal().maxCoeff();
  const double floor = largest > 0.0 ? 1e-12 * largest : 1.0;
  if (lambda > 0) H.diagonal() += lambda * H.diagonal().cwiseMax(floor);
  return H;
}

TEST(HybridIlqr, RegularizedHessianClipsOnlyWhatIsNotPositiveDefinite) {
  Matrix pd(2, 2), indefinite(2, 2);
  pd << 2.0, 0.5, 0.5, 1.0;
  indefinite << 1.0, 2.0, 2.0, 1.0;  // eigenvalues 3 and -1
  for (double lambda : {0.0, 1e-3, 10.0}) {
    // Positive definite: Quu + lambda diag(Quu) exactly, the definition to rounding.
    Matrix expected = pd;
    expected.diagonal() += lambda * pd.diagonal();
    EXPECT_EQ(RegularizedHessian(pd, lambda), expected);
    EXPECT_TRUE(testing::MatricesClose(RegularizedHessian(pd, lambda), ClippedMarquardt(pd, lambda),
                                       1e-14));
    // Indefinite: the negative eigenvalue is clipped first (this changes H; plain Marquardt
    // would keep it).
    EXPECT_TRUE(testing::MatricesClose(RegularizedHessian(indefinite, lambda),
                                       ClippedMarquardt(indefinite, lambda), 1e-14));
    EXPECT_GT((RegularizedHessian(indefinite, lambda) - indefinite).norm(), 0.5);
  }
  // 1 x 1: a negative curvature becomes 0, then the floor 1 times lambda.
  EXPECT_EQ(RegularizedHessian(Matrix::Constant(1, 1, -2.0), 0.5)(0, 0), 0.5);
  EXPECT_EQ(RegularizedHessian(Matrix::Constant(1, 1, 3.0), 0.5)(0, 0), 4.5);
}

TEST(HybridIlqr, RejectsInvalidOptionsAndControls) {
  auto euler = MakeIntegrator("euler");
  auto with = [](auto change) {
    IlqrOptions o;
    change(o);
    return o;
  };
  const std::vector<IlqrOptions> bad = {
      with([](IlqrOptions& o) { o.max_iterations = 0; }),
      with([](IlqrOptions& o) { o.function_tolerance = -1; }),
      with([](IlqrOptions& o) { o.regularization_factor = 1.0; }),
      with([](IlqrOptions& o) { o.max_regularization = 1e-9; }),
      with([](IlqrOptions& o) { o.step_size_factor = 1.0; }),
      with([](IlqrOptions& o) { o.min_step_size = 0.0; }),
      with([](IlqrOptions& o) { o.acceptance_ratio = 0.0; }),
      with([](IlqrOptions& o) { o.num_threads = 0; }),
  };
  for (const auto& options : bad) EXPECT_THROW(HybridIlqr(*euler, options), std::invalid_argument);
  try {
    HybridIlqr(*euler, bad[0]);
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "iLQR options: max_iterations = 0: must be >= 1");
  }
  HybridIlqr solver(*euler);
  const HybridProblem problem = MakeLinearSwitchingProblem();
  Controls controls = NominalControls(problem);
  controls[1].pop_back();
  IlqrSolution solution;
  EXPECT_THROW(solver.Solve(problem, &controls, &solution), std::invalid_argument);
  controls = NominalControls(problem);
  controls[2][5][0] = std::nan("");
  EXPECT_THROW(solver.Solve(problem, &controls, &solution), std::invalid_argument);
}

TEST(HybridIlqr, ReportsProgressAndIterations) {
  auto euler = MakeIntegrator("euler");
  IlqrOptions options;
  int calls = 0;
  options.callback = [&calls](const IlqrIteration&) {
    ++calls;
    return CallbackReturn::kContinue;
  };
  HybridIlqr solver(*euler, options);
  IlqrSolution solution;
  const IlqrSummary summary = solver.Solve(testing::PendulumSwingProblem(), nullptr, &solution);
  EXPECT_EQ(calls, static_cast<int>(summary.iterations.size()));
  EXPECT_GT(summary.iterations.size(), 2u);
  EXPECT_LT(summary.final_cost, summary.initial_cost);
  for (size_t i = 1; i < summary.iterations.size(); ++i) {
    EXPECT_LE(summary.iterations[i].cost, summary.iterations[i - 1].cost + 1e-12);
  }
  EXPECT_NE(summary.BriefReport().find("CONVERGENCE"), std::string::npos);
}

// The callback's stop comes after the next backward pass: the last record is that of the
// iterate the callback saw, and the gains returned are those of the trajectory returned.
TEST(HybridIlqr, TheCallbackCanStopTheSolve) {
  auto euler = MakeIntegrator("euler");
  const HybridProblem problem = testing::PendulumSwingProblem();
  // The same solve ended by max_iterations = 3: its third iteration linearizes and runs the
  // backward pass at the second iterate, as the stopped solve's last one does.
  IlqrOptions limited;
  limited.max_iterations = 3;
  IlqrSolution reference;
  HybridIlqr(*euler, limited).Solve(problem, nullptr, &reference);
  for (const CallbackReturn stop :
       {CallbackReturn::kTerminateSuccessfully, CallbackReturn::kAbort}) {
    IlqrOptions options;
    int calls = 0;
    options.callback = [&calls, stop](const IlqrIteration& it) {
      ++calls;
      return it.iteration == 2 ? stop : CallbackReturn::kContinue;
    };
    IlqrSolution solution;
    const IlqrSummary summary = HybridIlqr(*euler, options).Solve(problem, nullptr, &solution);
    EXPECT_EQ(calls, 2);
    ASSERT_EQ(summary.iterations.size(), 3u);
    EXPECT_EQ(summary.iterations[2].step_size, 0.0);  // no forward pass after the stop
    EXPECT_EQ(summary.final_cost, summary.iterations[1].cost);
    EXPECT_EQ(summary.message,
              std::string("the iteration callback returned ") + ToString(stop) + " at iteration 2");
    const bool success = stop == CallbackReturn::kTerminateSuccessfully;
    EXPECT_EQ(summary.termination,
              success ? IlqrTermination::kUserSuccess : IlqrTermination::kUserAbort);
    EXPECT_EQ(summary.IsSolutionUsable(), success);
    EXPECT_EQ(solution.trajectory.cost.total(), reference.trajectory.cost.total());
    EXPECT_EQ(solution.gains, reference.gains);
    EXPECT_EQ(solution.feedforward, reference.feedforward);
  }
}

// ---- Stopping tests that scale alone cannot meet (issue 25). ----

// One phase of x1' = x2, x2' = k x1 + u (k > 0: open-loop unstable), cost x'Qx + r u^2 and a
// terminal x'Qf x, from x0 = (scale, 0): J grows like scale^2, |Qu| like scale.
HybridProblem UnstableLinearProblem(double scale, int steps = 100) {
  auto system = std::make_shared<HybridSystem>();
  system->AddMode("unstable", std::make_shared<LinearOscillator>(LinearOscillatorModel{-4.0}));
  HybridProblem problem;
  problem.system = system;
  problem.initial_state = Eigen::Vector2d(scale, 0.0);
  Phase phase;
  phase.running_cost = std::make_shared<QuadraticRunningCost>(
      Matrix::Identity(2, 2), Vector::Zero(2), Matrix::Constant(1, 1, 0.1), Vector::Zero(1));
  phase.steps = steps;
  phase.duration = 2.0;
  problem.phases.push_back(phase);
  problem.terminal_cost =
      std::make_shared<QuadraticPointCost>(10.0 * Matrix::Identity(2, 2), Vector::Zero(2));
  return problem;
}

// Its optimum on euler, in closed form: J* = x0' P_0 x0 from the discrete Riccati recursion of
// x+ = (I + h Ac) x + h b u with step cost h (x'Qx + r u^2).
double UnstableLinearOptimum(double scale, int steps = 100) {
  const double h = 2.0 / steps, r = 0.1;
  Matrix A(2, 2), Ac(2, 2);
  Ac << 0, 1, 4, 0;
  A = Matrix::Identity(2, 2) + h * Ac;
  const Vector B = h * Eigen::Vector2d(0, 1);
  Matrix P = 10.0 * Matrix::Identity(2, 2);
  for (int k = 0; k < steps; ++k) {
    const double s = h * r + B.dot(P * B);
    const Matrix BPA = B.transpose() * P * A;
    P = h * Matrix::Identity(2, 2) + A.transpose() * P * A - BPA.transpose() * BPA / s;
  }
  const Vector x0 = Eigen::Vector2d(scale, 0.0);
  return x0.dot(P * x0);
}

// The probe: at x0 = (1e10, 0) the first guess u = 0 has J ~ 1e23 and max |Qu| ~ 1e10, which
// passed the old test |Qu| <= 1e-10 (1 + |J|) at once. The Newton step reaches the optimum.
TEST(HybridIlqrStopping, AFarOffFirstGuessOfAnUnstableSystemIteratesToTheOptimum) {
  auto euler = MakeIntegrator("euler");
  HybridIlqr solver(*euler);
  IlqrSolution solution;
  const IlqrSummary summary = solver.Solve(UnstableLinearProblem(1e10), nullptr, &solution);
  const double optimum = UnstableLinearOptimum(1e10);
  EXPECT_GT(summary.initial_cost, 1e22);
  EXPECT_EQ(summary.termination, IlqrTermination::kConvergence) << summary.BriefReport();
  EXPECT_GE(summary.iterations.size(), 2u) << summary.BriefReport();
  EXPECT_NEAR(solution.cost(), optimum, 1e-9 * optimum) << summary.BriefReport();
  EXPECT_LT(summary.final_cost, 1e-2 * summary.initial_cost);
}

// Whatever the scale of the start, a CONVERGENCE is never reported while the model still
// expects to lower J by a sizeable fraction of 1 + |J|, and J is then the optimum.
TEST(HybridIlqrStopping, NoConvergenceWhileTheExpectedDecreaseIsALargeFractionOfJ) {
  for (const std::string name : {"euler", "rk4"}) {
    auto integrator = MakeIntegrator(name);
    HybridIlqr solver(*integrator);
    for (const double scale : {1.0, 1e3, 1e6, 1e10, 1e50}) {
      IlqrSolution solution;
      const IlqrSummary s = solver.Solve(UnstableLinearProblem(scale), nullptr, &solution);
      ASSERT_FALSE(s.iterations.empty());
      const IlqrIteration& last = s.iterations.back();
      if (s.termination == IlqrTermination::kConvergence) {
        EXPECT_LE(last.expected_reduction, 1e-6 * (1.0 + std::abs(last.cost)))
            << name << " at scale " << scale << ": " << s.BriefReport();
      }
      EXPECT_EQ(s.termination, IlqrTermination::kConvergence) << name << ": " << s.BriefReport();
      if (name == "euler") {
        const double optimum = UnstableLinearOptimum(scale);
        EXPECT_NEAR(solution.cost(), optimum, 1e-8 * optimum) << scale << ": " << s.BriefReport();
      }
    }
    for (const HybridProblem& problem :
         {MakeLinearSwitchingProblem(), testing::PendulumSwingProblem()}) {
      IlqrSolution solution;
      const IlqrSummary s = solver.Solve(problem, nullptr, &solution);
      ASSERT_EQ(s.termination, IlqrTermination::kConvergence) << name << ": " << s.BriefReport();
      EXPECT_LE(s.iterations.back().expected_reduction, 1e-6 * (1.0 + std::abs(s.final_cost)))
          << name << ": " << s.BriefReport();
    }
  }
}

}  // namespace
}  // namespace multiphase
