#include "python/solvers.h"

#include <string>
#include <utility>

namespace multiphase {
namespace python {

std::string TypeName(py::handle value) {
  return py::str(py::type::handle_of(value).attr("__name__"));
}

py::object CheckCallable(py::object value, const char* field) {
  if (!PyCallable_Check(value.ptr())) {
    throw py::type_error(std::string(field) + " must be a callable or None, not a " +
                         TypeName(value));
  }
  return value;
}

void PythonLogSink::operator()(const std::string& line) const {
  py::gil_scoped_acquire gil;
  try {
    (*function)(line);
  } catch (py::error_already_set& e) {
    e.discard_as_unraisable("multiphase log_sink");
  }
}

void WriteToPythonStderr(const std::string& line) {
  py::gil_scoped_acquire gil;
  try {
    py::module_::import("sys").attr("stderr").attr("write")(line + "\n");
  } catch (py::error_already_set& e) {  // e.g. sys.stderr is None (pythonw)
    e.discard_as_unraisable("multiphase progress log (sys.stderr.write)");
  }
}

IlqrOptions LogThroughPython(IlqrOptions options) {
  if (options.log_to_stderr && !options.log_sink) options.log_sink = &WriteToPythonStderr;
  return options;
}

TemporalOptions LogThroughPython(TemporalOptions options) {
  if (options.log_to_stderr && !options.log_sink) options.log_sink = &WriteToPythonStderr;
  options.inner = LogThroughPython(std::move(options.inner));
  return options;
}

}  // namespace python
}  // namespace multiphase
