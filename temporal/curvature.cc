#include "temporal/curvature.h"

#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "integrators/validation.h"

namespace multiphase {
namespace internal {

bool HessianByGradientDifferences(
    const TemporalSolution& at, double relative_step,
    const std::function<bool(const Vector&, TemporalSolution*)>& evaluate, GradientHessian* out,
    std::string* failed_at) {
  const Vector tau = at.problem.durations();
  const int n = static_cast<int>(tau.size());
  Matrix raw(n, n);
  for (int j = 0; j < n; ++j) {
    const double delta = relative_step * tau[j];
    Vector gradients[2];
    for (int side = 0; side < 2; ++side) {
      Vector shifted = tau;
      shifted[j] += side == 0 ? delta : -delta;
      TemporalSolution probe;
      if (!evaluate(shifted, &probe)) {
        *failed_at = FormatVector(shifted);
        return false;
      }
      gradients[side] = probe.gradient.duration;
    }
    raw.col(j) = (gradients[0] - gradients[1]) / (2.0 * delta);
  }
  out->hessian = 0.5 * (raw + raw.transpose());
  out->error = (raw - raw.transpose()).cwiseAbs().maxCoeff();
  return true;
}

Matrix FeasibleBasis(int n, FinalTime final_time) {
  if (final_time == FinalTime::kFree || n == 1) return Matrix::Identity(n, n);
  const Eigen::HouseholderQR<Matrix> qr(Matrix::Ones(n, 1));
  const Matrix Q = qr.householderQ() * Matrix::Identity(n, n);
  return Q.rightCols(n - 1);
}

CurvatureShape ShapeOf(const Matrix& reduced_hessian, double error) {
  Eigen::SelfAdjointEigenSolver<Matrix> eigen(reduced_hessian);
  CurvatureShape c;
  c.eigenvalues = eigen.eigenvalues();
  c.eigenvectors = eigen.eigenvectors();
  const double largest = c.eigenvalues.cwiseAbs().maxCoeff();
  c.threshold = std::max(error, 1e-10 * largest);
  const double smallest = c.eigenvalues.minCoeff();
  c.shape = smallest > c.threshold ? 0 : (smallest < -c.threshold ? 2 : 1);
  return c;
}

}  // namespace internal

using internal::CurvatureShape;
using internal::FeasibleBasis;
using internal::GradientHessian;
using internal::HessianByGradientDifferences;
using internal::ShapeOf;

CurvatureReport AnalyzeCurvature(TemporalOptimizer& optimizer, const TemporalSolution& at,
                                 double relative_step, double stationary_tolerance) {
  const Vector tau = at.problem.durations();
  const int n = static_cast<int>(tau.size());
  CheckSize("curvature analysis: gradient at the point", at.gradient.duration.size(), n);
  const TemporalOptions& options = optimizer.options();
  const Controls warm = at.solution.trajectory.controls();
  GradientHessian H;
  std::string failed_at;
  const auto evaluate = [&](const Vector& shifted, TemporalSolution* probe) {
    IlqrSummary inner;
    return optimizer.Evaluate(at.problem, shifted, &warm, probe, &inner);
  };
  if (!HessianByGradientDifferences(at, relative_step, evaluate, &H, &failed_at)) {
    throw std::runtime_error("curvature analysis: inner solve failed at " + failed_at);
  }
  CurvatureReport report;
  report.hessian = H.hessian;
  report.hessian_error = H.error;
  const Matrix Z = FeasibleBasis(n, options.final_time);
  const CurvatureShape c = ShapeOf(Z.transpose() * H.hessian * Z, H.error);
  report.eigenvalues = c.eigenvalues;
  report.eigenvectors = Z * c.eigenvectors;
  const double J = at.solution.cost();
  report.gradient_norm = ProjectedGradient(options.final_time, options.lower_durations,
                                           options.upper_durations, tau, at.gradient.duration)
                             .cwiseAbs()
                             .maxCoeff();
  // A Newton step's predicted decrease against how well J* is known (see NewtonIteration).
  const Vector g_reduced = c.eigenvectors.transpose() * (Z.transpose() * at.gradient.duration);
  const Vector modified = c.eigenvalues.cwiseAbs().cwiseMax(std::max(c.threshold, 1e-300));
  report.newton_decrease = 0.5 * g_reduced.dot(g_reduced.cwiseQuotient(modified));
  report.stationary =
      report.gradient_norm <= stationary_tolerance * (1.0 + std::abs(J)) ||
      (c.shape == 0 && report.newton_decrease <= optimizer.CostAccuracy() * (1.0 + std::abs(J)));
  if (report.stationary) {
    const char* names[] = {"strict local minimum", "flat stretch", "saddle point"};
    report.classification = names[c.shape];
  } else {
    const char* names[] = {"positive definite", "has a flat direction", "indefinite"};
    report.classification =
        std::string("not stationary (descent continues); Hessian ") + names[c.shape];
  }
  return report;
}

}  // namespace multiphase
