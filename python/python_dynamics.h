// A model written in Python: the one adapter from Python callables to the C++ Dynamics
// interface (kept in one place, since that interface is the one most likely to change).
#ifndef MULTIPHASE_PYTHON_PYTHON_DYNAMICS_H_
#define MULTIPHASE_PYTHON_PYTHON_DYNAMICS_H_

#include <pybind11/pybind11.h>

#include <memory>
#include <stdexcept>
#include <vector>

#include "hybrid/hybrid_system.h"
#include "hybrid/problem.h"
#include "integrators/dynamics.h"

namespace multiphase {
namespace python {

namespace py = pybind11;

// xdot = f(x, u) from a Python callable, with fx, fu from jacobian(x, u) -> (fx, fu) or, without
// one, from central differences of f. Every call takes the GIL (a no-op on the thread that
// already holds it), so it is safe on any thread; the solvers still run a problem with a Python
// model on one thread, holding the GIL, since the calls would only queue for it.
class PythonDynamics final : public Dynamics {
 public:
  // Throws std::invalid_argument unless n >= 1, m >= 0, f is callable and jacobian is None or
  // callable.
  PythonDynamics(py::object f, int n, int m, py::object jacobian);
  ~PythonDynamics() override;

  int state_size() const override { return n_; }
  int control_size() const override { return m_; }
  bool has_jacobian() const { return !jacobian_.is_none(); }
  // An exception raised by f or jacobian leaves as PythonModelError (a std::runtime_error, so
  // that a step fails with its message as for any model that throws).
  //
  // A KeyboardInterrupt (any BaseException that is not an Exception, e.g. SystemExit) is kept:
  // every later call fails at once without calling Python, so that the solve ends quickly, and
  // the binding that ran it re-raises the interrupt (RaisePendingInterrupt). Otherwise Ctrl-C
  // would fail one trial rollout and the solve would go on.
  void Evaluate(const ConstVectorRef& x, const ConstVectorRef& u, Vector* f, Matrix* fx,
                Matrix* fu) const override;

  // The kept interrupt, cleared (null if none). Call with the GIL held.
  std::shared_ptr<py::error_already_set> TakeInterrupt() const;

 private:
  Vector CallF(const ConstVectorRef& x, const ConstVectorRef& u) const;

  py::object f_, jacobian_;
  int n_, m_;
  mutable std::shared_ptr<py::error_already_set> interrupt_;  // guarded by the GIL
};

// What a Python callable of a PythonDynamics raised, as a C++ exception: the message is
// "PythonDynamics: <type>: <text>"; error() is the original, re-raised where Python called in.
class PythonModelError : public std::runtime_error {
 public:
  explicit PythonModelError(py::error_already_set error);
  const py::error_already_set& error() const { return *error_; }

 private:
  std::shared_ptr<py::error_already_set> error_;
};

bool IsPythonModel(const Dynamics* dynamics);
// The models of a system's modes (none for a null system).
std::vector<const Dynamics*> ModelsOf(const HybridSystem* system);
// Whether a mode of the system (of the problem's system) is a PythonDynamics.
bool HasPythonModel(const HybridSystem* system);
bool HasPythonModel(const HybridProblem& problem);
// Re-raises (as the original Python exception) an interrupt kept by one of these models, after
// clearing every one's. Call with the GIL held, after the C++ call that used them (for a
// problem: its system's modes).
void RaisePendingInterrupt(const std::vector<const Dynamics*>& models);
void RaisePendingInterrupt(const HybridProblem& problem);

void BindPythonDynamics(py::module_& m);

}  // namespace python
}  // namespace multiphase

#endif  // MULTIPHASE_PYTHON_PYTHON_DYNAMICS_H_
