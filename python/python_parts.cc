#include "python/python_parts.h"

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>

#include <functional>
#include <stdexcept>
#include <string>
#include <utility>

#include "python/binding_support.h"

namespace multiphase {
namespace python {
namespace {

[[noreturn]] void WrongResult(const char* adapter, const std::string& what, const py::handle& value,
                              const std::string& expected) {
  throw std::invalid_argument(std::string(adapter) + ": " + what + " returned " + ShapeOf(value) +
                              ": expected " + expected);
}

// What a callable returned, checked against what the interface needs (named in the message:
// the adapter, the call, the shape found and the one expected).
double ReadScalar(const char* adapter, const std::string& what, const py::handle& value) {
  const Array a = Array::ensure(value);
  if (!a || a.size() != 1 || a.ndim() > 1) WrongResult(adapter, what, value, "a float");
  return a.data()[0];
}

Vector ReadVector(const char* adapter, const std::string& what, const py::handle& value,
                  Eigen::Index size) {
  const Array a = Array::ensure(value);
  if (!a || a.ndim() != 1 || a.shape(0) != size) {
    WrongResult(adapter, what, value, "a 1-D array of " + std::to_string(size) + " floats");
  }
  return Eigen::Map<const Vector>(a.data(), size);
}

Matrix ReadMatrix(const char* adapter, const std::string& what, const py::handle& value,
                  Eigen::Index rows, Eigen::Index cols) {
  using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  const Array a = Array::ensure(value);
  if (!a || a.ndim() != 2 || a.shape(0) != rows || a.shape(1) != cols) {
    WrongResult(adapter, what, value,
                "shape (" + std::to_string(rows) + ", " + std::to_string(cols) + ")");
  }
  return Eigen::Map<const RowMajor>(a.data(), rows, cols);
}

py::tuple ReadTuple(const char* adapter, const std::string& what, const py::object& value,
                    size_t count, const char* expected) {
  if (!py::isinstance<py::tuple>(value) || py::len(value) != count) {
    throw std::invalid_argument(std::string(adapter) + ": " + what + " must return a tuple " +
                                expected);
  }
  return value;
}

// Central differences on each entry of z (CentralDifferenceStep), divided by the step actually
// taken: the gradient of a scalar function, and the Jacobian of a vector one.
Vector GradientByDifferences(const std::function<double(const Vector&)>& g, const Vector& z) {
  Vector out(z.size()), zp = z;
  for (Eigen::Index i = 0; i < z.size(); ++i) {
    const double h = CentralDifferenceStep(z[i]);
    zp[i] = z[i] + h;
    const double up = zp[i], gp = g(zp);
    zp[i] = z[i] - h;
    const double down = zp[i], gm = g(zp);
    zp[i] = z[i];
    out[i] = (gp - gm) / (up - down);
  }
  return out;
}

Matrix JacobianByDifferences(const std::function<Vector(const Vector&)>& g, const Vector& z,
                             Eigen::Index rows) {
  Matrix out(rows, z.size());
  Vector zp = z;
  for (Eigen::Index i = 0; i < z.size(); ++i) {
    const double h = CentralDifferenceStep(z[i]);
    zp[i] = z[i] + h;
    const double up = zp[i];
    const Vector gp = g(zp);
    zp[i] = z[i] - h;
    const double down = zp[i];
    const Vector gm = g(zp);
    zp[i] = z[i];
    out.col(i) = (gp - gm) / (up - down);
  }
  return out;
}

// The Hessian as differences of the gradient, symmetrized (the differences are not exactly).
Matrix HessianByDifferences(const std::function<Vector(const Vector&)>& gradient, const Vector& z) {
  const Matrix H = JacobianByDifferences(gradient, z, z.size());
  return 0.5 * (H + H.transpose());
}

void CheckSizes(const char* adapter, const char* name, int value, int minimum) {
  if (value < minimum) {
    throw std::invalid_argument(std::string(adapter) + ": " + name + " = " + std::to_string(value) +
                                ": must be >= " + std::to_string(minimum));
  }
}

}  // namespace

PythonRunningCost::PythonRunningCost(py::object l, int n, int m, py::object gradient,
                                     py::object hessian)
    : PythonCallables("PythonRunningCost"),
      l_(std::move(l)),
      gradient_(std::move(gradient)),
      hessian_(std::move(hessian)),
      n_(n),
      m_(m) {
  CheckSizes(adapter(), "n", n_, 1);
  CheckSizes(adapter(), "m", m_, 0);
  CheckCallable(l_, "l", false);
  CheckCallable(gradient_, "gradient", true);
  CheckCallable(hessian_, "hessian", true);
}

double PythonRunningCost::CallL(const Vector& z) const {
  // Fresh arrays on every call: the callable may keep them.
  return ReadScalar(adapter(), "l(x, u)", l_(Array(n_, z.data()), Array(m_, z.data() + n_)));
}

Vector PythonRunningCost::Gradient(const Vector& z) const {
  if (!has_gradient()) {
    return GradientByDifferences([this](const Vector& v) { return CallL(v); }, z);
  }
  const py::tuple pair =
      ReadTuple(adapter(), "gradient(x, u)",
                gradient_(Array(n_, z.data()), Array(m_, z.data() + n_)), 2, "(lx, lu)");
  Vector g(n_ + m_);
  g.head(n_) = ReadVector(adapter(), "gradient(x, u)[0]", pair[0], n_);
  g.tail(m_) = ReadVector(adapter(), "gradient(x, u)[1]", pair[1], m_);
  return g;
}

void PythonRunningCost::Evaluate(const ConstVectorRef& x, const ConstVectorRef& u, double* l,
                                 Vector* lx, Vector* lu, Matrix* lxx, Matrix* lux,
                                 Matrix* luu) const {
  CallPython([&] {
    Vector z(n_ + m_);
    z << x, u;
    *l = CallL(z);
    if (lx || lu) {
      const Vector g = Gradient(z);
      if (lx) *lx = g.head(n_);
      if (lu) *lu = g.tail(m_);
    }
    if (!lxx && !lux && !luu) return;
    if (has_hessian()) {
      const py::tuple blocks =
          ReadTuple(adapter(), "hessian(x, u)",
                    hessian_(Array(n_, z.data()), Array(m_, z.data() + n_)), 3, "(lxx, lux, luu)");
      if (lxx) *lxx = ReadMatrix(adapter(), "hessian(x, u)[0]", blocks[0], n_, n_);
      if (lux) *lux = ReadMatrix(adapter(), "hessian(x, u)[1]", blocks[1], m_, n_);
      if (luu) *luu = ReadMatrix(adapter(), "hessian(x, u)[2]", blocks[2], m_, m_);
      return;
    }
    const Matrix H = HessianByDifferences([this](const Vector& v) { return Gradient(v); }, z);
    if (lxx) *lxx = H.topLeftCorner(n_, n_);
    if (lux) *lux = H.bottomLeftCorner(m_, n_);
    if (luu) *luu = H.bottomRightCorner(m_, m_);
  });
}

PythonPointCost::PythonPointCost(py::object phi, int n, py::object gradient, py::object hessian)
    : PythonCallables("PythonPointCost"),
      phi_(std::move(phi)),
      gradient_(std::move(gradient)),
      hessian_(std::move(hessian)),
      n_(n) {
  CheckSizes(adapter(), "n", n_, 1);
  CheckCallable(phi_, "phi", false);
  CheckCallable(gradient_, "gradient", true);
  CheckCallable(hessian_, "hessian", true);
}

double PythonPointCost::CallPhi(const Vector& x) const {
  return ReadScalar(adapter(), "phi(x)", phi_(Array(n_, x.data())));
}

Vector PythonPointCost::Gradient(const Vector& x) const {
  if (!has_gradient()) {
    return GradientByDifferences([this](const Vector& v) { return CallPhi(v); }, x);
  }
  return ReadVector(adapter(), "gradient(x)", gradient_(Array(n_, x.data())), n_);
}

void PythonPointCost::Evaluate(const ConstVectorRef& x, double* value, Vector* gradient,
                               Matrix* hessian) const {
  CallPython([&] {
    const Vector z = x;
    *value = CallPhi(z);
    if (gradient) *gradient = Gradient(z);
    if (!hessian) return;
    if (has_hessian()) {
      *hessian = ReadMatrix(adapter(), "hessian(x)", hessian_(Array(n_, z.data())), n_, n_);
    } else {
      *hessian = HessianByDifferences([this](const Vector& v) { return Gradient(v); }, z);
    }
  });
}

PythonJump::PythonJump(py::object delta, int n, py::object jacobian, int n_out)
    : PythonCallables("PythonJump"),
      delta_(std::move(delta)),
      jacobian_(std::move(jacobian)),
      n_(n),
      n_out_(n_out) {
  CheckSizes(adapter(), "n", n_, 1);
  CheckSizes(adapter(), "n_out", n_out_, 1);
  CheckCallable(delta_, "delta", false);
  CheckCallable(jacobian_, "jacobian", true);
}

Vector PythonJump::CallDelta(const Vector& x) const {
  return ReadVector(adapter(), "delta(x)", delta_(Array(n_, x.data())), n_out_);
}

void PythonJump::Evaluate(const ConstVectorRef& x_minus, Vector* x_plus, Matrix* jacobian) const {
  CallPython([&] {
    const Vector z = x_minus;
    *x_plus = CallDelta(z);
    if (!jacobian) return;
    if (has_jacobian()) {
      *jacobian = ReadMatrix(adapter(), "jacobian(x)", jacobian_(Array(n_, z.data())), n_out_, n_);
    } else {
      *jacobian =
          JacobianByDifferences([this](const Vector& v) { return CallDelta(v); }, z, n_out_);
    }
  });
}

PythonGuard::PythonGuard(py::object g, int n, py::object gradient)
    : PythonCallables("PythonGuard"), g_(std::move(g)), gradient_(std::move(gradient)), n_(n) {
  CheckSizes(adapter(), "n", n_, 1);
  CheckCallable(g_, "g", false);
  CheckCallable(gradient_, "gradient", true);
}

double PythonGuard::CallG(const Vector& x) const {
  return ReadScalar(adapter(), "g(x)", g_(Array(n_, x.data())));
}

double PythonGuard::Evaluate(const ConstVectorRef& x, Vector* gradient) const {
  return CallPython([&] {
    const Vector z = x;
    const double g = CallG(z);
    if (gradient == nullptr) return g;
    if (has_gradient()) {
      *gradient = ReadVector(adapter(), "gradient(x)", gradient_(Array(n_, z.data())), n_);
    } else {
      *gradient = GradientByDifferences([this](const Vector& v) { return CallG(v); }, z);
    }
    return g;
  });
}

void BindPythonGuard(py::module_& m) {
  py::class_<PythonGuard, Guard, std::shared_ptr<PythonGuard>>(m, "PythonGuard", R"doc(
A guard written in Python: g(x) -> float on a state of n entries, and gradient(x) -> a 1-D
array of n floats (None: central differences of g, as PythonDynamics). A result of the wrong
shape or size is a ValueError naming it (the simulator rethrows it); an exception raised by g
is a RuntimeError naming it (one raised inside CVODES's root finding ends the run as a
NUMERICAL_FAILURE with that message instead), and a KeyboardInterrupt stops the run and is
re-raised when it returns. Each call takes the GIL.)doc")
      .def(py::init<py::object, int, py::object>(), py::arg("g"), py::arg("n"),
           py::arg("gradient") = py::none())
      .def_property_readonly("has_gradient", &PythonGuard::has_gradient);
}

void BindPythonCosts(py::module_& m) {
  py::class_<PythonRunningCost, RunningCost, std::shared_ptr<PythonRunningCost>>(
      m, "PythonRunningCost", R"doc(
A running cost written in Python: l(x, u) -> float, integrated over each step.

gradient(x, u), if given, returns (lx, lu): 1-D arrays of n and m floats; without it the
gradient comes from central differences of l (2 (n + m) extra calls; errors of about 1e-10
relative for a smooth l). hessian(x, u), if given, returns (lxx, lux, luu) of shapes (n, n),
(m, n), (m, m), and may be a Gauss-Newton approximation (only the speed of convergence depends
on it); without it the Hessian comes from central differences of the gradient, symmetrized.

A result of the wrong shape fails the step with a message naming the call and both shapes; an
exception raised in l, gradient or hessian fails it with its message (a solve ends FAILURE
naming it), and evaluate() re-raises it. As PythonDynamics: a problem with any Python part keeps
the GIL and solves on one thread.)doc")
      .def(py::init<py::object, int, int, py::object, py::object>(), py::arg("l"), py::arg("n"),
           py::arg("m"), py::arg("gradient") = py::none(), py::arg("hessian") = py::none())
      .def_property_readonly("has_gradient", &PythonRunningCost::has_gradient)
      .def_property_readonly("has_hessian", &PythonRunningCost::has_hessian);

  py::class_<PythonPointCost, PointCost, std::shared_ptr<PythonPointCost>>(m, "PythonPointCost",
                                                                           R"doc(
A via-point or terminal cost written in Python: phi(x) -> float on a state of n entries.

gradient(x) returns a 1-D array of n floats, hessian(x) an (n, n) array (Gauss-Newton allowed);
either may be None: central differences of phi, of the gradient. Shapes and exceptions as
PythonRunningCost.)doc")
      .def(py::init<py::object, int, py::object, py::object>(), py::arg("phi"), py::arg("n"),
           py::arg("gradient") = py::none(), py::arg("hessian") = py::none())
      .def_property_readonly("has_gradient", &PythonPointCost::has_gradient)
      .def_property_readonly("has_hessian", &PythonPointCost::has_hessian);

  py::class_<PythonJump, JumpMap, std::shared_ptr<PythonJump>>(m, "PythonJump", R"doc(
A jump written in Python: x+ = delta(x-), from n states to n_out (None: n).

jacobian(x-) returns Gamma, an (n_out, n) array; None: central differences of delta. Shapes and
exceptions as PythonRunningCost (a jump that raises fails the switch with its message).)doc")
      .def(py::init([](py::object delta, int n, py::object jacobian, std::optional<int> n_out) {
             return std::make_shared<PythonJump>(std::move(delta), n, std::move(jacobian),
                                                 n_out.value_or(n));
           }),
           py::arg("delta"), py::arg("n"), py::arg("jacobian") = py::none(),
           py::arg("n_out") = py::none())
      .def_property_readonly("has_jacobian", &PythonJump::has_jacobian);
}

}  // namespace python
}  // namespace multiphase
