// How J*(tau) curves: its Hessian by central differences of the exact gradient, and the
// eigenvalues of that Hessian on the feasible directions with what their signs say. Shared by
// the Newton endgame of the time optimization (lbfgs_newton.cc) and AnalyzeCurvature
// (temporal_optimizer.h), which is defined in curvature.cc.
#ifndef MULTIPHASE_TEMPORAL_CURVATURE_H_
#define MULTIPHASE_TEMPORAL_CURVATURE_H_

#include <functional>
#include <string>

#include "core/types.h"
#include "temporal/temporal_optimizer.h"

namespace multiphase {
namespace internal {

// The Hessian of J*(tau) by central differences of the exact gradient, each gradient from an
// inner solve warm-started at `at`. Its asymmetry estimates its error (the exact Hessian is
// symmetric). Returns false if an inner solve failed.
struct GradientHessian {
  Matrix hessian;      // symmetrized
  double error = 0.0;  // max |H - H'| of the raw differences
};
bool HessianByGradientDifferences(
    const TemporalSolution& at, double relative_step,
    const std::function<bool(const Vector&, TemporalSolution*)>& evaluate, GradientHessian* out,
    std::string* failed_at);

// An orthonormal basis of the feasible directions: all of R^n for a free final time, the
// plane sum(dtau) = 0 for a fixed one.
Matrix FeasibleBasis(int n, FinalTime final_time);

// The Hessian's eigenvalues on the feasible directions and what their signs say, given the
// Hessian's error: an eigenvalue within the error of zero is not known to be either sign.
struct CurvatureShape {
  Vector eigenvalues;   // ascending
  Matrix eigenvectors;  // in the feasible basis
  double threshold = 0.0;
  int shape = 0;  // 0 positive definite, 1 has a flat direction, 2 indefinite
};
CurvatureShape ShapeOf(const Matrix& reduced_hessian, double error);

}  // namespace internal
}  // namespace multiphase

#endif  // MULTIPHASE_TEMPORAL_CURVATURE_H_
