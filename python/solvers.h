// The solvers as Python sees them: HybridIlqr and TemporalOptimizer with the thread and GIL
// policy of a solve (binding_support.h's SolveScope).
#ifndef MULTIPHASE_PYTHON_SOLVERS_H_
#define MULTIPHASE_PYTHON_SOLVERS_H_

#include <atomic>
#include <memory>

#include "hybrid/ilqr.h"
#include "python/binding_support.h"
#include "python/python_dynamics.h"
#include "temporal/temporal_optimizer.h"

namespace multiphase {
namespace python {

// A Python object held by C++ in a std::function, which the solvers copy, also without the
// GIL: the copies share it, and the last one releases it with the GIL held.
using SharedObject = std::shared_ptr<py::object>;
inline SharedObject ShareObject(py::object object) {
  return SharedObject(new py::object(std::move(object)), [](py::object* held) {
    py::gil_scoped_acquire gil;
    delete held;
  });
}
// `value` if it is callable, else a TypeError naming the field.
py::object CheckCallable(py::object value, const char* field);
std::string TypeName(py::handle value);

// The progress lines through Python. A Python log_sink (e.g. logging.getLogger("x").info) is
// called with the GIL; what it raises is reported as unraisable (as logging reports a failing
// handler) and the solve goes on: an exception cannot cross the C++ solver.
struct PythonLogSink {
  SharedObject function;
  void operator()(const std::string& line) const;
};
// With log_to_stderr and no log_sink, the lines go to Python's sys.stderr, looked up at each
// line (so that a notebook's stream and pytest's capture get them), not to the C++ stderr,
// which bypasses both.
void WriteToPythonStderr(const std::string& line);
IlqrOptions LogThroughPython(IlqrOptions options);
TemporalOptions LogThroughPython(TemporalOptions options);

// Binds `log_sink` on an Options class: None or a callable taking one line (a str).
template <class Options>
void DefLogSink(py::class_<Options>& cls, const char* doc) {
  cls.def_property(
      "log_sink",
      [](const Options& o) -> py::object {
        if (const auto* sink = o.log_sink.template target<PythonLogSink>()) return *sink->function;
        return py::none();  // none, or the default one to sys.stderr
      },
      [](Options& o, py::object value) {
        o.log_sink = value.is_none()
                         ? LogSink()
                         : LogSink(PythonLogSink{ShareObject(CheckCallable(value, "log_sink"))});
      },
      doc);
}

// An iteration callback (IlqrOptions::callback, TemporalOptions::callback) from a Python
// callable, called with the GIL: None or a CallbackReturn back. What it raises, or another
// return value, stops the solve as kAbort and is re-raised once the solve has returned
// (RaiseCallbackErrors): an exception cannot cross the C++ solver (nor Ceres, whose L-BFGS
// calls the outer records).
template <class Iteration>
struct PythonIterationCallback {
  struct State {
    SharedObject function;
    const char* field = "";                        // e.g. "IlqrOptions.callback"
    std::shared_ptr<py::error_already_set> error;  // what the last solve's call raised
  };
  std::shared_ptr<State> state;  // shared by the copies of the options

  CallbackReturn operator()(const Iteration& iteration) const {
    py::gil_scoped_acquire gil;
    try {
      const py::object result = (*state->function)(iteration);
      if (result.is_none()) return CallbackReturn::kContinue;
      if (py::isinstance<CallbackReturn>(result)) return result.cast<CallbackReturn>();
      PyErr_SetString(PyExc_TypeError, (std::string(state->field) + " returned a " +
                                        TypeName(result) + ": expected None or a CallbackReturn")
                                           .c_str());
      throw py::error_already_set();
    } catch (py::error_already_set& e) {
      state->error = std::make_shared<py::error_already_set>(std::move(e));
      return CallbackReturn::kAbort;
    }
  }
};

// Binds `callback` on an Options class: None or a callable taking the iteration's record.
template <class Options, class Iteration>
void DefCallback(py::class_<Options>& cls, const char* field, const char* doc) {
  using Callback = PythonIterationCallback<Iteration>;
  cls.def_property(
      "callback",
      [](const Options& o) -> py::object {
        if (const auto* callback = o.callback.template target<Callback>())
          return *callback->state->function;
        return py::none();
      },
      [field](Options& o, py::object value) {
        if (value.is_none()) {
          o.callback = nullptr;
          return;
        }
        auto state = std::make_shared<typename Callback::State>();
        state->function = ShareObject(CheckCallable(value, field));
        state->field = field;
        o.callback = Callback{std::move(state)};
      },
      doc);
}

// Before a solve: forgets what the options' Python callbacks (a TemporalOptions' own and its
// inner iLQR's) raised in an earlier one. After it: re-raises what one raised.
void ForgetCallbackErrors(const IlqrOptions& options);
void ForgetCallbackErrors(const TemporalOptions& options);
void RaiseCallbackErrors(const IlqrOptions& options);
void RaiseCallbackErrors(const TemporalOptions& options);

inline int ThreadsOf(const IlqrOptions& o) { return o.num_threads; }
inline int ThreadsOf(const TemporalOptions& o) { return o.inner.num_threads; }
inline IlqrOptions OneThread(IlqrOptions o) {
  o.num_threads = 1;
  return o;
}
inline TemporalOptions OneThread(TemporalOptions o) {
  o.inner.num_threads = 1;
  return o;
}

// The C++ solver built with the options asked for (its threads serve C++ models) and, made on
// first need, a one-thread twin for problems with a Python model: their calls need the GIL, so
// worker threads would only queue for it.
template <class Solver, class Options>
class SolverPair {
 public:
  SolverPair(const Integrator& integrator, const Options& options)
      : integrator_(integrator.Clone()),
        options_(LogThroughPython(options)),
        solver_(std::make_unique<Solver>(*integrator_, options_)) {}

  Solver& For(const HybridProblem& problem) {
    if (!HasPythonModel(problem) || ThreadsOf(options_) == 1) return *solver_;
    if (!serial_) serial_ = std::make_unique<Solver>(*integrator_, OneThread(options_));
    return *serial_;
  }
  const Options& options() const { return options_; }
  const Integrator& integrator() const { return *integrator_; }

  // Runs body(solver) for `problem`: one solve at a time, without the GIL unless a Python
  // model takes part; a KeyboardInterrupt in a Python model, or what a Python callback raised,
  // is re-raised once it has returned.
  template <class Body>
  auto Run(const HybridProblem& problem, const char* what, const Body& body) {
    BusyGuard busy(busy_, what);
    Solver& solver = For(problem);
    ForgetCallbackErrors(options_);
    auto result = RunWithPythonModels(problem, [&](bool) { return body(solver); });
    RaiseCallbackErrors(options_);
    return result;
  }

 protected:
  std::atomic<bool> busy_{false};
  std::unique_ptr<Integrator> integrator_;
  Options options_;
  std::unique_ptr<Solver> solver_, serial_;
};

class PyHybridIlqr : public SolverPair<HybridIlqr, IlqrOptions> {
 public:
  using SolverPair::SolverPair;
  // HybridIlqr::set_options on both (ValueError as there: invalid, or other num_threads).
  void set_options(const IlqrOptions& given) {
    const IlqrOptions options = LogThroughPython(given);
    solver_->set_options(options);
    if (serial_) serial_->set_options(OneThread(options));
    options_ = options;
  }
};

using PyTemporalOptimizer = SolverPair<TemporalOptimizer, TemporalOptions>;

}  // namespace python
}  // namespace multiphase

#endif  // MULTIPHASE_PYTHON_SOLVERS_H_
