// The state of every result type the Python module saves (summaries, iterations, trajectories,
// simulation results): a dict of plain values (numbers, strings, numpy arrays, lists, dicts),
// written and read through one field list per type (Visit), so that pickle, .npz and .json
// cannot disagree (saving.cc builds on it). Internal to the Python module.
#ifndef MULTIPHASE_PYTHON_RECORD_STATE_H_
#define MULTIPHASE_PYTHON_RECORD_STATE_H_

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "core/types.h"
#include "hybrid/event_simulator.h"
#include "hybrid/ilqr.h"
#include "hybrid/trajectory.h"
#include "python/binding_support.h"
#include "temporal/duration_gradient.h"
#include "temporal/temporal_optimizer.h"

namespace multiphase {
namespace python {

// Whether a state keeps Python objects (pickle: the system, models and costs, pickled in turn)
// or only numbers (the files: what a model or a cost is stays in the code that builds it).
enum class Keep { kNumbers, kObjects };

template <class T>
struct IsVector : std::false_type {};
template <class T>
struct IsVector<std::vector<T>> : std::true_type {};

// The record types: a struct whose fields Visit lists.
template <class T>
struct IsRecord : std::false_type {};
#define MULTIPHASE_RECORD(T)                \
  template <>                               \
  struct IsRecord<T> : std::true_type {     \
    static constexpr const char* name = #T; \
  };
MULTIPHASE_RECORD(CostBreakdown)
MULTIPHASE_RECORD(PhaseTrajectory)
MULTIPHASE_RECORD(Trajectory)
MULTIPHASE_RECORD(IlqrIteration)
MULTIPHASE_RECORD(IlqrSummary)
MULTIPHASE_RECORD(TemporalIteration)
MULTIPHASE_RECORD(TemporalSummary)
MULTIPHASE_RECORD(DurationGradient)
MULTIPHASE_RECORD(SimulationEvent)
MULTIPHASE_RECORD(SimulationSample)
MULTIPHASE_RECORD(SimulationResult)
#undef MULTIPHASE_RECORD

// A list of records or of vectors: one state each.
template <class T>
struct IsNested : std::false_type {};
template <class T>
struct IsNested<std::vector<T>>
    : std::integral_constant<bool, IsRecord<T>::value || IsVector<T>::value> {};

template <class T>
py::object ToState(const T& value);
template <class T>
void FromState(py::handle state, T* value);

// Writes the fields into a dict, or reads them from one; Visit is written once per type.
struct Writer {
  py::dict out;
  template <class T>
  void operator()(const char* key, const T& value) {
    out[key] = ToState(value);
  }
};
struct Reader {
  py::dict in;
  std::string type;
  template <class T>
  void operator()(const char* key, T& value) {
    if (!in.contains(key)) {
      throw std::invalid_argument("load: " + type + " state has no field '" + key + "'");
    }
    try {
      FromState(in[key], &value);
    } catch (const py::cast_error&) {
      throw std::invalid_argument("load: " + type + " field '" + key + "' has " + ShapeOf(in[key]) +
                                  ": not what the field holds");
    }
  }
};

// A field list for both directions; `A` is Writer or Reader (const-ness cast away for the
// writer, which only reads).
template <class A>
void Visit(A& a, CostBreakdown& c) {
  a("running", c.running), a("via", c.via), a("terminal", c.terminal), a("time", c.time);
  a("phase_running", c.phase_running), a("switch_via", c.switch_via);
}
template <class A>
void Visit(A& a, PhaseTrajectory& p) {
  a("x", p.x), a("u", p.u), a("step_cost", p.step_cost);
}
template <class A>
void Visit(A& a, Trajectory& t) {
  a("phases", t.phases), a("cost", t.cost);
}
template <class A>
void Visit(A& a, IlqrIteration& i) {
  a("iteration", i.iteration), a("cost", i.cost), a("cost_change", i.cost_change);
  a("expected_reduction", i.expected_reduction), a("step_size", i.step_size);
  a("regularization", i.regularization), a("gradient_norm", i.gradient_norm);
  a("line_search_trials", i.line_search_trials), a("linearization_time", i.linearization_time);
  a("backward_time", i.backward_time), a("forward_time", i.forward_time);
}
template <class A>
void Visit(A& a, IlqrSummary& s) {
  a("termination", s.termination), a("message", s.message), a("initial_cost", s.initial_cost);
  a("final_cost", s.final_cost), a("iterations", s.iterations), a("num_rollouts", s.num_rollouts);
  a("num_failed_rollouts", s.num_failed_rollouts);
  a("num_linearizations", s.num_linearizations), a("total_time", s.total_time);
}
template <class A>
void Visit(A& a, TemporalIteration& i) {
  a("iteration", i.iteration), a("durations", i.durations), a("cost", i.cost);
  a("gradient_norm", i.gradient_norm), a("inner_solves", i.inner_solves);
  a("inner_iterations", i.inner_iterations), a("time", i.time);
}
template <class A>
void Visit(A& a, TemporalSummary& s) {
  a("method", s.method), a("termination", s.termination), a("message", s.message);
  a("initial_cost", s.initial_cost), a("final_cost", s.final_cost);
  a("initial_durations", s.initial_durations), a("final_durations", s.final_durations);
  a("final_gradient_norm", s.final_gradient_norm), a("iterations", s.iterations);
  a("num_inner_solves", s.num_inner_solves), a("num_inner_iterations", s.num_inner_iterations);
  a("num_failed_inner_solves", s.num_failed_inner_solves);
  a("num_cached_evaluations", s.num_cached_evaluations);
  a("last_inner_failure", s.last_inner_failure), a("num_restarts", s.num_restarts);
  a("num_newton_steps", s.num_newton_steps), a("total_time", s.total_time);
}
template <class A>
void Visit(A& a, DurationGradient& g) {
  a("step", g.step), a("duration", g.duration);
}
template <class A>
void Visit(A& a, SimulationEvent& e) {
  a("time", e.time), a("transition", e.transition), a("from_mode", e.from_mode);
  a("to_mode", e.to_mode), a("state_before", e.state_before), a("state_after", e.state_after);
}
template <class A>
void Visit(A& a, SimulationSample& s) {
  a("time", s.time), a("mode", s.mode), a("x", s.x), a("u", s.u);
}
template <class A>
void Visit(A& a, SimulationResult& r) {
  a("termination", r.termination), a("message", r.message), a("events", r.events);
  a("samples", r.samples), a("completed_cycles", r.completed_cycles);
  a("final_time", r.final_time), a("final_mode", r.final_mode), a("final_state", r.final_state);
  a("control_samples", r.control_samples), a("internal_steps", r.internal_steps);
  a("rhs_evaluations", r.rhs_evaluations), a("wall_time_seconds", r.wall_time_seconds);
}

// Rows of equal size as one 2-D array (the states of a phase), else a list of arrays.
inline bool EqualSizes(const std::vector<Vector>& rows) {
  for (const Vector& r : rows) {
    if (r.size() != rows.front().size()) return false;
  }
  return !rows.empty();
}

template <class T>
py::object ToState(const T& value) {
  if constexpr (IsRecord<T>::value) {
    Writer w;
    Visit(w, const_cast<T&>(value));
    return std::move(w.out);
  } else if constexpr (std::is_same_v<T, std::vector<Vector>>) {
    if (EqualSizes(value)) return py::cast(StackRows(value, value.front().size()));
    py::list out;
    for (const Vector& v : value) out.append(py::cast(v));
    return std::move(out);
  } else if constexpr (std::is_same_v<T, std::vector<std::vector<Matrix>>>) {
    return StackMatrices(value);
  } else if constexpr (IsNested<T>::value) {
    py::list out;
    for (const auto& v : value) out.append(ToState(v));
    return std::move(out);
  } else if constexpr (IsVector<T>::value) {  // numbers
    return py::cast(Vector(Eigen::Map<const Eigen::Matrix<typename T::value_type, -1, 1>>(
                               value.data(), static_cast<Eigen::Index>(value.size()))
                               .template cast<double>()));
  } else if constexpr (std::is_enum_v<T>) {
    return py::int_(static_cast<int>(value));
  } else {
    return py::cast(value);
  }
}

template <class T>
void FromState(py::handle state, T* value) {
  if constexpr (IsRecord<T>::value) {
    Reader r{state.cast<py::dict>(), IsRecord<T>::name};
    Visit(r, *value);
  } else if constexpr (std::is_same_v<T, std::vector<Vector>>) {
    if (py::isinstance<py::list>(state)) {
      *value = state.cast<std::vector<Vector>>();
    } else {
      const Array a = Array::ensure(state);
      if (!a || a.ndim() != 2) throw py::cast_error("not a 2-D array");
      *value = SplitRows(state.cast<Matrix>());
    }
  } else if constexpr (std::is_same_v<T, std::vector<std::vector<Matrix>>>) {
    *value = MatricesFromPython(state, "gains");
  } else if constexpr (IsNested<T>::value) {
    value->clear();
    for (py::handle item : state.cast<py::list>()) {
      typename T::value_type v;
      FromState(item, &v);
      value->push_back(std::move(v));
    }
  } else if constexpr (IsVector<T>::value) {
    const Vector v = state.cast<Vector>();
    value->assign(v.data(), v.data() + v.size());
  } else if constexpr (std::is_enum_v<T>) {
    *value = static_cast<T>(state.cast<int>());
  } else {
    *value = state.cast<T>();
  }
}

}  // namespace python
}  // namespace multiphase

#endif  // MULTIPHASE_PYTHON_RECORD_STATE_H_
