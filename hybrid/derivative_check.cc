#include "hybrid/derivative_check.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <stdexcept>

#include "core/validation.h"

namespace multiphase {
namespace {

double DifferenceStep(double z) {
  return std::cbrt(std::numeric_limits<double>::epsilon()) * std::max(1.0, std::abs(z));
}

// d value / dz at z, one column per input, by central differences. `value` writes its
// `rows` outputs for an input.
Matrix CentralDifferences(const Vector& z, Eigen::Index rows,
                          const std::function<void(const Vector&, Vector*)>& value) {
  Matrix d(rows, z.size());
  Vector moved = z, plus(rows), minus(rows);
  for (Eigen::Index i = 0; i < z.size(); ++i) {
    const double h = DifferenceStep(z[i]);
    moved[i] = z[i] + h;
    const double up = moved[i];
    value(moved, &plus);
    moved[i] = z[i] - h;
    const double down = moved[i];
    value(moved, &minus);
    moved[i] = z[i];
    d.col(i) = (plus - minus) / (up - down);  // the step as represented, not as intended
  }
  return d;
}

// The first entry of `given` that disagrees with `numeric`, if any. A gradient is a 1 x n
// `given`; its mismatch has row -1.
std::optional<DerivativeMismatch> Compare(const Matrix& given, const Matrix& numeric,
                                          double tolerance, const std::string& where,
                                          const std::string& part, bool gradient) {
  for (Eigen::Index r = 0; r < given.rows(); ++r) {
    for (Eigen::Index c = 0; c < given.cols(); ++c) {
      const double a = given(r, c), d = numeric(r, c);
      const double scale = std::max({1.0, std::abs(a), std::abs(d)});
      if (std::abs(a - d) <= tolerance * scale) continue;  // false for NaN: a mismatch
      DerivativeMismatch m;
      m.where = where;
      m.part = part;
      m.row = gradient ? -1 : static_cast<int>(r);
      m.column = static_cast<int>(c);
      m.given = a;
      m.central_difference = d;
      m.tolerance = tolerance;
      return m;
    }
  }
  return std::nullopt;
}

std::string PhaseName(const HybridProblem& problem, int phase) {
  const std::string& name = problem.phases[phase].name;
  return "phase " + std::to_string(phase) + (name.empty() ? "" : " ('" + name + "')");
}

std::optional<DerivativeMismatch> CheckDynamics(const Dynamics& dynamics, const Vector& x,
                                                const Vector& u, double tolerance,
                                                const std::string& where) {
  const Eigen::Index n = x.size(), m = u.size();
  Vector f;
  Matrix fx, fu;
  SizeDynamicsOutput(n, m, &f, &fx, &fu);
  dynamics.Evaluate(x, u, &f, &fx, &fu);
  CheckDynamicsOutput(dynamics, &f, &fx, &fu);
  const auto f_of = [&](const Vector& xi, const Vector& ui, Vector* out) {
    SizeDynamicsOutput(n, m, out, nullptr, nullptr);
    dynamics.Evaluate(xi, ui, out, nullptr, nullptr);
    CheckDynamicsOutput(dynamics, out, nullptr, nullptr);
  };
  const Matrix dx =
      CentralDifferences(x, n, [&](const Vector& xi, Vector* out) { f_of(xi, u, out); });
  if (auto bad = Compare(fx, dx, tolerance, where, "dynamics fx", false)) return bad;
  const Matrix du =
      CentralDifferences(u, n, [&](const Vector& ui, Vector* out) { f_of(x, ui, out); });
  return Compare(fu, du, tolerance, where, "dynamics fu", false);
}

std::optional<DerivativeMismatch> CheckRunningCost(const RunningCost& cost, const Vector& x,
                                                   const Vector& u, double tolerance,
                                                   const std::string& where) {
  const Eigen::Index n = x.size(), m = u.size();
  double l = 0.0;
  Vector lx, lu;
  SizeRunningCostOutput(n, m, &lx, &lu, nullptr, nullptr, nullptr);
  cost.Evaluate(x, u, &l, &lx, &lu, nullptr, nullptr, nullptr);
  CheckRunningCostOutput(cost, &lx, &lu, nullptr, nullptr, nullptr);
  const auto l_of = [&](const Vector& xi, const Vector& ui, Vector* out) {
    double value = 0.0;
    cost.Evaluate(xi, ui, &value, nullptr, nullptr, nullptr, nullptr, nullptr);
    (*out)[0] = value;
  };
  const Matrix dx =
      CentralDifferences(x, 1, [&](const Vector& xi, Vector* out) { l_of(xi, u, out); });
  if (auto bad = Compare(lx.transpose(), dx, tolerance, where, "running cost lx", true)) return bad;
  const Matrix du =
      CentralDifferences(u, 1, [&](const Vector& ui, Vector* out) { l_of(x, ui, out); });
  return Compare(lu.transpose(), du, tolerance, where, "running cost lu", true);
}

std::optional<DerivativeMismatch> CheckPointCost(const PointCost& cost, const Vector& x,
                                                 double tolerance, const std::string& where,
                                                 const std::string& part) {
  double value = 0.0;
  Vector gradient(x.size());
  cost.Evaluate(x, &value, &gradient, nullptr);
  CheckSize(where + ": " + part, gradient.size(), x.size());
  const Matrix d = CentralDifferences(x, 1, [&](const Vector& xi, Vector* out) {
    double v = 0.0;
    cost.Evaluate(xi, &v, nullptr, nullptr);
    (*out)[0] = v;
  });
  return Compare(gradient.transpose(), d, tolerance, where, part, true);
}

std::optional<DerivativeMismatch> CheckJump(const JumpMap& jump, const Vector& x_minus,
                                            double tolerance, const std::string& where) {
  Vector x_plus;
  Matrix jacobian;
  SizeJumpOutput(jump, &x_plus, &jacobian);
  jump.Evaluate(x_minus, &x_plus, &jacobian);
  CheckSize(where + ": jump Jacobian", jacobian, jump.output_size(), jump.input_size());
  const Matrix d =
      CentralDifferences(x_minus, jump.output_size(), [&](const Vector& xi, Vector* out) {
        SizeJumpOutput(jump, out, nullptr);
        jump.Evaluate(xi, out, nullptr);
        CheckSize(where + ": jump value", out->size(), jump.output_size());
      });
  return Compare(jacobian, d, tolerance, where, "jump Jacobian", false);
}

}  // namespace

std::string DerivativeMismatch::Message() const {
  const std::string entry = row < 0
                                ? "[" + std::to_string(column) + "]"
                                : "(" + std::to_string(row) + ", " + std::to_string(column) + ")";
  return where + ": " + part + entry + " = " + FormatNumber(given) + ", central difference " +
         FormatNumber(central_difference) + " (|difference| " +
         FormatNumber(std::abs(given - central_difference)) + " > tolerance " +
         FormatNumber(tolerance) + " max(1, |values|))";
}

std::optional<DerivativeMismatch> CheckDerivatives(const HybridProblem& problem,
                                                   const Trajectory& trajectory, double tolerance) {
  if (!(tolerance > 0)) {
    throw std::invalid_argument("CheckDerivatives: tolerance = " + FormatNumber(tolerance) +
                                ": must be > 0");
  }
  CheckSize("CheckDerivatives: trajectory phases",
            static_cast<Eigen::Index>(trajectory.phases.size()), problem.phase_count());
  for (int j = 0; j < problem.phase_count(); ++j) {
    const PhaseTrajectory& phase = trajectory.phases[j];
    const RunningCost* cost = problem.phases[j].running_cost.get();
    for (size_t k = 0; k < phase.u.size(); ++k) {
      const std::string where = PhaseName(problem, j) + ", step " + std::to_string(k);
      if (auto bad = CheckDynamics(problem.dynamics(j), phase.x[k], phase.u[k], tolerance, where))
        return bad;
      if (cost) {
        if (auto bad = CheckRunningCost(*cost, phase.x[k], phase.u[k], tolerance, where))
          return bad;
      }
    }
    if (j + 1 == problem.phase_count()) break;
    const std::string where = "switch " + std::to_string(j) + " (transition '" +
                              problem.transition(j).name + "', at the end of " +
                              PhaseName(problem, j) + ")";
    if (const PointCost* via = problem.switches[j].via_cost.get()) {
      if (auto bad = CheckPointCost(*via, phase.x.back(), tolerance, where, "via cost gradient"))
        return bad;
    }
    if (const JumpMap* jump = problem.jump(j)) {
      if (auto bad = CheckJump(*jump, phase.x.back(), tolerance, where)) return bad;
    }
  }
  if (problem.terminal_cost) {
    return CheckPointCost(*problem.terminal_cost, trajectory.final_state(), tolerance,
                          "the final state", "terminal cost gradient");
  }
  return std::nullopt;
}

}  // namespace multiphase
