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

PythonModelError::PythonModelError(const std::string& adapter, py::error_already_set error)
    : std::runtime_error(adapter + ": " + std::string(py::str(error.type().attr("__name__"))) +
                         ": " + std::string(py::str(error.value()))),
      error_(std::make_shared<py::error_already_set>(std::move(error))) {}

std::shared_ptr<py::error_already_set> PythonCallables::TakeInterrupt() const {
  return std::exchange(interrupt_, nullptr);
}

void PythonCallables::ThrowInterrupted() const {
  throw std::runtime_error(std::string(adapter_) + ": interrupted (" +
                           std::string(py::str(interrupt_->type().attr("__name__"))) + ")");
}

void PythonCallables::DropCallables(std::initializer_list<py::object*> callables) {
  if (!Py_IsInitialized()) {
    for (py::object* c : callables) c->release();
    return;
  }
  py::gil_scoped_acquire gil;
  for (py::object* c : callables) *c = py::object();
}

void PythonCallables::CheckCallable(const py::object& callable, const char* what,
                                    bool optional) const {
  if (optional && callable.is_none()) return;
  if (!PyCallable_Check(callable.ptr())) {
    throw std::invalid_argument(std::string(adapter_) + ": " + what +
                                (optional ? " is neither None nor callable" : " is not callable"));
  }
}

PythonDynamics::PythonDynamics(py::object f, int n, int m, py::object jacobian)
    : PythonCallables("PythonDynamics"),
      f_(std::move(f)),
      jacobian_(std::move(jacobian)),
      n_(n),
      m_(m) {
  if (n_ < 1)
    throw std::invalid_argument("PythonDynamics: n = " + std::to_string(n_) + ": must be >= 1");
  if (m_ < 0)
    throw std::invalid_argument("PythonDynamics: m = " + std::to_string(m_) + ": must be >= 0");
  CheckCallable(f_, "f", false);
  CheckCallable(jacobian_, "jacobian", true);
}

PythonDynamics::~PythonDynamics() { DropCallables({&f_, &jacobian_}); }

Vector PythonDynamics::CallF(const ConstVectorRef& x, const ConstVectorRef& u) const {
  // Fresh arrays on every call: the callable may keep them.
  const py::object result = f_(Array(n_, x.data()), Array(m_, u.data()));
  const Array a = AsArray(result, 1, "f(x, u)", "a 1-D array of n floats");
  return Eigen::Map<const Vector>(a.data(), a.shape(0));
}

void PythonDynamics::Evaluate(const ConstVectorRef& x, const ConstVectorRef& u, Vector* f,
                              Matrix* fx, Matrix* fu) const {
  CallPython([&] {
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
  });
}

bool IsPythonModel(const Dynamics* dynamics) {
  return dynamic_cast<const PythonDynamics*>(dynamics) != nullptr;
}

std::vector<const PythonCallables*> PythonParts(const HybridSystem* system) {
  std::vector<const PythonCallables*> parts;
  if (system == nullptr) return parts;
  auto add = [&parts](const PythonCallables* part) {
    if (part) parts.push_back(part);
  };
  for (const Mode& mode : system->modes) add(AsPythonPart(mode.dynamics.get()));
  for (const Transition& t : system->transitions) {
    add(AsPythonPart(t.jump.get()));
    add(AsPythonPart(t.guard.get()));
  }
  return parts;
}

std::vector<const PythonCallables*> PythonParts(const HybridProblem& problem) {
  std::vector<const PythonCallables*> parts = PythonParts(problem.system.get());
  auto add = [&parts](const PythonCallables* part) {
    if (part) parts.push_back(part);
  };
  for (const Phase& phase : problem.phases) add(AsPythonPart(phase.running_cost.get()));
  for (const Switch& s : problem.switches) add(AsPythonPart(s.via_cost.get()));
  add(AsPythonPart(problem.terminal_cost.get()));
  return parts;
}

bool HasPythonModel(const HybridSystem* system) { return !PythonParts(system).empty(); }
bool HasPythonModel(const HybridProblem& problem) { return !PythonParts(problem).empty(); }

void RaisePendingInterrupt(const std::vector<const PythonCallables*>& parts) {
  std::shared_ptr<py::error_already_set> first;
  for (const PythonCallables* part : parts) {
    if (part == nullptr) continue;
    std::shared_ptr<py::error_already_set> interrupt = part->TakeInterrupt();
    if (!first) first = std::move(interrupt);
  }
  if (first) throw py::error_already_set(*first);
}

void RaisePendingInterrupt(const HybridSystem* system) {
  RaisePendingInterrupt(PythonParts(system));
}

void RaisePendingInterrupt(const HybridProblem& problem) {
  RaisePendingInterrupt(PythonParts(problem));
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
