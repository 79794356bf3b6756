#include "python/binding_support.h"

#include <pybind11/numpy.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/validation.h"
#include "python/header_docs.h"  // generated in the build tree (python/header_docs.py)

namespace multiphase {
namespace python {

std::string ShapeOf(const py::handle& value) {
  const Array a = Array::ensure(value);
  if (!a)
    return std::string("a ") + std::string(py::str(py::type::handle_of(value).attr("__name__")));
  std::string s = "shape (";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) s += (i ? ", " : "") + std::to_string(a.shape(i));
  return s + (a.ndim() == 1 ? ",)" : ")");
}

const char* HeaderDoc(const char* name) {
  for (const HeaderDocEntry& entry : kHeaderDocs) {
    if (std::strcmp(entry.name, name) == 0) return entry.doc;
  }
  // header_docs.py writes every name the binding files use, so this is a name built otherwise.
  throw std::logic_error(std::string("HeaderDoc: no header comment extracted for '") + name +
                         "': name it literally in a binding file (python/header_docs.py)");
}

std::string PythonEnumName(const std::string& cpp_name) {
  // kNoConvergence: drop the k, an underscore before each further capital, upper case.
  std::string out;
  for (size_t i = 1; i < cpp_name.size(); ++i) {
    const char c = cpp_name[i];
    if (std::isupper(static_cast<unsigned char>(c)) && i > 1) out += '_';
    out += static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  }
  return out;
}

namespace {

void FreezeEnumDoc(py::handle type) {
  const py::str doc = type.attr("__doc__");  // through pybind11's static property
  auto* object = reinterpret_cast<PyTypeObject*>(type.ptr());
  if (PyDict_SetItemString(object->tp_dict, "__doc__", doc.ptr()) != 0)
    throw py::error_already_set();
  PyType_Modified(object);
}

bool IsBoundEnum(py::handle value) {
  return PyType_Check(value.ptr()) && py::hasattr(value, "__entries");
}

}  // namespace

void FreezeEnumDocs(py::module_& m) {
  for (const auto item : py::dict(m.attr("__dict__"))) {
    const py::handle value = item.second;
    if (!PyType_Check(value.ptr())) continue;
    if (IsBoundEnum(value)) FreezeEnumDoc(value);
    for (const auto nested : py::dict(value.attr("__dict__"))) {  // Options::Method
      if (IsBoundEnum(nested.second)) FreezeEnumDoc(nested.second);
    }
  }
}

double CentralDifferenceStep(double z) {
  return std::cbrt(std::numeric_limits<double>::epsilon()) * std::max(1.0, std::abs(z));
}
namespace {

// The names of the class's fields: its properties (def_readwrite and def_property; only those
// with a setter if `settable`), in the order dir() gives.
std::vector<std::string> FieldNames(py::handle type, bool settable) {
  const py::object property = py::module_::import("builtins").attr("property");
  std::vector<std::string> names;
  for (py::handle name : py::module_::import("builtins").attr("dir")(type)) {
    const std::string s = py::str(name);
    if (s.empty() || s[0] == '_') continue;
    const py::object attribute = type.attr(name);
    if (!py::isinstance(attribute, property)) continue;
    if (settable && attribute.attr("fset").is_none()) continue;
    names.push_back(s);
  }
  return names;
}

std::string Join(const std::vector<std::string>& names) {
  std::string out;
  for (const std::string& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

}  // namespace

void SetFields(py::handle self, const py::kwargs& kwargs) {
  const py::handle type = py::type::handle_of(self);
  const std::vector<std::string> fields = FieldNames(type, true);
  for (const auto& item : kwargs) {
    const std::string key = py::str(item.first);
    if (std::find(fields.begin(), fields.end(), key) == fields.end()) {
      throw py::type_error(std::string(py::str(type.attr("__name__"))) +
                           "() got an unexpected keyword argument '" + key +
                           "'; fields: " + Join(fields));
    }
    self.attr(item.first) = item.second;
  }
}

std::string FieldsRepr(py::handle self) {
  const py::handle type = py::type::handle_of(self);
  std::string out = std::string(py::str(type.attr("__name__"))) + "(";
  bool first = true;
  for (const std::string& name : FieldNames(type, false)) {
    out += (first ? "" : ", ") + name + "=" + std::string(py::repr(self.attr(name.c_str())));
    first = false;
  }
  return out + ")";
}

Matrix StackRows(const std::vector<Vector>& rows, Eigen::Index columns) {
  Matrix out(static_cast<Eigen::Index>(rows.size()), columns);
  for (size_t i = 0; i < rows.size(); ++i) {
    if (rows[i].size() != columns) {
      throw std::invalid_argument("row " + std::to_string(i) + " has size " +
                                  std::to_string(rows[i].size()) + ": expected " +
                                  std::to_string(columns));
    }
    out.row(static_cast<Eigen::Index>(i)) = rows[i].transpose();
  }
  return out;
}

std::vector<Vector> SplitRows(const Eigen::Ref<const Matrix>& rows) {
  std::vector<Vector> out(static_cast<size_t>(rows.rows()));
  for (Eigen::Index i = 0; i < rows.rows(); ++i) out[static_cast<size_t>(i)] = rows.row(i);
  return out;
}

py::list ControlsToPython(const Controls& controls) {
  py::list out;
  for (const std::vector<Vector>& phase : controls) {
    const Eigen::Index m = phase.empty() ? 0 : phase.front().size();
    out.append(py::cast(StackRows(phase, m)));
  }
  return out;
}

Controls ControlsFromPython(py::handle controls) {
  Controls out;
  for (py::handle phase : py::iter(controls)) {
    const Array a = Array::ensure(phase);
    if (!a || (a.ndim() != 1 && a.ndim() != 2)) {
      throw std::invalid_argument("controls of phase " + std::to_string(out.size()) +
                                  ": expected a 2-D array (steps, m) of floats");
    }
    const Eigen::Index steps = a.shape(0), m = a.ndim() == 2 ? a.shape(1) : 1;
    std::vector<Vector> rows(static_cast<size_t>(steps));
    for (Eigen::Index k = 0; k < steps; ++k) {
      rows[static_cast<size_t>(k)] = Eigen::Map<const Vector>(a.data() + k * m, m);
    }
    out.push_back(std::move(rows));
  }
  return out;
}

std::optional<Controls> OptionalControls(py::handle controls) {
  if (controls.is_none()) return std::nullopt;
  return ControlsFromPython(controls);
}

py::list StackMatrices(const std::vector<std::vector<Matrix>>& matrices) {
  py::list out;
  for (const std::vector<Matrix>& phase : matrices) {
    const py::ssize_t rows = phase.empty() ? 0 : phase.front().rows();
    const py::ssize_t cols = phase.empty() ? 0 : phase.front().cols();
    py::array_t<double> a({static_cast<py::ssize_t>(phase.size()), rows, cols});
    auto view = a.mutable_unchecked<3>();
    for (size_t k = 0; k < phase.size(); ++k) {
      for (py::ssize_t i = 0; i < rows; ++i) {
        for (py::ssize_t j = 0; j < cols; ++j) {
          view(static_cast<py::ssize_t>(k), i, j) = phase[k](i, j);
        }
      }
    }
    out.append(std::move(a));
  }
  return out;
}

std::vector<std::vector<Matrix>> MatricesFromPython(py::handle matrices, const char* what) {
  std::vector<std::vector<Matrix>> out;
  for (py::handle phase : py::iter(matrices)) {
    const Array a = Array::ensure(phase);
    if (!a || a.ndim() != 3) {
      throw std::invalid_argument(std::string(what) + " of phase " + std::to_string(out.size()) +
                                  ": expected a 3-D array (steps, rows, cols) of floats");
    }
    const auto view = a.unchecked<3>();
    std::vector<Matrix> steps(static_cast<size_t>(a.shape(0)));
    for (py::ssize_t k = 0; k < a.shape(0); ++k) {
      Matrix& m = steps[static_cast<size_t>(k)];
      m.resize(a.shape(1), a.shape(2));
      for (py::ssize_t i = 0; i < a.shape(1); ++i) {
        for (py::ssize_t j = 0; j < a.shape(2); ++j) m(i, j) = view(k, i, j);
      }
    }
    out.push_back(std::move(steps));
  }
  return out;
}

Vector TrajectoryTimes(const HybridProblem& p, const Trajectory& t, std::optional<int> phase,
                       bool states) {
  CheckSize("trajectory phases", static_cast<Eigen::Index>(t.phases.size()), p.phase_count());
  for (int j = 0; j < p.phase_count(); ++j) {
    const size_t steps = states ? t.phases[j].x.size() : t.phases[j].u.size();
    CheckSize("trajectory phase " + std::to_string(j) + (states ? " states" : " controls"),
              static_cast<Eigen::Index>(steps), p.phases[j].steps + (states ? 1 : 0));
  }
  if (phase && (*phase < 0 || *phase >= p.phase_count())) {
    throw std::invalid_argument("phase = " + std::to_string(*phase) + ": expected in [0, " +
                                std::to_string(p.phase_count()) + ")");
  }
  std::vector<double> out;
  double start = p.initial_time;
  for (int j = 0; j < p.phase_count(); ++j) {
    const Phase& ph = p.phases[j];
    if (!phase || *phase == j) {
      for (int k = 0; k < ph.steps; ++k) out.push_back(start + k * ph.step_length());
      if (states) out.push_back(start + ph.duration);
    }
    start += ph.duration;
  }
  return Eigen::Map<const Vector>(out.data(), static_cast<Eigen::Index>(out.size()));
}

BusyGuard::BusyGuard(std::atomic<bool>& busy, const char* what) : busy_(busy) {
  if (busy_.exchange(true)) {
    throw std::runtime_error(std::string(what) +
                             " is already solving on another thread: one solve at a time per "
                             "solver object (create one per thread)");
  }
}

}  // namespace python
}  // namespace multiphase
