// Costs, jumps and guards written in Python: the adapters from Python callables to
// RunningCost, PointCost, JumpMap and Guard, on the pattern of PythonDynamics (python_dynamics.h):
// optional derivatives, central differences otherwise, results checked and named, Python's
// exceptions kept with their message.
#ifndef MULTIPHASE_PYTHON_PYTHON_PARTS_H_
#define MULTIPHASE_PYTHON_PYTHON_PARTS_H_

#include <pybind11/pybind11.h>

#include "hybrid/guard.h"
#include "hybrid/jumps.h"
#include "hybrid/point_costs.h"
#include "integrators/dynamics.h"
#include "python/python_dynamics.h"

namespace multiphase {
namespace python {

namespace py = pybind11;

// l(x, u) -> float; gradient(x, u) -> (lx, lu) or None (central differences of l);
// hessian(x, u) -> (lxx, lux, luu) or None (central differences of the gradient, symmetrized).
// A Gauss-Newton hessian is allowed (design.md: Hessians may be approximate, gradients not).
class PythonRunningCost final : public RunningCost, public PythonCallables {
 public:
  // Throws std::invalid_argument unless n >= 1, m >= 0, l is callable and gradient and
  // hessian are None or callable.
  PythonRunningCost(py::object l, int n, int m, py::object gradient, py::object hessian);
  ~PythonRunningCost() override { DropCallables({&l_, &gradient_, &hessian_}); }
  int state_size() const override { return n_; }
  int control_size() const override { return m_; }
  bool has_gradient() const { return !gradient_.is_none(); }
  bool has_hessian() const { return !hessian_.is_none(); }
  const py::object& l() const { return l_; }
  const py::object& gradient() const { return gradient_; }
  const py::object& hessian() const { return hessian_; }
  void Evaluate(const ConstVectorRef& x, const ConstVectorRef& u, double* l, Vector* lx, Vector* lu,
                Matrix* lxx, Matrix* lux, Matrix* luu) const override;

 private:
  double CallL(const Vector& z) const;  // z = (x, u)
  Vector Gradient(const Vector& z) const;

  py::object l_, gradient_, hessian_;
  int n_, m_;
};

// phi(x) -> float; gradient(x) -> n floats or None (central differences of phi); hessian(x) ->
// (n, n) or None (central differences of the gradient, symmetrized). For via and terminal
// costs.
class PythonPointCost final : public PointCost, public PythonCallables {
 public:
  PythonPointCost(py::object phi, int n, py::object gradient, py::object hessian);
  ~PythonPointCost() override { DropCallables({&phi_, &gradient_, &hessian_}); }
  int state_size() const override { return n_; }
  bool has_gradient() const { return !gradient_.is_none(); }
  bool has_hessian() const { return !hessian_.is_none(); }
  const py::object& phi() const { return phi_; }
  const py::object& gradient() const { return gradient_; }
  const py::object& hessian() const { return hessian_; }
  void Evaluate(const ConstVectorRef& x, double* value, Vector* gradient,
                Matrix* hessian) const override;

 private:
  double CallPhi(const Vector& x) const;
  Vector Gradient(const Vector& x) const;

  py::object phi_, gradient_, hessian_;
  int n_;
};

// x+ = delta(x-) -> n_out floats; jacobian(x-) -> (n_out, n) or None (central differences).
class PythonJump final : public JumpMap, public PythonCallables {
 public:
  PythonJump(py::object delta, int n, py::object jacobian, int n_out);
  ~PythonJump() override { DropCallables({&delta_, &jacobian_}); }
  int input_size() const override { return n_; }
  int output_size() const override { return n_out_; }
  bool has_jacobian() const { return !jacobian_.is_none(); }
  const py::object& delta() const { return delta_; }
  const py::object& jacobian() const { return jacobian_; }
  void Evaluate(const ConstVectorRef& x_minus, Vector* x_plus, Matrix* jacobian) const override;

 private:
  Vector CallDelta(const Vector& x) const;

  py::object delta_, jacobian_;
  int n_, n_out_;
};

// A guard from Python callables: g(x) -> float, gradient(x) -> n floats (None: central
// differences of g).
class PythonGuard final : public Guard, public PythonCallables {
 public:
  PythonGuard(py::object g, int n, py::object gradient);
  ~PythonGuard() override { DropCallables({&g_, &gradient_}); }
  int state_size() const override { return n_; }
  bool has_gradient() const { return !gradient_.is_none(); }
  double Evaluate(const ConstVectorRef& x, Vector* gradient) const override;
  const py::object& g() const { return g_; }
  const py::object& gradient() const { return gradient_; }

 private:
  double CallG(const Vector& x) const;

  py::object g_, gradient_;
  int n_;
};

// Binds PythonRunningCost, PythonPointCost and PythonJump (after their bases), and PythonGuard
// (after Guard).
void BindPythonCosts(py::module_& m);
void BindPythonGuard(py::module_& m);

}  // namespace python
}  // namespace multiphase

#endif  // MULTIPHASE_PYTHON_PYTHON_PARTS_H_
