// Discrete state transitions at the switches, x(T_j+) = Delta(x(T_j-)) (the paper's (2)), with
// their Jacobians Gamma = dDelta/dx at x- (18). Second derivatives of Delta are not used: the
// backward pass through a jump is (23)-(24).
#ifndef MULTIPHASE_HYBRID_JUMPS_H_
#define MULTIPHASE_HYBRID_JUMPS_H_

#include "integrators/autodiff.h"
#include "integrators/dynamics.h"

namespace multiphase {

class JumpMap {
 public:
  virtual ~JumpMap() = default;
  virtual int input_size() const = 0;   // state size before the jump
  virtual int output_size() const = 0;  // state size after the jump
  // Writes Delta(x_minus); and Gamma when jacobian is not null. As for Dynamics::Evaluate:
  // x_minus a view, outputs preallocated by the caller (output_size, output_size x
  // input_size).
  virtual void Evaluate(const ConstVectorRef& x_minus, Vector* x_plus, Matrix* jacobian) const = 0;
};

// What a caller does before JumpMap::Evaluate (as SizeDynamicsOutput for a Dynamics): gives
// x_plus, and the Jacobian when it is not null, the jump's sizes; no-ops once they have them.
inline void SizeJumpOutput(const JumpMap& jump, Vector* x_plus, Matrix* jacobian) {
  if (x_plus->size() != jump.output_size()) x_plus->resize(jump.output_size());
  if (jacobian && (jacobian->rows() != jump.output_size() || jacobian->cols() != jump.input_size()))
    jacobian->resize(jump.output_size(), jump.input_size());
}

// x+ = Gamma x- + gamma.
class AffineJump : public JumpMap {
 public:
  // Throws std::invalid_argument if gamma's size differs from Gamma's rows or NaN/Inf appear.
  AffineJump(const Matrix& Gamma, const Vector& gamma);
  // The identity jump on n states.
  static AffineJump Identity(int n);
  int input_size() const override { return static_cast<int>(Gamma_.cols()); }
  int output_size() const override { return static_cast<int>(Gamma_.rows()); }
  const Matrix& Gamma() const { return Gamma_; }
  const Vector& gamma() const { return gamma_; }
  void Evaluate(const ConstVectorRef& x_minus, Vector* x_plus, Matrix* jacobian) const override;

 private:
  Matrix Gamma_;
  Vector gamma_;
};

// A nonlinear jump from a templated functor
//   template <typename T> void operator()(const T* x_minus, T* x_plus) const;
// with its exact Jacobian by automatic differentiation.
template <class Map, int kInputs, int kOutputs = kInputs>
class AutoDiffJump : public JumpMap {
 public:
  explicit AutoDiffJump(Map map) : map_(std::move(map)) {}
  int input_size() const override { return kInputs; }
  int output_size() const override { return kOutputs; }
  const Map& map() const { return map_; }
  void Evaluate(const ConstVectorRef& x_minus, Vector* x_plus, Matrix* jacobian) const override {
    x_plus->resize(kOutputs);
    if (jacobian == nullptr) {
      map_(x_minus.data(), x_plus->data());
    } else {
      EvaluateWithJacobian<kInputs, kOutputs>(map_, x_minus.data(), x_plus->data(), jacobian);
    }
  }

 private:
  Map map_;
};

}  // namespace multiphase

#endif  // MULTIPHASE_HYBRID_JUMPS_H_
