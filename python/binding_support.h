// What the binding files share: keyword construction of the Options and parameter structs,
// numpy conversions of the per-step containers, and when a solve may run without the GIL.
#ifndef MULTIPHASE_PYTHON_BINDING_SUPPORT_H_
#define MULTIPHASE_PYTHON_BINDING_SUPPORT_H_

#include <pybind11/eigen.h>
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <atomic>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "hybrid/hybrid_system.h"
#include "hybrid/problem.h"
#include "hybrid/trajectory.h"
#include "integrators/dynamics.h"

// Phases and switches as lists that refer to the problem's own (problem.phases[0].steps = 10
// changes the problem), and a system's modes and transitions likewise, assignable from a Python
// list.
PYBIND11_MAKE_OPAQUE(std::vector<multiphase::Phase>)
PYBIND11_MAKE_OPAQUE(std::vector<multiphase::Switch>)
PYBIND11_MAKE_OPAQUE(std::vector<multiphase::Mode>)
PYBIND11_MAKE_OPAQUE(std::vector<multiphase::Transition>)

namespace multiphase {
namespace python {

namespace py = pybind11;

// One function per library folder (integrators.cc, temporal.cc, models.cc), hybrid/ in one
// per header group, in this order (a class is bound before a signature names it).
void BindIntegrators(py::module_& m);
void BindSystem(py::module_& m);     // system.cc: costs, jumps, guards, modes, transitions
void BindProblem(py::module_& m);    // problem.cc: phases, switches, problem, trajectories
void BindPolicy(py::module_& m);     // policy.cc: Policy, the periodic gains
void BindIlqr(py::module_& m);       // ilqr.cc: HybridIlqr, derivative check, individual
void BindSimulator(py::module_& m);  // simulator.cc: EventSimulator, simulate_policies
void BindCycles(py::module_& m);     // cycles.cc: the cycle design, PolicyBatch
void BindTemporal(py::module_& m);
void BindModels(py::module_& m);
// Last: pickle, save and load on the types bound by the others (saving.cc).
void BindSaving(py::module_& m);

// Sets each keyword argument on `self` as the field of that name. A keyword that names no
// field is a TypeError listing the fields, as Python does for an unexpected keyword.
void SetFields(py::handle self, const py::kwargs& kwargs);
// "Name(field=value, ...)" over the fields (the class's properties).
std::string FieldsRepr(py::handle self);

// A struct constructible as T(field=value, ...), then checked by `check` (which throws
// std::invalid_argument, i.e. ValueError, with the C++ message); and a repr of its fields.
template <class T, class... Extra>
void DefKeywordInit(py::class_<T, Extra...>& cls, std::function<void(const T&)> check) {
  cls.def(py::init([check](const py::kwargs& kwargs) {
            T value;
            SetFields(py::cast(&value, py::return_value_policy::reference), kwargs);
            if (check) check(value);
            return value;
          }),
          "Keyword arguments set the fields of the same name.");
  cls.def("__repr__", [](py::handle self) { return FieldsRepr(self); });
  // copy.copy and copy.deepcopy are the C++ copy: models, costs and jumps held by pointer stay
  // shared (they are immutable), everything else is copied.
  cls.def("__copy__", [](const T& self) { return T(self); });
  cls.def(
      "__deepcopy__", [](const T& self, py::dict) { return T(self); }, py::arg("memo"));
}

// The check of an Options struct: its IsValid, whose message becomes the ValueError's.
template <class Options>
void CheckValid(const Options& options) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument(error);
}
// Binds IsValid as is_valid() -> (bool, message).
template <class Options, class... Extra>
void DefIsValid(py::class_<Options, Extra...>& cls) {
  cls.def(
      "is_valid",
      [](const Options& o) {
        std::string error;
        const bool ok = o.IsValid(&error);
        return py::make_tuple(ok, error);
      },
      "The C++ IsValid: (True, '') or (False, the reason).");
}

// The docstring of a bound field or enum value: its comment in the C++ header, by its C++ name
// ("IlqrOptions::max_iterations", "IlqrTermination::kFailure"). python/header_docs.py extracts
// the comments at build time into header_docs.h, for exactly the names the binding files ask
// for (here or through the two macros below), and fails the build naming any the headers do
// not document: the header stays the one source, and Python's help() shows it.
const char* HeaderDoc(const char* name);
// cls.def_readwrite(MULTIPHASE_FIELD(IlqrOptions, max_iterations)): the field under its C++
// name, with its header comment as docstring (def_readonly likewise).
#define MULTIPHASE_FIELD(Type, field) \
#field, &Type::field, ::multiphase::python::HeaderDoc(#Type "::" #field)
// e.value(MULTIPHASE_ENUM_VALUE(IlqrTermination, kNoConvergence)): the value as
// NO_CONVERGENCE (PythonEnumName), with its header comment as docstring.
#define MULTIPHASE_ENUM_VALUE(Enum, value)                           \
  ::multiphase::python::PythonEnumName(#value).c_str(), Enum::value, \
      ::multiphase::python::HeaderDoc(#Enum "::" #value)
// How an enum value is spelled in Python: "kNoConvergence" -> "NO_CONVERGENCE".
std::string PythonEnumName(const std::string& cpp_name);
// Last in the module's init: each enum's docstring (pybind11's list of its values with their
// docs) as a plain string in the class's own __dict__, where help() looks. pybind11 computes
// it in a static property, which __doc__ and inspect.getdoc read but pydoc does not.
void FreezeEnumDocs(py::module_& m);

// A DeprecationWarning at the caller's line (an exception if the warning filters make it one):
// old names are kept, warning, for one release.
inline void WarnDeprecated(const char* message) {
  if (PyErr_WarnEx(PyExc_DeprecationWarning, message, 1) != 0) throw py::error_already_set();
}

// A float array as the bindings read one: C order, other dtypes converted.
using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;
// "shape (2, 3)" of an array-like, "a str" of anything else: for the messages of wrong results.
std::string ShapeOf(const py::handle& value);
// The central-difference step on an input z of a Python model or guard without derivatives:
// cbrt(eps) max(1, |z|), the step that balances truncation and rounding.
double CentralDifferenceStep(double z);

// A list of vectors as the rows of one array (states or controls of a phase), and back.
Matrix StackRows(const std::vector<Vector>& rows, Eigen::Index columns);
std::vector<Vector> SplitRows(const Eigen::Ref<const Matrix>& rows);
// Controls (per phase per step) as a list of (steps, m) arrays, and from any sequence of
// 2-D array-likes (a 1-D one is a single control column).
py::list ControlsToPython(const Controls& controls);
Controls ControlsFromPython(py::handle controls);
std::optional<Controls> OptionalControls(py::handle controls);  // None: no controls
// Per phase per step matrices (gains) as a list of (steps, rows, cols) arrays, and back from any
// sequence of 3-D array-likes (`what` names them in the ValueError of a wrong shape).
py::list StackMatrices(const std::vector<std::vector<Matrix>>& matrices);
std::vector<std::vector<Matrix>> MatricesFromPython(py::handle matrices, const char* what);

// A field holding shared_ptr<const T> as a property of shared_ptr<T> (pybind11's holders are
// non-const); None is a null pointer.
template <class T, class Class, class Owner>
void DefSharedField(Class& cls, const char* name, std::shared_ptr<const T> Owner::*field,
                    const char* doc) {
  cls.def_property(
      name, [field](const Owner& o) { return std::const_pointer_cast<T>(o.*field); },
      [field](Owner& o, std::shared_ptr<T> value) { o.*field = std::move(value); }, doc);
}

// The times of a trajectory of `problem`: phase j's states at T_{j-1} + k h_j (k = 0..n_j, the
// last exactly T_j) or its controls at the steps' starts (k < n_j), T_0 the initial time; all
// phases one after the other for no phase (the switch instants twice among the states: the
// pre-jump state of one phase, the post-jump state of the next).
Vector TrajectoryTimes(const HybridProblem& p, const Trajectory& t, std::optional<int> phase,
                       bool states);

// Records (iterations, events) as a Python list of the bound record type.
template <class Record>
py::list Records(const std::vector<Record>& records) {
  py::list out;
  for (const Record& r : records) out.append(py::cast(r));
  return out;
}

// A solve releases the GIL when no Python model takes part: other Python threads run meanwhile
// and a C++ model keeps its parallel linearization. With a PythonDynamics it keeps the GIL
// (every call into the model needs it) and the solver runs on one thread (see the solvers).
class SolveScope {
 public:
  explicit SolveScope(bool python_model) {
    if (!python_model) release_.emplace();
  }

 private:
  std::optional<py::gil_scoped_release> release_;
};

// One solve at a time per solver object: a second thread gets a RuntimeError instead of
// sharing the C++ solver's buffers (a Python model lets the interpreter switch threads).
class BusyGuard {
 public:
  BusyGuard(std::atomic<bool>& busy, const char* what);
  ~BusyGuard() { busy_ = false; }
  BusyGuard(const BusyGuard&) = delete;
  BusyGuard& operator=(const BusyGuard&) = delete;

 private:
  std::atomic<bool>& busy_;
};

}  // namespace python
}  // namespace multiphase

#endif  // MULTIPHASE_PYTHON_BINDING_SUPPORT_H_
