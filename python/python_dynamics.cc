#include "python/python_dynamics.h"

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>

#include <cmath>
#include <limits>
#include <memory>
#include <string>
#include <utility>

#include "python/binding_support.h"

namespace multiphase {
namespace python {
namespace {

// A float array of exactly `ndim` dimensions, else std::invalid_argument naming `what`. The
// sizes themselves are checked by the callers of every model (CheckDynamicsOutput).
Array AsArray(const py::handle& value, int ndim, const char* what, const char* expected) {
  const Array a = Array::ensure(value);
  if (!a || a.ndim() != ndim) {
    throw std::invalid_argument(std::string("PythonDynamics: ") + what + " returned " +
                                ShapeOf(value) + ": expected " + expected);
  }
  return a;
}

void CopyMatrix(const Array& a, Matrix* out) {
  using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  *out = Eigen::Map<const RowMajor>(a.data(), a.shape(0), a.shape(1));
}

}  // namespace

PythonModelError::PythonModelError(py::error_already_set error)
    : std::runtime_error("PythonDynamics: " + std::string(py::str(error.type().attr("__name__"))) +
                         ": " + std::string(py::str(error.value()))),
      error_(std::make_shared<py::error_already_set>(std::move(error))) {}

PythonDynamics::PythonDynamics(py::object f, int n, int m, py::object jacobian)
    : f_(std::move(f)), jacobian_(std::move(jacobian)), n_(n), m_(m) {
  if (n_ < 1)
    throw std::invalid_argument("PythonDynamics: n = " + std::to_string(n_) + ": must be >= 1");
  if (m_ < 0)
    throw std::invalid_argument("PythonDynamics: m = " + std::to_string(m_) + ": must be >= 0");
  if (!PyCallable_Check(f_.ptr())) throw std::invalid_argument("PythonDynamics: f is not callable");
  if (!jacobian_.is_none() && !PyCallable_Check(jacobian_.ptr())) {
    throw std::invalid_argument("PythonDynamics: jacobian is neither None nor callable");
  }
}

PythonDynamics::~PythonDynamics() {
  // The callables are Python objects: drop them under the GIL, or leak them once the
  // interpreter is gone.
  if (!Py_IsInitialized()) {
    f_.release();
    jacobian_.release();
    return;
  }
  py::gil_scoped_acquire gil;
  f_ = py::object();
  jacobian_ = py::object();
}

Vector PythonDynamics::CallF(const ConstVectorRef& x, const ConstVectorRef& u) const {
  // Fresh arrays on every call: the callable may keep them.
  const py::object result = f_(Array(n_, x.data()), Array(m_, u.data()));
  const Array a = AsArray(result, 1, "f(x, u)", "a 1-D array of n floats");
  return Eigen::Map<const Vector>(a.data(), a.shape(0));
}

void PythonDynamics::Evaluate(const ConstVectorRef& x, const ConstVectorRef& u, Vector* f,
                              Matrix* fx, Matrix* fu) const {
  py::gil_scoped_acquire gil;
  if (interrupt_) {
    throw std::runtime_error("PythonDynamics: interrupted (" +
                             std::string(py::str(interrupt_->type().attr("__name__"))) + ")");
  }
  try {
    *f = CallF(x, u);
    if (fx == nullptr && fu == nullptr) return;
    if (has_jacobian()) {
      const py::object result = jacobian_(Array(n_, x.data()), Array(m_, u.data()));
      if (!py::isinstance<py::tuple>(result) || py::len(result) != 2) {
        throw std::invalid_argument(
            "PythonDynamics: jacobian(x, u) must return a tuple (fx, fu) of 2-D arrays");
      }
      const py::tuple pair = result;
      if (fx) CopyMatrix(AsArray(pair[0], 2, "jacobian(x, u)[0]", "an (n, n) array"), fx);
      if (fu) CopyMatrix(AsArray(pair[1], 2, "jacobian(x, u)[1]", "an (n, m) array"), fu);
      return;
    }
    // Central differences on each input (CentralDifferenceStep), divided by the step actually
    // taken.
    Vector xp = x, up = u;
    auto column = [&](double* z, double z0, Vector* out) {
      const double h = CentralDifferenceStep(z0);
      *z = z0 + h;
      const double zp = *z;
      const Vector fp = CallF(xp, up);
      *z = z0 - h;
      const double zm = *z;
      const Vector fm = CallF(xp, up);
      *z = z0;
      if (fp.size() != n_ || fm.size() != n_) {
        throw std::invalid_argument("PythonDynamics: f(x, u) returned size " +
                                    std::to_string(fp.size() != n_ ? fp.size() : fm.size()) +
                                    ": expected " + std::to_string(n_));
      }
      *out = (fp - fm) / (zp - zm);
    };
    Vector c;
    if (fx) {
      fx->resize(n_, n_);
      for (int i = 0; i < n_; ++i) column(&xp[i], x[i], &c), fx->col(i) = c;
    }
    if (fu) {
      fu->resize(n_, m_);
      for (int i = 0; i < m_; ++i) column(&up[i], u[i], &c), fu->col(i) = c;
    }
  } catch (py::error_already_set& e) {
    if (!e.matches(PyExc_Exception)) interrupt_ = std::make_shared<py::error_already_set>(e);
    throw PythonModelError(std::move(e));
  }
}

std::shared_ptr<py::error_already_set> PythonDynamics::TakeInterrupt() const {
  return std::exchange(interrupt_, nullptr);
}

bool IsPythonModel(const Dynamics* dynamics) {
  return dynamic_cast<const PythonDynamics*>(dynamics) != nullptr;
}

std::vector<const Dynamics*> ModelsOf(const HybridSystem* system) {
  std::vector<const Dynamics*> models;
  if (system == nullptr) return models;
  for (const Mode& mode : system->modes) models.push_back(mode.dynamics.get());
  return models;
}

bool HasPythonModel(const HybridSystem* system) {
  for (const Dynamics* d : ModelsOf(system)) {
    if (IsPythonModel(d)) return true;
  }
  return false;
}

bool HasPythonModel(const HybridProblem& problem) { return HasPythonModel(problem.system.get()); }

void RaisePendingInterrupt(const std::vector<const Dynamics*>& models) {
  std::shared_ptr<py::error_already_set> first;
  for (const Dynamics* d : models) {
    const auto* python = dynamic_cast<const PythonDynamics*>(d);
    if (python == nullptr) continue;
    std::shared_ptr<py::error_already_set> interrupt = python->TakeInterrupt();
    if (!first) first = std::move(interrupt);
  }
  if (first) throw py::error_already_set(*first);
}

void RaisePendingInterrupt(const HybridProblem& problem) {
  RaisePendingInterrupt(ModelsOf(problem.system.get()));
}

void BindPythonDynamics(py::module_& m) {
  py::class_<PythonDynamics, Dynamics, std::shared_ptr<PythonDynamics>>(m, "PythonDynamics",
                                                                        R"doc(
A model written in Python, for prototyping: xdot = f(x, u).

f(x, u) takes two 1-D float arrays (n and m entries) and returns a 1-D array of n floats.
jacobian(x, u), if given, returns (fx, fu): the (n, n) and (n, m) Jacobians of f. Without it
the Jacobians come from central differences of f (step cbrt(eps) * max(1, |z_i|) per input):
2 (n + m) extra calls of f per Jacobian, errors of about 1e-10 relative for a smooth f, not
exact (the fixed-step schemes' derivatives then carry that error; CVODES's J moves within its
tolerance).

It works with every integrator (CVODES included). An exception raised by f or jacobian makes
the step fail with its message, so a solve ends with a FAILURE termination naming it (as a C++
model that throws does); evaluate() called from Python re-raises it. A KeyboardInterrupt
(Ctrl-C) stops the solve and is re-raised when it returns.

A solve with a Python model keeps the GIL and runs on one thread (num_threads is taken as 1),
and costs a Python call per evaluation: bench/python_bench.py measures the slowdown against the
same model in C++. Write the model in C++ (AutoDiffDynamics) for speed.)doc")
      .def(py::init<py::object, int, int, py::object>(), py::arg("f"), py::arg("n"), py::arg("m"),
           py::arg("jacobian") = py::none())
      .def_property_readonly("has_jacobian", &PythonDynamics::has_jacobian,
                             "Whether the Jacobians come from jacobian() (else central "
                             "differences).");
}

}  // namespace python
}  // namespace multiphase
