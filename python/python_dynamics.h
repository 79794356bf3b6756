// A model written in Python: the one adapter from Python callables to the C++ Dynamics
// interface (kept in one place, since that interface is the one most likely to change).
#ifndef MULTIPHASE_PYTHON_PYTHON_DYNAMICS_H_
#define MULTIPHASE_PYTHON_PYTHON_DYNAMICS_H_

#include <pybind11/pybind11.h>

#include <initializer_list>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "hybrid/hybrid_system.h"
#include "hybrid/problem.h"
#include "integrators/dynamics.h"
#include "python/binding_support.h"

namespace multiphase {
namespace python {

namespace py = pybind11;

// What a Python callable raised, as a C++ exception: the message is "<adapter>: <type>:
// <text>" (e.g. "PythonDynamics: ValueError: ..."); error() is the original, re-raised where
// Python called in.
class PythonModelError : public std::runtime_error {
 public:
  explicit PythonModelError(py::error_already_set error)
      : PythonModelError("PythonDynamics", std::move(error)) {}
  PythonModelError(const std::string& adapter, py::error_already_set error);
  const py::error_already_set& error() const { return *error_; }

 private:
  std::shared_ptr<py::error_already_set> error_;
};

// What every adapter from Python callables to a model interface shares (PythonDynamics,
// PythonRunningCost, PythonPointCost, PythonJump): each call takes the GIL (a no-op on the
// thread that already holds it), so it is safe on any thread, and an exception raised in Python
// leaves as PythonModelError, so that a step or a switch fails with its message as for any C++
// part that throws.
//
// A KeyboardInterrupt (any BaseException that is not an Exception, e.g. SystemExit) is kept:
// every later call fails at once without calling Python, so that the solve ends quickly, and
// the binding that ran it re-raises the interrupt (RaisePendingInterrupt). Otherwise Ctrl-C
// would fail one trial rollout and the solve would go on.
class PythonCallables {
 public:
  virtual ~PythonCallables() = default;
  // The kept interrupt, cleared (null if none). Call with the GIL held.
  std::shared_ptr<py::error_already_set> TakeInterrupt() const;

 protected:
  explicit PythonCallables(const char* adapter) : adapter_(adapter) {}
  const char* adapter() const { return adapter_; }
  // body() with the GIL held, Python's exceptions as above.
  template <class Body>
  auto CallPython(const Body& body) const -> decltype(body()) {
    py::gil_scoped_acquire gil;
    if (interrupt_) ThrowInterrupted();
    try {
      return body();
    } catch (py::error_already_set& e) {
      if (!e.matches(PyExc_Exception)) interrupt_ = std::make_shared<py::error_already_set>(e);
      throw PythonModelError(adapter_, std::move(e));
    }
  }
  // For the destructors: the callables are Python objects, dropped under the GIL, or leaked
  // once the interpreter is gone.
  static void DropCallables(std::initializer_list<py::object*> callables);
  // "<adapter>: <what> is not callable" unless `callable` is (or, if optional, None).
  void CheckCallable(const py::object& callable, const char* what, bool optional) const;

 private:
  [[noreturn]] void ThrowInterrupted() const;

  const char* adapter_;
  mutable std::shared_ptr<py::error_already_set> interrupt_;  // guarded by the GIL
};

// xdot = f(x, u) from a Python callable, with fx, fu from jacobian(x, u) -> (fx, fu) or, without
// one, from central differences of f. The solvers run a problem with a Python part on one
// thread, holding the GIL, since the calls would only queue for it.
class PythonDynamics final : public Dynamics, public PythonCallables {
 public:
  // Throws std::invalid_argument unless n >= 1, m >= 0, f is callable and jacobian is None or
  // callable.
  PythonDynamics(py::object f, int n, int m, py::object jacobian);
  ~PythonDynamics() override;

  int state_size() const override { return n_; }
  int control_size() const override { return m_; }
  bool has_jacobian() const { return !jacobian_.is_none(); }
  const py::object& f() const { return f_; }
  const py::object& jacobian() const { return jacobian_; }
  void Evaluate(const ConstVectorRef& x, const ConstVectorRef& u, Vector* f, Matrix* fx,
                Matrix* fu) const override;

 private:
  Vector CallF(const ConstVectorRef& x, const ConstVectorRef& u) const;

  py::object f_, jacobian_;
  int n_, m_;
};

// The part as a PythonCallables, or null if it is a C++ one.
template <class Part>
const PythonCallables* AsPythonPart(const Part* part) {
  return dynamic_cast<const PythonCallables*>(part);
}
bool IsPythonModel(const Dynamics* dynamics);
// The Python parts of a system (its modes' dynamics, its transitions' jumps and guards; none for a
// null system) and of a problem (those of its system, its running costs, via and terminal
// costs).
std::vector<const PythonCallables*> PythonParts(const HybridSystem* system);
std::vector<const PythonCallables*> PythonParts(const HybridProblem& problem);
// Whether any part of the system (of the problem) is written in Python: a solve or simulation
// then keeps the GIL and runs on one thread.
bool HasPythonModel(const HybridSystem* system);
bool HasPythonModel(const HybridProblem& problem);
// Re-raises (as the original Python exception) an interrupt kept by one of these parts (null
// entries skipped), after clearing every one's. Call with the GIL held, after the C++ call that
// used them.
void RaisePendingInterrupt(const std::vector<const PythonCallables*>& parts);
void RaisePendingInterrupt(const HybridSystem* system);
void RaisePendingInterrupt(const HybridProblem& problem);

// Runs body(python_model) as every solve and simulation of the bindings runs: without the GIL
// when no part of `models` (a const HybridSystem* or a HybridProblem) is written in Python;
// otherwise with it (the body then runs on one thread), and a KeyboardInterrupt kept by a Python
// part is re-raised once the body has returned.
template <class Models, class Body>
auto RunWithPythonModels(const Models& models, const Body& body) {
  const bool python_model = HasPythonModel(models);
  auto result = [&] {
    SolveScope scope(python_model);
    return body(python_model);
  }();
  if (python_model) RaisePendingInterrupt(models);
  return result;
}

void BindPythonDynamics(py::module_& m);

}  // namespace python
}  // namespace multiphase

#endif  // MULTIPHASE_PYTHON_PYTHON_DYNAMICS_H_
