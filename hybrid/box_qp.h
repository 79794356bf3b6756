// The box-constrained quadratic program of each backward-pass step (Tassa, Mansard & Todorov,
// "Control-limited differential dynamic programming", ICRA 2014): minimize
// 0.5 x' H x + g' x subject to lower <= x <= upper, by projected Newton iterations (Bertsekas
// 1982). Its free set and the factor of H on it give the feedback gains: the rows of clamped
// controls are zero.
#ifndef MULTIPHASE_HYBRID_BOX_QP_H_
#define MULTIPHASE_HYBRID_BOX_QP_H_

#include "integrators/dynamics.h"

namespace multiphase {

// Which components of a box-constrained problem are free (not held at a bound).
using FreeSet = Eigen::Array<bool, Eigen::Dynamic, 1>;

// The free-set algebra, shared by the box QP's iterations, the iLQR's gains and the periodic
// gains: a symmetric H restricted to the free components and factored, and solves on them.
// The restriction is embedded: H with the rows and columns of the clamped components replaced
// by those of the identity, so that the factor keeps the size n whatever the free set, and a
// right-hand side with zero clamped rows gives zero in those rows and H_ff^-1 b_f in the free
// ones. (The exact zeros leave the free rows' arithmetic that of the compact H_ff.) No heap
// allocation once the buffers have their sizes.
class FreeSetFactor {
 public:
  // Factors H (n x n, symmetric; its lower triangle is read) on `free` (n entries). Returns
  // false unless H is positive definite there; with nothing free there is nothing to factor.
  bool Compute(const Matrix& H, const FreeSet& free);
  // x = H_ff^-1 b_f in the free rows and 0 in the clamped ones, for each column of b (n rows;
  // its clamped rows are not read). After a successful Compute.
  void Solve(const Matrix& b, Matrix* x);
  void Solve(const Vector& b, Vector* x);
  // v with its clamped components zeroed.
  void Mask(const Vector& v, Vector* out) const;

  const FreeSet& free() const { return free_; }

 private:
  FreeSet free_;
  bool any_free_ = false;
  Matrix restricted_, masked_;
  Vector masked_vector_;
  Eigen::LLT<Matrix> factor_;
};

struct BoxQpResult {
  Vector x;
  FreeSet free;  // components not held at a bound
  // H factored on the free set at the solution (for the gains: their rows of clamped
  // components are zero).
  FreeSetFactor free_factor;
  int iterations = 0;

  // Scratch: a result object reused for problems of one size makes SolveBoxQp allocation-free.
  Vector grad, direction, x_try, rhs, Hx;
};

// H symmetric (n x n), positive definite on the free subspace; lower/upper may hold +-inf;
// x0 a warm start (clamped). Returns false if H is not positive definite on the free set.
bool SolveBoxQp(const Matrix& H, const Vector& g, const Vector& lower, const Vector& upper,
                const Vector& x0, BoxQpResult* result);

}  // namespace multiphase

#endif  // MULTIPHASE_HYBRID_BOX_QP_H_
