// The box-constrained quadratic program of each backward-pass step (Tassa, Mansard & Todorov,
// "Control-limited differential dynamic programming", ICRA 2014): minimize
// 0.5 x' H x + g' x subject to lower <= x <= upper, by projected Newton iterations (Bertsekas
// 1982). Its free set and the factor of H on it give the feedback gains: the rows of clamped
// controls are zero.
#ifndef MULTIPHASE_HYBRID_BOX_QP_H_
#define MULTIPHASE_HYBRID_BOX_QP_H_

#include "integrators/dynamics.h"

namespace multiphase {

struct BoxQpResult {
  Vector x;
  Eigen::Array<bool, Eigen::Dynamic, 1> free;  // components not held at a bound
  // Cholesky factor of H restricted to the free set, embedded: H with the rows and columns of
  // the clamped components replaced by those of the identity, so that the factor keeps the
  // size n whatever the free set (and solving it with a right-hand side whose clamped rows are
  // zero gives zero in those rows and H_ff^-1 b_f in the free ones).
  Eigen::LLT<Matrix> free_factor;
  int iterations = 0;

  // Scratch: a result object reused for problems of one size makes SolveBoxQp allocation-free.
  Vector grad, direction, x_try, rhs, Hx;
  Matrix free_hessian;
  Eigen::Array<bool, Eigen::Dynamic, 1> previous_free;
};

// H symmetric (n x n), positive definite on the free subspace; lower/upper may hold +-inf;
// x0 a warm start (clamped). Returns false if H is not positive definite on the free set.
bool SolveBoxQp(const Matrix& H, const Vector& g, const Vector& lower, const Vector& upper,
                const Vector& x0, BoxQpResult* result);

// Zeroes the rows of b (n x k) that belong to clamped components.
void ZeroClampedRows(const Eigen::Array<bool, Eigen::Dynamic, 1>& free, Matrix* b);

}  // namespace multiphase

#endif  // MULTIPHASE_HYBRID_BOX_QP_H_
