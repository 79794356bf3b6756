#include "hybrid/lq_reference.h"

#include <cmath>
#include <random>
#include <stdexcept>
#include <string>
#include <unsupported/Eigen/MatrixFunctions>

#include "integrators/validation.h"

namespace multiphase {
namespace {

// A quadratic 0.5 z' H z + g' z + c0 in z = (x, u) (or in x alone).
struct Quadratic {
  Matrix H;
  Vector g;
  double c0 = 0.0;
  double operator()(const Vector& z) const { return 0.5 * z.dot(H * z) + g.dot(z) + c0; }
};

// One step x' = A x + B u + c with the step cost q(x, u).
struct StepMap {
  Matrix A, B;
  Vector c;
  Quadratic cost;
};

// The point where each part is checked against its model read off at the origin (seeded, so
// that a failure is reproducible).
Vector ProbePoint(int size, unsigned seed) {
  std::mt19937 random(seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  Vector z(size);
  for (int i = 0; i < size; ++i) z[i] = unit(random);
  return z;
}

void CheckModel(const std::string& what, double actual, double model) {
  if (!(std::abs(actual - model) <= 1e-9 * (1.0 + std::abs(actual)))) {
    throw std::invalid_argument(what + ": not LQ (at a probe point its value " +
                                FormatNumber(actual) + " differs from its affine/quadratic model " +
                                FormatNumber(model) + " read off at the origin)");
  }
}

Quadratic ReadRunningCost(const RunningCost& cost, int n, int m, const std::string& what) {
  double l = 0.0;
  Vector lx(n), lu(m);
  Matrix lxx(n, n), lux(m, n), luu(m, m);
  cost.Evaluate(Vector::Zero(n), Vector::Zero(m), &l, &lx, &lu, &lxx, &lux, &luu);
  Quadratic q;
  q.H.resize(n + m, n + m);
  q.H << lxx, lux.transpose(), lux, luu;
  q.g.resize(n + m);
  q.g << lx, lu;
  q.c0 = l;
  const Vector z = ProbePoint(n + m, 1);
  double l1 = 0.0;
  cost.Evaluate(z.head(n), z.tail(m), &l1, nullptr, nullptr, nullptr, nullptr, nullptr);
  CheckModel(what, l1, q(z));
  return q;
}

Quadratic ReadPointCost(const PointCost* cost, int n, const std::string& what) {
  Quadratic q;
  q.H.setZero(n, n);
  q.g.setZero(n);
  if (cost == nullptr) return q;
  cost->Evaluate(Vector::Zero(n), &q.c0, &q.g, &q.H);
  const Vector x = ProbePoint(n, 2);
  double value = 0.0;
  cost->Evaluate(x, &value, nullptr, nullptr);
  CheckModel(what, value, q(x));
  return q;
}

// f = A x + B u + c, checked at a probe point.
void ReadDynamics(const Dynamics& dynamics, const std::string& what, Matrix* A, Matrix* B,
                  Vector* c) {
  const int n = dynamics.state_size(), m = dynamics.control_size();
  SizeDynamicsOutput(n, m, c, A, B);
  dynamics.Evaluate(Vector::Zero(n), Vector::Zero(m), c, A, B);
  const Vector z = ProbePoint(n + m, 3);
  Vector f(n);
  dynamics.Evaluate(z.head(n), z.tail(m), &f, nullptr, nullptr);
  const Vector model = *A * z.head(n) + *B * z.tail(m) + *c;
  for (int i = 0; i < n; ++i) CheckModel(what + " (f[" + std::to_string(i) + "])", f[i], model[i]);
}

// The exact zero-order-hold step of length h: z = (x, u, 1) follows z' = F z with
// F = [A B c; 0 0 0], so the step is exp(F h); the cost integral of 0.5 z' W z over the step is
// 0.5 z0' (E22' E12) z0 with [E11 E12; 0 E22] = exp([-F' W; 0 F] h) (Van Loan 1978, Sec. 1).
StepMap ExactStep(const Dynamics& dynamics, const RunningCost* cost, double h,
                  const std::string& what) {
  const int n = dynamics.state_size(), m = dynamics.control_size(), p = n + m + 1;
  Matrix A, B;
  Vector c;
  ReadDynamics(dynamics, what + " dynamics", &A, &B, &c);
  Matrix F = Matrix::Zero(p, p);
  F.topLeftCorner(n, n) = A;
  F.block(0, n, n, m) = B;
  F.block(0, n + m, n, 1) = c;
  Matrix W = Matrix::Zero(p, p);  // l = 0.5 z' W z
  if (cost != nullptr) {
    const Quadratic l = ReadRunningCost(*cost, n, m, what + " running cost");
    W.topLeftCorner(n + m, n + m) = l.H;
    W.block(0, n + m, n + m, 1) = l.g;
    W.block(n + m, 0, 1, n + m) = l.g.transpose();
    W(n + m, n + m) = 2.0 * l.c0;
  }
  // Van Loan's block holds exp(+F' h) beside exp(F h): for a stiff F (alpha h = 1000) their
  // product cancels e^{+1000} against e^{-1000}. So the block exponential is taken over
  // h / 2^s with |F| h / 2^s <= 1/2, and the step is doubled s times exactly:
  // Phi(2t) = Phi(t)^2, Wd(2t) = Wd(t) + Phi(t)' Wd(t) Phi(t).
  int doublings = 0;
  const double norm = F.cwiseAbs().rowwise().sum().maxCoeff() * h;
  while (std::ldexp(norm, -doublings) > 0.5) ++doublings;
  const double tau = std::ldexp(h, -doublings);
  Matrix M = Matrix::Zero(2 * p, 2 * p);
  M.topLeftCorner(p, p) = -F.transpose();
  M.topRightCorner(p, p) = W;
  M.bottomRightCorner(p, p) = F;
  const Matrix E = (M * tau).exp();
  Matrix Phi = E.bottomRightCorner(p, p);
  Matrix Wd = Phi.transpose() * E.topRightCorner(p, p);
  for (int i = 0; i < doublings; ++i) {
    Wd += Phi.transpose() * Wd * Phi;
    Phi = Phi * Phi;
  }
  Wd = 0.5 * (Wd + Wd.transpose());
  StepMap step;
  step.A = Phi.topLeftCorner(n, n);
  step.B = Phi.block(0, n, n, m);
  step.c = Phi.block(0, n + m, n, 1);
  step.cost.H = Wd.topLeftCorner(n + m, n + m);
  step.cost.g = Wd.block(0, n + m, n + m, 1);
  step.cost.c0 = 0.5 * Wd(n + m, n + m);
  return step;
}

// The integrator's own step, read off at the origin and checked at a probe point.
StepMap IntegratorStep(Integrator* integrator, const Dynamics& dynamics, const RunningCost* cost,
                       double h, const std::string& what) {
  const int n = dynamics.state_size(), m = dynamics.control_size();
  StepResult r;
  if (!integrator->Step(dynamics, cost, Vector::Zero(n), Vector::Zero(m), h,
                        StepOutput::kDerivatives, &r)) {
    throw std::invalid_argument(what + ": the step failed: " + r.message);
  }
  StepMap step;
  step.A = r.A;
  step.B = r.B;
  step.c = r.x_next;
  step.cost.H.resize(n + m, n + m);
  step.cost.H << r.cost_xx, r.cost_ux.transpose(), r.cost_ux, r.cost_uu;
  step.cost.g.resize(n + m);
  step.cost.g << r.cost_x, r.cost_u;
  step.cost.c0 = r.cost;
  const Vector z = ProbePoint(n + m, 4);
  StepResult probe;
  if (!integrator->Step(dynamics, cost, z.head(n), z.tail(m), h, StepOutput::kValue, &probe)) {
    throw std::invalid_argument(what + ": the step failed: " + probe.message);
  }
  const Vector model = step.A * z.head(n) + step.B * z.tail(m) + step.c;
  for (int i = 0; i < n; ++i) {
    CheckModel(what + " step (x_next[" + std::to_string(i) + "])", probe.x_next[i], model[i]);
  }
  CheckModel(what + " step cost", probe.cost, step.cost(z));
  return step;
}

// V(x) = 0.5 x' P x + p' x + r.
struct CostToGo {
  Matrix P;
  Vector p;
  double r = 0.0;
};

}  // namespace

LqReference SolveLqExactly(const HybridProblem& problem, Integrator* integrator) {
  problem.Validate();
  const int phases = problem.phase_count();
  std::vector<StepMap> maps(phases);
  double time_cost = 0.0;
  for (int j = 0; j < phases; ++j) {
    const Phase& phase = problem.phases[j];
    const std::string what = "phase " + std::to_string(j);
    if (phase.control_lower.size() || phase.control_upper.size()) {
      if ((phase.control_lower.array().isFinite().any()) ||
          (phase.control_upper.array().isFinite().any())) {
        throw std::invalid_argument(what + ": control bounds are not supported (an LQ problem)");
      }
    }
    const double h = phase.step_length();
    maps[j] = integrator ? IntegratorStep(integrator, problem.dynamics(j), phase.running_cost.get(),
                                          h, what)
                         : ExactStep(problem.dynamics(j), phase.running_cost.get(), h, what);
    time_cost += phase.time_cost_weight * phase.duration;
  }

  // Backward: the cost-to-go at every step of every phase (for the gains of the forward pass).
  const int n_final = problem.dynamics(phases - 1).state_size();
  const Quadratic terminal = ReadPointCost(problem.terminal_cost.get(), n_final, "terminal cost");
  CostToGo V{terminal.H, terminal.g, terminal.c0};
  std::vector<std::vector<Matrix>> K(phases);
  std::vector<std::vector<Vector>> k(phases);
  for (int j = phases - 1; j >= 0; --j) {
    const StepMap& s = maps[j];
    const int n = static_cast<int>(s.A.rows()), m = static_cast<int>(s.B.cols());
    const int steps = problem.phases[j].steps;
    K[j].resize(steps);
    k[j].resize(steps);
    const Matrix Hxx = s.cost.H.topLeftCorner(n, n), Hux = s.cost.H.bottomLeftCorner(m, n),
                 Huu = s.cost.H.bottomRightCorner(m, m);
    const Vector gx = s.cost.g.head(n), gu = s.cost.g.tail(m);
    for (int i = steps - 1; i >= 0; --i) {
      const Vector Pc_p = V.P * s.c + V.p;
      const Matrix Qxx = Hxx + s.A.transpose() * V.P * s.A;
      const Matrix Quu = Huu + s.B.transpose() * V.P * s.B;
      const Matrix Qux = Hux + s.B.transpose() * V.P * s.A;
      const Vector qx = gx + s.A.transpose() * Pc_p, qu = gu + s.B.transpose() * Pc_p;
      const double q0 = s.cost.c0 + 0.5 * s.c.dot(V.P * s.c) + V.p.dot(s.c) + V.r;
      const Eigen::LLT<Matrix> factor(0.5 * (Quu + Quu.transpose()));
      if (factor.info() != Eigen::Success) {
        throw std::invalid_argument("phase " + std::to_string(j) + " step " + std::to_string(i) +
                                    ": Quu is not positive definite (the LQ problem has no "
                                    "unique optimum)");
      }
      K[j][i] = -factor.solve(Qux);
      k[j][i] = -factor.solve(qu);
      V.P = Qxx + Qux.transpose() * K[j][i];
      V.P = 0.5 * (V.P + V.P.transpose());
      V.p = qx + Qux.transpose() * k[j][i];
      V.r = q0 + 0.5 * qu.dot(k[j][i]);
    }
    if (j > 0) {  // V-(x) = V+(G x + g) + psi(x) through switch j - 1
      const int n_minus = problem.dynamics(j - 1).state_size();
      const std::string what = "switch " + std::to_string(j - 1);
      Matrix G = Matrix::Identity(n, n_minus);
      Vector g = Vector::Zero(n);
      if (const JumpMap* jump = problem.jump(j - 1)) {
        SizeJumpOutput(*jump, &g, &G);
        jump->Evaluate(Vector::Zero(n_minus), &g, &G);
        const Vector x = ProbePoint(n_minus, 5);
        Vector y(n);
        jump->Evaluate(x, &y, nullptr);
        const Vector model = G * x + g;
        for (int i = 0; i < n; ++i) CheckModel(what + " jump", y[i], model[i]);
      }
      const Quadratic via =
          ReadPointCost(problem.switches[j - 1].via_cost.get(), n_minus, what + " via cost");
      const Vector Pg_p = V.P * g + V.p;
      CostToGo minus;
      minus.P = G.transpose() * V.P * G + via.H;
      minus.p = G.transpose() * Pg_p + via.g;
      minus.r = V.r + 0.5 * g.dot(V.P * g) + V.p.dot(g) + via.c0;
      V = minus;
    }
  }

  // Forward: the optimal controls, and J* = V_0(x_0) plus the time costs.
  LqReference reference;
  const Vector& x0 = problem.initial_state;
  reference.cost = 0.5 * x0.dot(V.P * x0) + V.p.dot(x0) + V.r + time_cost;
  reference.controls.resize(phases);
  Vector x = x0;
  for (int j = 0; j < phases; ++j) {
    const StepMap& s = maps[j];
    for (int i = 0; i < problem.phases[j].steps; ++i) {
      const Vector u = K[j][i] * x + k[j][i];
      reference.controls[j].push_back(u);
      x = s.A * x + s.B * u + s.c;
    }
    if (j + 1 < phases) {
      if (const JumpMap* jump = problem.jump(j)) {
        Vector y;
        SizeJumpOutput(*jump, &y, nullptr);
        jump->Evaluate(x, &y, nullptr);
        x = y;
      }
    }
  }
  return reference;
}

}  // namespace multiphase
