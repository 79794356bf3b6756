// The brachiation model (docs/models.md Sec. 2): exact derivatives of the dynamics, costs and jump;
// energy bookkeeping of the passive and damped swings; the MACCEPA torque and stiffness; the
// grasp's change of coordinates; the assembled four-swing problem and its input checks.
#include "models/brachiation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <string>

#include "integrators/integrator_factory.h"
#include "tests/test_support.h"

namespace multiphase {
namespace {

using testing::CentralDifferences;
using testing::MatricesClose;

Vector State(std::initializer_list<double> values) {
  Vector x(static_cast<Eigen::Index>(values.size()));
  int i = 0;
  for (double v : values) x[i++] = v;
  return x;
}

// Non-trivial states: swinging, elbow bent both ways, servos off their commands.
std::vector<Vector> TestStates() {
  return {State({0.8, -0.6, 0.5, 1.0, 0.3, 0.7, -0.4, 0.2}),
          State({-1.9, 2.1, -2.0, 3.0, -1.2, 0.1, 1.5, -0.8}),
          State({2.7, 0.4, 4.0, -6.0, 0.9, 1.4, 0.0, 2.0})};
}

double Energy(const BrachiationParameters& p, int mode, const Vector& x) {
  return BrachiationEnergy(p.links(mode), p.maccepa, p.gravity, x.data());
}

TEST(BrachiationParameters, ModeTwoIsModeOneSwapped) {
  // docs/models.md: the mode-2 numbers are mode 1 seen from the other end, with the 8.2712e-4
  // reflected motor inertia moved from the elbow link to the holding link's partner.
  const BrachiationParameters p;
  const double motor = 8.2712e-4;
  EXPECT_EQ(p.mode2.m1, p.mode1.m2);
  EXPECT_EQ(p.mode2.m2, p.mode1.m1);
  EXPECT_NEAR(p.mode2.lc1, p.mode1.l2 - p.mode1.lc2, 1e-7);
  EXPECT_NEAR(p.mode2.lc2, p.mode1.l1 - p.mode1.lc1, 1e-12);
  EXPECT_NEAR(p.mode2.I1, p.mode1.I2 - motor, 1e-12);
  EXPECT_NEAR(p.mode2.I2, p.mode1.I1 + motor, 1e-12);
  EXPECT_DOUBLE_EQ(p.maccepa.l0, p.maccepa.C - p.maccepa.B);
  EXPECT_NO_THROW(p.Validate());
  EXPECT_NO_THROW(BrachiationTaskParameters().Validate());
}

// Each phase's end against its bar, with the links of its mode: hanging straight down, the
// gripper is l1 + l2 below the handhold; swung up horizontally (q1 = pi/2), it is at x = l1 + l2.
TEST(BrachiationBarErrors, MeasuresEachPhaseEndAgainstItsBarWithItsModesLinks) {
  const BrachiationParameters p;
  BrachiationTaskParameters task;
  task.bar_distances = {0.4, 0.5};
  Trajectory trajectory;
  trajectory.phases.resize(2);
  trajectory.phases[0].x = {Vector::Zero(8)};  // hanging (mode 1)
  Vector up = Vector::Zero(8);
  up[0] = M_PI / 2;
  trajectory.phases[1].x = {Vector::Zero(8), up};  // horizontal (mode 2)
  const std::vector<double> e = BrachiationBarErrors(p, task, trajectory);
  ASSERT_EQ(e.size(), 2u);
  EXPECT_NEAR(e[0], std::hypot(0.4, p.mode1.l1 + p.mode1.l2), 1e-15);
  EXPECT_NEAR(e[1], std::abs(p.mode2.l1 + p.mode2.l2 - 0.5), 1e-15);
  task.bar_distances.pop_back();
  try {
    BrachiationBarErrors(p, task, trajectory);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find("2 phases, the task 1 bars"), std::string::npos)
        << error.what();
  }
}

TEST(BrachiationDynamics, HangingAtRestIsAnEquilibrium) {
  for (int mode : {1, 2}) {
    const auto dynamics = MakeBrachiationDynamics(BrachiationParameters(), mode);
    Vector f;
    dynamics->Evaluate(Vector::Zero(8), Vector::Zero(2), &f, nullptr, nullptr);
    EXPECT_TRUE(MatricesClose(f, Vector::Zero(8), 1e-15)) << "mode " << mode;
  }
}

TEST(BrachiationDynamics, JacobiansMatchCentralDifferences) {
  const BrachiationParameters parameters;
  const Vector u = State({0.4, 0.9});
  for (int mode : {1, 2}) {
    const auto dynamics = MakeBrachiationDynamics(parameters, mode);
    for (const Vector& x : TestStates()) {
      Vector f;
      Matrix fx, fu;
      dynamics->Evaluate(x, u, &f, &fx, &fu);
      Vector plain;
      dynamics->Evaluate(x, u, &plain, nullptr, nullptr);
      EXPECT_TRUE(MatricesClose(f, plain, 1e-15));
      const auto f_of_x = [&](const Vector& z) {
        Vector out;
        dynamics->Evaluate(z, u, &out, nullptr, nullptr);
        return out;
      };
      const auto f_of_u = [&](const Vector& z) {
        Vector out;
        dynamics->Evaluate(x, z, &out, nullptr, nullptr);
        return out;
      };
      EXPECT_TRUE(MatricesClose(fx, CentralDifferences(f_of_x, x, 1e-6), 1e-7))
          << "mode " << mode << " x = " << x.transpose();
      EXPECT_TRUE(MatricesClose(fu, CentralDifferences(f_of_u, u, 1e-6), 1e-7)) << "mode " << mode;
    }
  }
}

TEST(BrachiationDynamics, MassMatrixMatchesKineticEnergyOfTheLinks) {
  // An independent route: 0.5 sum (m v_c^2 + I w^2) from the centres of mass' velocities.
  const BrachiationParameters parameters;
  for (int mode : {1, 2}) {
    const BrachiationLinkParameters& p = parameters.links(mode);
    for (const Vector& x : TestStates()) {
      const double q1 = x[0], q12 = x[0] + x[1], w1 = x[2], w12 = x[2] + x[3];
      const Eigen::Vector2d v1 = p.lc1 * w1 * Eigen::Vector2d(std::cos(q1), std::sin(q1));
      const Eigen::Vector2d v2 = p.l1 * w1 * Eigen::Vector2d(std::cos(q1), std::sin(q1)) +
                                 p.lc2 * w12 * Eigen::Vector2d(std::cos(q12), std::sin(q12));
      const double kinetic = 0.5 * (p.m1 * v1.squaredNorm() + p.I1 * w1 * w1 +
                                    p.m2 * v2.squaredNorm() + p.I2 * w12 * w12);
      Vector rest = x;
      rest.segment(2, 2).setZero();
      EXPECT_NEAR(Energy(parameters, mode, x) - Energy(parameters, mode, rest), kinetic,
                  1e-14 * (1 + kinetic));
    }
  }
}

// qd' D qd = sum_i D_i qd_i^2 as a weighted residual cost, for the integrator's quadrature.
struct DampingResidual {
  template <typename T>
  void operator()(const T* x, const T*, T* r) const {
    r[0] = x[2];
    r[1] = x[3];
  }
};

// Integrates `seconds` in steps of 0.01 s with tight CVODES BDF, recording the energy after
// each step; `dissipated` (if not null) accumulates the integral of qd' D qd.
std::vector<double> EnergyHistory(const BrachiationParameters& parameters, int mode, Vector x,
                                  const Vector& u, double seconds, double* dissipated) {
  IntegratorOptions options;
  options.rtol = 1e-11;
  options.atol = 1e-13;
  options.max_internal_steps = 100000;
  const auto integrator = MakeIntegrator("cvodes_bdf", options);
  const auto dynamics = MakeBrachiationDynamics(parameters, mode);
  const WeightedResidualCost<DampingResidual, 8, 2, 2> power(DampingResidual{}, parameters.damping);
  const double h = 0.01;
  std::vector<double> energy = {Energy(parameters, mode, x)};
  if (dissipated) *dissipated = 0.0;
  StepResult result;
  for (int k = 0; k < static_cast<int>(std::lround(seconds / h)); ++k) {
    EXPECT_TRUE(integrator->Step(*dynamics, &power, x, u, h, StepOutput::kValue, &result))
        << result.message;
    x = result.x_next;
    if (dissipated) *dissipated += result.cost;
    energy.push_back(Energy(parameters, mode, x));
  }
  return energy;
}

// Energy above the hanging rest posture, the scale for relative drifts.
double EnergyScale(const BrachiationParameters& parameters, int mode, const Vector& x) {
  return Energy(parameters, mode, x) - Energy(parameters, mode, Vector::Zero(8));
}

TEST(BrachiationDynamics, PassiveSwingConservesEnergy) {
  BrachiationParameters parameters;
  parameters.damping.setZero();
  parameters.maccepa.kappa = 0.0;  // no spring torque: the servos are decoupled
  for (int mode : {1, 2}) {
    const Vector x0 = TestStates()[0];
    const std::vector<double> energy =
        EnergyHistory(parameters, mode, x0, State({0.5, 1.0}), 2.0, nullptr);
    const double scale = EnergyScale(parameters, mode, x0);
    ASSERT_GT(scale, 0.1);
    double drift = 0.0;
    for (double e : energy) drift = std::max(drift, std::abs(e - energy.front()));
    EXPECT_LT(drift / scale, 1e-6) << "mode " << mode;
  }
}

TEST(BrachiationDynamics, SwingWithSpringAndServosAtRestConservesEnergy) {
  // With qm = u and qm_d = 0 the servos stay put, so the spring is a conservative potential
  // 0.5 kappa (l - l0)^2 in q2: this checks the sign of tau against F.
  BrachiationParameters parameters;
  parameters.damping.setZero();
  Vector x0 = TestStates()[0];
  x0.tail(2).setZero();
  const Vector u = x0.segment(4, 2);
  for (int mode : {1, 2}) {
    const std::vector<double> energy = EnergyHistory(parameters, mode, x0, u, 2.0, nullptr);
    double drift = 0.0;
    for (double e : energy) drift = std::max(drift, std::abs(e - energy.front()));
    EXPECT_LT(drift / EnergyScale(parameters, mode, x0), 1e-6) << "mode " << mode;
  }
}

TEST(BrachiationDynamics, DampedSwingLosesWhatTheDampersDissipate) {
  const BrachiationParameters parameters;  // D = diag(0.01, 0.01)
  Vector x0 = TestStates()[0];
  x0.tail(2).setZero();
  const Vector u = x0.segment(4, 2);
  for (int mode : {1, 2}) {
    double dissipated = 0.0;
    const std::vector<double> energy = EnergyHistory(parameters, mode, x0, u, 2.0, &dissipated);
    const double scale = EnergyScale(parameters, mode, x0);
    for (size_t k = 1; k < energy.size(); ++k) {
      EXPECT_LE(energy[k], energy[k - 1] + 1e-12 * scale) << "mode " << mode << " sample " << k;
    }
    EXPECT_GT(energy.front() - energy.back(), 1e-3 * scale);
    // dE/dt = -qd' D qd exactly.
    EXPECT_NEAR(energy.front() - energy.back(), dissipated, 1e-7 * scale) << "mode " << mode;
  }
}

TEST(Maccepa, TorqueVanishesAtTheLeverAngleWhereStiffnessIsPositive) {
  const MaccepaParameters p;
  for (double qm1 : {-1.2, 0.0, 0.5}) {
    for (double qm2 : {0.05, 0.4, 1.0, M_PI / 2}) {
      EXPECT_NEAR(MaccepaTorque(p, qm1, qm1, qm2), 0.0, 1e-15);
      const double K = MaccepaStiffness(p, qm1, qm1, qm2);
      EXPECT_GT(K, 0.0) << "qm2 = " << qm2;
      // At a = 0: K = B C kappa r_d qm2 / (C - B).
      EXPECT_NEAR(K, p.B * p.C * p.kappa * p.r_d * qm2 / (p.C - p.B), 1e-13);
    }
  }
  EXPECT_NEAR(MaccepaTension(p, 0.3, 0.3, 0.0), 0.0, 1e-12);  // slack at rest (rounding in gamma)
  // The torque pulls q2 toward qm1.
  EXPECT_GT(MaccepaTorque(p, 0.0, 0.3, 0.5), 0.0);
  EXPECT_LT(MaccepaTorque(p, 0.6, 0.3, 0.5), 0.0);
}

TEST(Maccepa, StiffnessAndTorqueAreDerivativesByCentralDifferences) {
  const MaccepaParameters p;
  for (double q2 : {-1.0, 0.2, 1.3}) {
    for (double qm1 : {-0.7, 0.1, 1.1}) {
      for (double qm2 : {0.0, 0.6, 1.5}) {
        const Vector z = State({q2});
        const auto tau = [&](const Vector& v) { return State({MaccepaTorque(p, v[0], qm1, qm2)}); };
        const auto spring = [&](const Vector& v) {
          return State({MaccepaSpringEnergy(p, v[0], qm1, qm2)});
        };
        const Matrix K = Matrix::Constant(1, 1, MaccepaStiffness(p, q2, qm1, qm2));
        EXPECT_TRUE(MatricesClose(K, -CentralDifferences(tau, z, 1e-6), 1e-8))
            << q2 << " " << qm1 << " " << qm2;
        EXPECT_TRUE(MatricesClose(State({MaccepaTorque(p, q2, qm1, qm2)}),
                                  -CentralDifferences(spring, z, 1e-6), 1e-8));
      }
    }
  }
}

TEST(BrachiationCosts, GradientsMatchCentralDifferences) {
  const BrachiationParameters parameters;
  const BrachiationTaskParameters task;
  const auto via = MakeGripperTargetCost(parameters.mode1, 0.45, task.via_weights);
  const auto effort = MakeBrachiationEffortCost(parameters, task);
  const Vector u = State({-0.3, 0.8});
  for (const Vector& x : TestStates()) {
    double value;
    Vector gradient;
    Matrix hessian;
    via->Evaluate(x, &value, &gradient, &hessian);
    const auto via_value = [&](const Vector& z) {
      double v;
      via->Evaluate(z, &v, nullptr, nullptr);
      return State({v});
    };
    EXPECT_TRUE(MatricesClose(gradient.transpose(), CentralDifferences(via_value, x, 1e-6), 1e-7));
    double l;
    Vector lx, lu;
    effort->Evaluate(x, u, &l, &lx, &lu, nullptr, nullptr, nullptr);
    const auto l_of_x = [&](const Vector& z) {
      double v;
      effort->Evaluate(z, u, &v, nullptr, nullptr, nullptr, nullptr, nullptr);
      return State({v});
    };
    const auto l_of_u = [&](const Vector& z) {
      double v;
      effort->Evaluate(x, z, &v, nullptr, nullptr, nullptr, nullptr, nullptr);
      return State({v});
    };
    EXPECT_TRUE(MatricesClose(lx.transpose(), CentralDifferences(l_of_x, x, 1e-6), 1e-7));
    EXPECT_TRUE(MatricesClose(lu.transpose(), CentralDifferences(l_of_u, u, 1e-6), 1e-7));
    const double F = MaccepaTension(parameters.maccepa, x[1], x[4], x[5]);
    EXPECT_NEAR(l, 1e-4 * u.squaredNorm() + 0.01 * F * F, 1e-14);
  }
  // Hanging at rest: r = (0, -0.5), so 700 (0.45^2 + 0.5^2).
  double value;
  via->Evaluate(Vector::Zero(8), &value, nullptr, nullptr);
  EXPECT_NEAR(value, 700.0 * (0.45 * 0.45 + 0.25), 1e-11);
}

TEST(BrachiationJump, JacobianIsGammaAndOffsetIsMinusPi) {
  const auto jump = MakeBrachiationGraspJump();
  const Vector x = TestStates()[1];
  Vector x_plus;
  Matrix jacobian;
  jump->Evaluate(x, &x_plus, &jacobian);
  EXPECT_TRUE(MatricesClose(jacobian, BrachiationJumpMatrix(), 0.0));
  const auto map = [&](const Vector& z) {
    Vector out;
    jump->Evaluate(z, &out, nullptr);
    return out;
  };
  EXPECT_TRUE(MatricesClose(jacobian, CentralDifferences(map, x, 1e-6), 1e-9));
  const Vector expected = State({x[0] + x[1] - M_PI, -x[1], 0.0, 0.0, -x[4], x[5], -x[6], x[7]});
  EXPECT_TRUE(MatricesClose(x_plus, expected, 1e-15));
}

// q with the gripper at (d, 0): the elbow-up (sign = +1) or elbow-down (-1) branch.
Eigen::Vector2d GraspPosture(const BrachiationLinkParameters& p, double d, double sign) {
  const double c2 = (d * d - p.l1 * p.l1 - p.l2 * p.l2) / (2.0 * p.l1 * p.l2);
  const double q2 = sign * std::acos(c2);
  // The gripper's direction from the downward vertical is pi/2.
  const double q1 = M_PI / 2 - std::atan2(p.l2 * std::sin(q2), p.l1 + p.l2 * std::cos(q2));
  return Eigen::Vector2d(q1, q2);
}

TEST(BrachiationJump, MapsTheGraspPostureToCoordinatesAboutTheNewHandhold) {
  // Unequal links, so that the check sees which length goes where.
  BrachiationParameters parameters;
  parameters.mode1.l1 = 0.3;
  parameters.mode1.l2 = 0.2;
  parameters.mode2.l1 = 0.2;
  parameters.mode2.l2 = 0.3;
  const auto jump = MakeBrachiationGraspJump();
  const double d = 0.42;
  for (int mode : {1, 2}) {
    const BrachiationLinkParameters& before = parameters.links(mode);
    const BrachiationLinkParameters& after = parameters.links(3 - mode);
    for (double sign : {1.0, -1.0}) {
      const Eigen::Vector2d q = GraspPosture(before, d, sign);
      const Vector x = State({q[0], q[1], 1.1, -2.3, 0.4, 0.9, -0.5, 0.3});
      Eigen::Vector2d r;
      GripperPosition(before, x.data(), r.data());
      ASSERT_TRUE(MatricesClose(r, Eigen::Vector2d(d, 0.0), 1e-14));
      Vector x_plus;
      jump->Evaluate(x, &x_plus, nullptr);
      // The free end of the new link 2 is the old handhold, at (-d, 0) from the new one.
      GripperPosition(after, x_plus.data(), r.data());
      EXPECT_TRUE(MatricesClose(r, Eigen::Vector2d(-d, 0.0), 1e-14)) << "mode " << mode;
      // The elbow stays where it was.
      const Eigen::Vector2d elbow_before(before.l1 * std::sin(x[0]), -before.l1 * std::cos(x[0]));
      const Eigen::Vector2d elbow_after(after.l1 * std::sin(x_plus[0]),
                                        -after.l1 * std::cos(x_plus[0]));
      EXPECT_TRUE(MatricesClose(elbow_after, elbow_before - Eigen::Vector2d(d, 0.0), 1e-14));
      EXPECT_EQ(x_plus[2], 0.0);
      EXPECT_EQ(x_plus[3], 0.0);
      EXPECT_EQ(x_plus[4], -x[4]);
      EXPECT_EQ(x_plus[5], x[5]);
      EXPECT_EQ(x_plus[6], -x[6]);
      EXPECT_EQ(x_plus[7], x[7]);
      // The MACCEPA angle a = qm1 - q2 flips with the elbow: same spring length, opposite torque.
      EXPECT_NEAR(MaccepaTension(parameters.maccepa, x_plus[1], x_plus[4], x_plus[5]),
                  MaccepaTension(parameters.maccepa, x[1], x[4], x[5]), 1e-12);
      EXPECT_NEAR(MaccepaTorque(parameters.maccepa, x_plus[1], x_plus[4], x_plus[5]),
                  -MaccepaTorque(parameters.maccepa, x[1], x[4], x[5]), 1e-12);
    }
  }
}

TEST(BrachiationProblem, FourSwingsWithThePapersSwitchTimes) {
  const HybridProblem problem = MakeBrachiationProblem();
  EXPECT_NO_THROW(problem.Validate());
  ASSERT_EQ(problem.phase_count(), 4);
  ASSERT_EQ(problem.switches.size(), 3u);
  EXPECT_TRUE(MatricesClose(problem.switch_times(), State({2.0, 2.6, 3.1, 3.75}), 1e-14));
  const int steps[] = {2000, 600, 500, 650};
  const int modes[] = {1, 2, 1, 2};
  const BrachiationParameters parameters;
  for (int j = 0; j < 4; ++j) {
    const Phase& phase = problem.phases[j];
    EXPECT_EQ(phase.steps, steps[j]);
    EXPECT_NEAR(phase.step_length(), 1e-3, 1e-15);
    const auto* dynamics = dynamic_cast<const BrachiationDynamics*>(&problem.dynamics(j));
    ASSERT_NE(dynamics, nullptr);
    EXPECT_EQ(dynamics->model().mode(), modes[j]);
    EXPECT_EQ(phase.time_cost_weight, j == 0 ? 1.0 : 0.0);
    EXPECT_TRUE(MatricesClose(phase.control_lower, State({-M_PI / 2, 0.0}), 0.0));
    EXPECT_TRUE(MatricesClose(phase.control_upper, State({M_PI / 2, M_PI / 2}), 0.0));
    EXPECT_TRUE(
        MatricesClose(ClampToBounds(phase, phase.nominal_control), phase.nominal_control, 0.0));
    ASSERT_NE(phase.running_cost, nullptr);
  }
  EXPECT_EQ(problem.phases[0].name, "swing-up");
  EXPECT_TRUE(MatricesClose(problem.initial_state, Vector::Zero(8), 0.0));
  // Via costs at the switches, in the pre-grasp mode, toward d1..d3; terminal toward d4.
  const double d[] = {0.45, 0.40, 0.42, 0.44};
  for (int j = 0; j < 4; ++j) {
    const PointCost* cost =
        j < 3 ? problem.switches[j].via_cost.get() : problem.terminal_cost.get();
    const auto* target = dynamic_cast<const GripperTargetCost*>(cost);
    ASSERT_NE(target, nullptr);
    EXPECT_EQ(target->residual().distance, d[j]);
    EXPECT_EQ(target->residual().links.lc1, parameters.links(modes[j]).lc1);
    if (j < 3) {
      EXPECT_NE(problem.jump(j), nullptr);
    }
  }
}

TEST(BrachiationProblem, StepsFollowTheNominalStep) {
  BrachiationTaskParameters task;
  task.step = 0.01;
  task.durations = {2.0, 0.6, 0.5, 0.001};  // the last rounds to 0 steps: at least 1
  const HybridProblem problem = MakeBrachiationProblem({}, task);
  EXPECT_EQ(problem.phases[0].steps, 200);
  EXPECT_EQ(problem.phases[1].steps, 60);
  EXPECT_EQ(problem.phases[3].steps, 1);
}

void ExpectThrowNaming(const std::function<void()>& make, const std::string& name) {
  try {
    make();
    ADD_FAILURE() << "expected std::invalid_argument naming " << name;
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(name), std::string::npos)
        << "message: " << e.what() << "\nexpected to contain: " << name;
  }
}

TEST(BrachiationProblem, InvalidParametersThrowNamingTheParameter) {
  const auto with = [](const std::function<void(BrachiationParameters*)>& change) {
    return [change] {
      BrachiationParameters p;
      change(&p);
      MakeBrachiationProblem(p, {});
    };
  };
  ExpectThrowNaming(with([](BrachiationParameters* p) { p->mode1.m1 = -0.1; }),
                    "BrachiationParameters.mode1.m1 = -0.1");
  ExpectThrowNaming(with([](BrachiationParameters* p) { p->mode2.l2 = 0.0; }),
                    "BrachiationParameters.mode2.l2 = 0");
  ExpectThrowNaming(with([](BrachiationParameters* p) { p->mode1.I2 = NAN; }),
                    "BrachiationParameters.mode1.I2");
  ExpectThrowNaming(with([](BrachiationParameters* p) { p->damping[1] = -1.0; }),
                    "BrachiationParameters.damping[1]");
  ExpectThrowNaming(with([](BrachiationParameters* p) { p->servo_bandwidth[0] = 0.0; }),
                    "BrachiationParameters.servo_bandwidth[0]");
  ExpectThrowNaming(with([](BrachiationParameters* p) { p->maccepa.C = 0.02; }),
                    "BrachiationParameters.maccepa.C = 0.02: must be > B = 0.03");
  ExpectThrowNaming(with([](BrachiationParameters* p) { p->maccepa.l0 = 0.1; }),
                    "BrachiationParameters.maccepa.l0 = 0.1");
  ExpectThrowNaming(with([](BrachiationParameters* p) { p->command_lower[1] = 2.0; }),
                    "BrachiationParameters.command_lower[1] = 2");

  const auto with_task = [](const std::function<void(BrachiationTaskParameters*)>& change) {
    return [change] {
      BrachiationTaskParameters t;
      change(&t);
      MakeBrachiationProblem({}, t);
    };
  };
  ExpectThrowNaming(with_task([](BrachiationTaskParameters* t) { t->durations[1] = -0.6; }),
                    "BrachiationTaskParameters.durations[1] = -0.6");
  ExpectThrowNaming(with_task([](BrachiationTaskParameters* t) { t->durations.pop_back(); }),
                    "BrachiationTaskParameters.durations has size 3: expected 4");
  ExpectThrowNaming(with_task([](BrachiationTaskParameters* t) { t->step = 0.0; }),
                    "BrachiationTaskParameters.step = 0");
  ExpectThrowNaming(with_task([](BrachiationTaskParameters* t) { t->R2 = -1.0; }),
                    "BrachiationTaskParameters.R2");
  ExpectThrowNaming(with_task([](BrachiationTaskParameters* t) { t->via_weights[2] = -1.0; }),
                    "BrachiationTaskParameters.via_weights[2]");
  ExpectThrowNaming(with_task([](BrachiationTaskParameters* t) { t->bar_distances.clear(); }),
                    "BrachiationTaskParameters.bar_distances is empty");
  ExpectThrowNaming(
      with_task([](BrachiationTaskParameters* t) { t->initial_state = Vector::Zero(4); }),
      "BrachiationTaskParameters.initial_state has size 4: expected 8");
  ExpectThrowNaming([] { MakeBrachiationDynamics({}, 3); }, "brachiation mode = 3");
}

// The time optimization's inner iLQR is the settings' `ilqr` as changed after construction (a
// study's command line changes it), and only L-BFGS gets the duration bounds (the paper's
// descent takes none).
TEST(BrachiationSolverSettings, TimeOptimizationTakesTheIlqrAndBoundsOnlyLbfgs) {
  BrachiationSolverSettings settings;
  settings.ilqr.max_iterations = 7;
  settings.ilqr.function_tolerance = 1e-5;
  const TemporalOptions descent = settings.TimeOptimization(4);
  EXPECT_EQ(descent.method, TemporalMethod::kGradientDescent);
  EXPECT_EQ(descent.inner.max_iterations, 7);
  EXPECT_EQ(descent.inner.function_tolerance, 1e-5);
  EXPECT_EQ(descent.inner.min_regularization, settings.ilqr.min_regularization);
  EXPECT_EQ(descent.lower_durations.size(), 0);
  std::string error;
  EXPECT_TRUE(descent.IsValid(&error)) << error;
  settings.temporal.method = TemporalMethod::kLbfgs;
  settings.min_duration = 0.3;
  const TemporalOptions lbfgs = settings.TimeOptimization(3);
  EXPECT_EQ(lbfgs.inner.max_iterations, 7);
  ASSERT_EQ(lbfgs.lower_durations.size(), 3);
  EXPECT_EQ(lbfgs.lower_durations.minCoeff(), 0.3);
  EXPECT_EQ(lbfgs.lower_durations.maxCoeff(), 0.3);
  EXPECT_TRUE(lbfgs.IsValid(&error)) << error;
}

}  // namespace
}  // namespace multiphase
