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

namespace {

template <class Iteration, class Options>
const PythonIterationCallback<Iteration>* PythonCallbackOf(const Options& options) {
  return options.callback.template target<PythonIterationCallback<Iteration>>();
}

template <class Callback>
void Forget(const Callback* callback) {
  if (callback) callback->state->error.reset();
}

template <class Callback>
void Raise(const Callback* callback) {
  if (callback == nullptr || !callback->state->error) return;
  const std::shared_ptr<py::error_already_set> error = std::move(callback->state->error);
  throw py::error_already_set(*error);
}

}  // namespace

void ForgetCallbackErrors(const IlqrOptions& options) {
  Forget(PythonCallbackOf<IlqrIteration>(options));
}

void ForgetCallbackErrors(const TemporalOptions& options) {
  Forget(PythonCallbackOf<TemporalIteration>(options));
  ForgetCallbackErrors(options.inner);
}

void RaiseCallbackErrors(const IlqrOptions& options) {
  Raise(PythonCallbackOf<IlqrIteration>(options));
}

// The outer callback's error first: it is the one that stopped the solve, if both raised.
void RaiseCallbackErrors(const TemporalOptions& options) {
  Raise(PythonCallbackOf<TemporalIteration>(options));
  RaiseCallbackErrors(options.inner);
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
