// Pickling, save(path) and load(path) of the results (solutions, summaries, simulation results,
// trajectories) and of problems' numeric data. Every type goes through one state: a dict of
// plain values (numbers, strings, numpy arrays, lists, dicts) written by Visit (record_state.h),
// the same for pickle, .npz and .json, so that the three cannot disagree.
#include <pybind11/eigen.h>
#include <pybind11/eval.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <functional>
#include <map>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "hybrid/event_simulator.h"
#include "hybrid/guard.h"
#include "hybrid/ilqr.h"
#include "hybrid/individual.h"
#include "hybrid/jumps.h"
#include "hybrid/point_costs.h"
#include "integrators/linear_dynamics.h"
#include "python/binding_support.h"
#include "python/python_dynamics.h"
#include "python/python_parts.h"
#include "python/record_state.h"
#include "temporal/temporal_optimizer.h"

namespace multiphase {
namespace python {
namespace {

// The file formats, in Python: a state's nesting flattened into the keys of one .npz (no
// pickled objects in it, so np.load needs no allow_pickle), or JSON with arrays kept with their
// shapes. Written in Python because numpy and json are; the module is one shared library, so
// the code lives here.
constexpr const char* kFormats = R"py(
import json
import numpy as np

def _restore(kind, state):
    """Rebuilds a pickled multiphase object: what their __reduce__ names."""
    return _restore_impl(kind, state)

# pickle writes the callable by name, multiphase._restore (a pybind11 function could not be:
# its self is a capsule).
_restore.__module__ = "multiphase"

def _flatten(value, key, out):
    if value is None:
        out[key + "/!none"] = np.zeros(0)
    elif isinstance(value, dict):
        out[key + "/!dict"] = np.zeros(0)
        for k, v in value.items():
            _flatten(v, key + "/" + k, out)
    elif isinstance(value, list):
        out[key + "/!list"] = np.array(len(value))
        for i, v in enumerate(value):
            _flatten(v, key + "/" + str(i), out)
    else:
        out[key] = np.asarray(value)

def _unflatten(files):
    tree = {}
    for key, a in files.items():
        parts = key.split("/")[1:]
        node = tree
        for part in parts[:-1]:
            node = node.setdefault(part, {})
        node[parts[-1]] = a
    return _build(tree)

def _build(node):
    if isinstance(node, np.ndarray):
        if node.ndim == 0:
            return str(node) if node.dtype.kind == "U" else node.item()
        return node
    if "!none" in node:
        return None
    if "!list" in node:
        return [_build(node[str(i)]) for i in range(int(node["!list"]))]
    return {k: _build(v) for k, v in node.items() if not k.startswith("!")}

def _encode(value):
    if isinstance(value, np.ndarray):
        return {"__ndarray__": value.tolist(), "shape": list(value.shape)}
    raise TypeError(f"{type(value).__name__} is not JSON serializable")

def _decode(d):
    if "__ndarray__" in d:
        return np.array(d["__ndarray__"], dtype=float).reshape(d["shape"])
    return d

def save(path, kind, state):
    document = {"format": "multiphase", "version": 1, "type": kind, "state": state}
    path = str(path)
    if path.endswith(".json"):
        with open(path, "w") as f:
            json.dump(document, f, default=_encode)
    elif path.endswith(".npz"):
        files = {}
        _flatten(document, "", files)
        with open(path, "wb") as f:  # a file object: np.savez would append .npz to a name
            np.savez_compressed(f, **files)
    else:
        raise ValueError(f"save: path {path!r}: expected a name ending in .npz or .json")

def load(path, kind):
    path = str(path)
    if path.endswith(".json"):
        with open(path) as f:
            document = json.load(f, object_hook=_decode)
    elif path.endswith(".npz"):
        with np.load(path, allow_pickle=False) as files:
            document = _unflatten(dict(files))
    else:
        raise ValueError(f"load: path {path!r}: expected a name ending in .npz or .json")
    if not isinstance(document, dict) or document.get("format") != "multiphase":
        raise ValueError(f"load: {path!r} is not a file saved by multiphase")
    if document.get("version") != 1:
        raise ValueError(f"load: {path!r} has version {document.get('version')!r}: expected 1")
    if document.get("type") != kind:
        raise ValueError(f"load: {path!r} holds a {document.get('type')}: expected {kind}")
    return document["state"]
)py";

// A problem's numbers (initial state and time; each phase's name, mode, steps, duration, time
// cost weight, bounds and nominal control; each switch's transition) and, kept as objects,
// its system and costs.
py::dict ProblemState(const HybridProblem& p, Keep keep) {
  py::dict out;
  out["initial_state"] = py::cast(p.initial_state);
  out["initial_time"] = p.initial_time;
  py::list phases, switches;
  for (const Phase& ph : p.phases) {
    py::dict d;
    d["name"] = ph.name, d["mode"] = ph.mode, d["steps"] = ph.steps, d["duration"] = ph.duration;
    d["time_cost_weight"] = ph.time_cost_weight;
    d["control_lower"] = py::cast(ph.control_lower);
    d["control_upper"] = py::cast(ph.control_upper);
    d["nominal_control"] = py::cast(ph.nominal_control);
    if (keep == Keep::kObjects)
      d["running_cost"] = py::cast(std::const_pointer_cast<RunningCost>(ph.running_cost));
    phases.append(d);
  }
  for (const Switch& s : p.switches) {
    py::dict d;
    d["transition"] = s.transition;
    if (keep == Keep::kObjects)
      d["via_cost"] = py::cast(std::const_pointer_cast<PointCost>(s.via_cost));
    switches.append(d);
  }
  out["phases"] = phases;
  out["switches"] = switches;
  if (keep == Keep::kObjects) {
    out["system"] = py::cast(std::const_pointer_cast<HybridSystem>(p.system));
    out["terminal_cost"] = py::cast(std::const_pointer_cast<PointCost>(p.terminal_cost));
  }
  return out;
}

// The numbers of `state` onto `problem`; its objects too where the state has them. Phases and
// switches are those of the state: a `problem` given with others (counts) is refused.
void ApplyProblemState(py::handle handle, HybridProblem* problem, bool check_counts) {
  const py::dict state = handle.cast<py::dict>();
  const py::list phases = state["phases"].cast<py::list>();
  const py::list switches = state["switches"].cast<py::list>();
  if (check_counts && (static_cast<int>(py::len(phases)) != problem->phase_count() ||
                       py::len(switches) != problem->switches.size())) {
    throw std::invalid_argument("load: the saved problem has " + std::to_string(py::len(phases)) +
                                " phases and " + std::to_string(py::len(switches)) +
                                " switches; `like` has " + std::to_string(problem->phase_count()) +
                                " and " + std::to_string(problem->switches.size()));
  }
  problem->phases.resize(py::len(phases));
  problem->switches.resize(py::len(switches));
  problem->initial_state = state["initial_state"].cast<Vector>();
  problem->initial_time = state["initial_time"].cast<double>();
  for (size_t j = 0; j < py::len(phases); ++j) {
    const py::dict d = phases[j].cast<py::dict>();
    Phase& ph = problem->phases[j];
    ph.name = d["name"].cast<std::string>();
    ph.mode = d["mode"].cast<int>();
    ph.steps = d["steps"].cast<int>();
    ph.duration = d["duration"].cast<double>();
    ph.time_cost_weight = d["time_cost_weight"].cast<double>();
    ph.control_lower = d["control_lower"].cast<Vector>();
    ph.control_upper = d["control_upper"].cast<Vector>();
    ph.nominal_control = d["nominal_control"].cast<Vector>();
    if (d.contains("running_cost"))
      ph.running_cost = d["running_cost"].cast<std::shared_ptr<RunningCost>>();
  }
  for (size_t k = 0; k < py::len(switches); ++k) {
    const py::dict d = switches[k].cast<py::dict>();
    problem->switches[k].transition = d["transition"].cast<int>();
    if (d.contains("via_cost"))
      problem->switches[k].via_cost = d["via_cost"].cast<std::shared_ptr<PointCost>>();
  }
  if (state.contains("system"))
    problem->system = state["system"].cast<std::shared_ptr<HybridSystem>>();
  if (state.contains("terminal_cost"))
    problem->terminal_cost = state["terminal_cost"].cast<std::shared_ptr<PointCost>>();
}

// Whether pickle can write `object` (a problem's system and costs may hold C++ models without
// pickle support, e.g. a model of models/ or of an extension module of one's own).
bool Picklable(const py::handle& object) {
  try {
    py::module_::import("pickle").attr("dumps")(object);
    return true;
  } catch (py::error_already_set&) {
    return false;
  }
}

py::object SolutionProblemState(const IlqrSolution& s, Keep keep) {
  if (!s.problem) return py::none();
  if (keep == Keep::kObjects) {
    py::dict objects = ProblemState(*s.problem, Keep::kObjects);
    if (Picklable(objects)) return std::move(objects);
  }
  return ProblemState(*s.problem, Keep::kNumbers);
}

py::dict IlqrSolutionState(const IlqrSolution& s, Keep keep) {
  py::dict out;
  out["trajectory"] = ToState(s.trajectory);
  out["gains"] = ToState(s.gains);
  out["feedforward"] = ToState(s.feedforward);
  out["problem"] = SolutionProblemState(s, keep);
  return out;
}

// A problem from its state: complete if the state kept its objects (pickle), else its numbers
// on a copy of `like` (None: numbers only, no system or costs).
std::shared_ptr<const HybridProblem> ProblemFromState(py::handle state, const HybridProblem* like) {
  auto problem = std::make_shared<HybridProblem>(like ? *like : HybridProblem{});
  ApplyProblemState(state, problem.get(), like != nullptr);
  return problem;
}

IlqrSolution IlqrSolutionFromState(py::handle handle, const HybridProblem* like) {
  const py::dict state = handle.cast<py::dict>();
  Reader r{state, "IlqrSolution"};
  IlqrSolution s;
  r("trajectory", s.trajectory);
  r("gains", s.gains);
  r("feedforward", s.feedforward);
  // A problem whose objects were not kept (a file, or parts pickle cannot write) is attached
  // only on the numbers of a `like` (load's argument): numbers alone cannot make a policy.
  const py::object problem = state["problem"];
  if (!problem.is_none()) {
    const bool complete = problem.cast<py::dict>().contains("system");
    if (complete || like) s.problem = ProblemFromState(problem, complete ? nullptr : like);
  }
  return s;
}

py::dict TemporalSolutionState(const TemporalSolution& s, Keep keep) {
  py::dict out;
  py::dict problem = ProblemState(s.problem, keep);
  if (keep == Keep::kObjects && !Picklable(problem))
    problem = ProblemState(s.problem, Keep::kNumbers);
  out["problem"] = problem;
  out["solution"] = IlqrSolutionState(s.solution, keep);
  out["inner_summary"] = ToState(s.inner_summary);
  out["gradient"] = ToState(s.gradient);
  return out;
}

TemporalSolution TemporalSolutionFromState(py::handle handle, const HybridProblem* like) {
  const py::dict state = handle.cast<py::dict>();
  TemporalSolution s;
  const py::dict problem = state["problem"].cast<py::dict>();
  const bool complete = problem.contains("system");
  s.problem = *ProblemFromState(problem, complete ? nullptr : like);
  s.solution = IlqrSolutionFromState(state["solution"], like ? &s.problem : nullptr);
  FromState(state["inner_summary"], &s.inner_summary);
  FromState(state["gradient"], &s.gradient);
  return s;
}

py::dict IndividualSolutionState(const IndividualSolution& s, Keep keep) {
  py::dict out;
  py::dict problem = ProblemState(s.problem, keep);
  if (keep == Keep::kObjects && !Picklable(problem))
    problem = ProblemState(s.problem, Keep::kNumbers);
  out["problem"] = problem;
  py::list subproblems, phases;
  for (const HybridProblem& p : s.subproblems) subproblems.append(ProblemState(p, Keep::kNumbers));
  for (const IlqrSolution& p : s.phases) phases.append(IlqrSolutionState(p, Keep::kNumbers));
  out["subproblems"] = subproblems;
  out["phases"] = phases;
  out["summaries"] = ToState(s.summaries);
  out["phase_costs"] = ToState(s.phase_costs);
  out["combined"] = IlqrSolutionState(s.combined, keep);
  out["message"] = s.message;
  return out;
}

IndividualSolution IndividualSolutionFromState(py::handle handle, const HybridProblem* like) {
  const py::dict state = handle.cast<py::dict>();
  IndividualSolution s;
  const py::dict problem = state["problem"].cast<py::dict>();
  const bool complete = problem.contains("system");
  s.problem = *ProblemFromState(problem, complete ? nullptr : like);
  for (py::handle p : state["subproblems"].cast<py::list>())
    s.subproblems.push_back(*ProblemFromState(p, nullptr));
  for (py::handle p : state["phases"].cast<py::list>())
    s.phases.push_back(IlqrSolutionFromState(p, nullptr));
  FromState(state["summaries"], &s.summaries);
  FromState(state["phase_costs"], &s.phase_costs);
  s.combined = IlqrSolutionFromState(state["combined"], like ? &s.problem : nullptr);
  s.message = state["message"].cast<std::string>();
  return s;
}

// How each type is restored from its state: multiphase._restore(kind, state), the callable
// every __reduce__ names (a module-level function, so pickle finds it by name).
std::map<std::string, std::function<py::object(py::handle)>>& Restorers() {
  static std::map<std::string, std::function<py::object(py::handle)>> restorers;
  return restorers;
}

// __reduce__ (pickle, copy), save(path) and a static load(path[, like]) on the bound class of T.
template <class T>
void DefSaving(py::module_& m, const char* kind, std::function<py::object(const T&, Keep)> state,
               std::function<T(py::handle, const HybridProblem*)> restore, const char* load_doc) {
  py::object cls = py::type::of<T>();
  Restorers()[kind] = [restore](py::handle s) { return py::cast(restore(s, nullptr)); };
  const std::string name = kind;
  py::object formats = m.attr("_formats");
  py::setattr(cls, "__reduce__",
              py::cpp_function(
                  [m, name, state](const T& self) {
                    return py::make_tuple(m.attr("_restore"),
                                          py::make_tuple(name, state(self, Keep::kObjects)));
                  },
                  py::is_method(cls), py::name("__reduce__")));
  py::setattr(cls, "save",
              py::cpp_function(
                  [formats, name, state](const T& self, py::object path) {
                    formats.attr("save")(path, name, state(self, Keep::kNumbers));
                  },
                  py::is_method(cls), py::name("save"), py::arg("path"),
                  py::doc("Writes the numbers to `path` (.npz or .json; `load` reads them back). "
                          "Models and costs are code, not data: they are not written.")));
  py::setattr(
      cls, "load",
      py::staticmethod(py::cpp_function(
          [formats, name, restore](py::object path, std::optional<HybridProblem> like) {
            const py::object s = formats.attr("load")(path, name);
            return restore(s, like ? &*like : nullptr);
          },
          py::name("load"), py::arg("path"), py::arg("like") = py::none(), py::doc(load_doc))));
}

// What a numeric part of a model is made of, for pickle (the models of models/ and of
// extension modules have no such support: pickle refuses them, naming their type).
template <class T, class State>
void DefPartPickle(const char* kind, State state,
                   std::function<std::shared_ptr<T>(py::tuple)> restore) {
  py::object cls = py::type::of<T>();
  Restorers()[kind] = [restore](py::handle s) { return py::cast(restore(s.cast<py::tuple>())); };
  const std::string name = kind;
  py::setattr(cls, "__reduce__",
              py::cpp_function(
                  [name, state](const T& self) {
                    return py::make_tuple(py::module_::import("multiphase").attr("_restore"),
                                          py::make_tuple(name, state(self)));
                  },
                  py::is_method(cls), py::name("__reduce__")));
}

void DefPartsPickle() {
  DefPartPickle<LinearDynamics>(
      "LinearDynamics", [](const LinearDynamics& d) { return py::make_tuple(d.A(), d.B(), d.c()); },
      [](py::tuple t) {
        return std::make_shared<LinearDynamics>(t[0].cast<Matrix>(), t[1].cast<Matrix>(),
                                                t[2].cast<Vector>());
      });
  DefPartPickle<QuadraticRunningCost>(
      "QuadraticRunningCost",
      [](const QuadraticRunningCost& c) {
        return py::make_tuple(c.Q(), c.x_ref(), c.R(), c.u_ref());
      },
      [](py::tuple t) {
        return std::make_shared<QuadraticRunningCost>(t[0].cast<Matrix>(), t[1].cast<Vector>(),
                                                      t[2].cast<Matrix>(), t[3].cast<Vector>());
      });
  DefPartPickle<QuadraticPointCost>(
      "QuadraticPointCost",
      [](const QuadraticPointCost& c) { return py::make_tuple(c.Q(), c.target()); },
      [](py::tuple t) {
        return std::make_shared<QuadraticPointCost>(t[0].cast<Matrix>(), t[1].cast<Vector>());
      });
  DefPartPickle<AffineJump>(
      "AffineJump", [](const AffineJump& j) { return py::make_tuple(j.Gamma(), j.gamma()); },
      [](py::tuple t) {
        return std::make_shared<AffineJump>(t[0].cast<Matrix>(), t[1].cast<Vector>());
      });
  DefPartPickle<AffineGuard>(
      "AffineGuard", [](const AffineGuard& g) { return py::make_tuple(g.a(), g.b()); },
      [](py::tuple t) {
        return std::make_shared<AffineGuard>(t[0].cast<Vector>(), t[1].cast<double>());
      });
  // The Python parts: their callables, which pickle writes by name (module-level functions;
  // a lambda or a closure is refused by pickle itself).
  DefPartPickle<PythonDynamics>(
      "PythonDynamics",
      [](const PythonDynamics& d) {
        return py::make_tuple(d.f(), d.state_size(), d.control_size(), d.jacobian());
      },
      [](py::tuple t) {
        return std::make_shared<PythonDynamics>(t[0], t[1].cast<int>(), t[2].cast<int>(), t[3]);
      });
  DefPartPickle<PythonRunningCost>(
      "PythonRunningCost",
      [](const PythonRunningCost& c) {
        return py::make_tuple(c.l(), c.state_size(), c.control_size(), c.gradient(), c.hessian());
      },
      [](py::tuple t) {
        return std::make_shared<PythonRunningCost>(t[0], t[1].cast<int>(), t[2].cast<int>(), t[3],
                                                   t[4]);
      });
  DefPartPickle<PythonPointCost>(
      "PythonPointCost",
      [](const PythonPointCost& c) {
        return py::make_tuple(c.phi(), c.state_size(), c.gradient(), c.hessian());
      },
      [](py::tuple t) {
        return std::make_shared<PythonPointCost>(t[0], t[1].cast<int>(), t[2], t[3]);
      });
  DefPartPickle<PythonJump>(
      "PythonJump",
      [](const PythonJump& j) {
        return py::make_tuple(j.delta(), j.input_size(), j.jacobian(), j.output_size());
      },
      [](py::tuple t) {
        return std::make_shared<PythonJump>(t[0], t[1].cast<int>(), t[2], t[3].cast<int>());
      });
  DefPartPickle<PythonGuard>(
      "PythonGuard",
      [](const PythonGuard& g) { return py::make_tuple(g.g(), g.state_size(), g.gradient()); },
      [](py::tuple t) { return std::make_shared<PythonGuard>(t[0], t[1].cast<int>(), t[2]); });
  // A system: its modes and transitions, each part pickled in turn.
  DefPartPickle<HybridSystem>(
      "HybridSystem",
      [](const HybridSystem& s) {
        py::list modes, transitions;
        for (const Mode& mode : s.modes) {
          modes.append(py::make_tuple(mode.name, std::const_pointer_cast<Dynamics>(mode.dynamics)));
        }
        for (const Transition& t : s.transitions) {
          transitions.append(
              py::make_tuple(t.name, t.from_mode, t.to_mode,
                             std::const_pointer_cast<Guard>(t.guard), static_cast<int>(t.direction),
                             std::const_pointer_cast<JumpMap>(t.jump), t.completes_cycle));
        }
        return py::make_tuple(modes, transitions);
      },
      [](py::tuple state) {
        auto system = std::make_shared<HybridSystem>();
        for (py::handle mode : state[0].cast<py::list>()) {
          const py::tuple m = mode.cast<py::tuple>();
          system->AddMode(m[0].cast<std::string>(), m[1].cast<std::shared_ptr<Dynamics>>());
        }
        for (py::handle transition : state[1].cast<py::list>()) {
          const py::tuple t = transition.cast<py::tuple>();
          Transition tr;
          tr.name = t[0].cast<std::string>();
          tr.from_mode = t[1].cast<int>();
          tr.to_mode = t[2].cast<int>();
          tr.guard = t[3].cast<std::shared_ptr<Guard>>();
          tr.direction = static_cast<CrossingDirection>(t[4].cast<int>());
          tr.jump = t[5].cast<std::shared_ptr<JumpMap>>();
          tr.completes_cycle = t[6].cast<bool>();
          system->transitions.push_back(std::move(tr));
        }
        return system;
      });
}

template <class T>
std::function<py::object(const T&, Keep)> RecordState() {
  return [](const T& value, Keep) { return ToState(value); };
}
template <class T>
std::function<T(py::handle, const HybridProblem*)> RecordRestore() {
  return [](py::handle state, const HybridProblem*) {
    T value;
    FromState(state, &value);
    return value;
  };
}

}  // namespace

void BindSaving(py::module_& m) {
  py::object formats = py::module_::import("types").attr("ModuleType")("multiphase._formats");
  formats.attr("_restore_impl") = py::cpp_function([](const std::string& kind, py::handle state) {
    const auto it = Restorers().find(kind);
    if (it == Restorers().end()) {
      throw std::invalid_argument("_restore: unknown type '" + kind + "'");
    }
    return it->second(state);
  });
  py::exec(kFormats, formats.attr("__dict__"));
  m.attr("_formats") = formats;
  m.attr("_restore") = formats.attr("_restore");

  const char* with_like =
      "Reads what save() wrote. The problem's numbers were saved, not its system and costs: "
      "pass `like` (the problem as your code builds it, same phases and switches) to attach "
      "them to the numbers saved, so that make_policy() works; without it the result has no "
      "problem. ValueError on a file of another type or format.";
  DefSaving<IlqrSolution>(
      m, "IlqrSolution",
      [](const IlqrSolution& s, Keep keep) -> py::object { return IlqrSolutionState(s, keep); },
      IlqrSolutionFromState, with_like);
  DefSaving<TemporalSolution>(
      m, "TemporalSolution",
      [](const TemporalSolution& s, Keep keep) -> py::object {
        return TemporalSolutionState(s, keep);
      },
      TemporalSolutionFromState,
      "Reads what save() wrote: `problem` gets the saved numbers, on a copy of `like` (its "
      "system and costs) if given, else without system and costs.");
  DefSaving<IndividualSolution>(
      m, "IndividualSolution",
      [](const IndividualSolution& s, Keep keep) -> py::object {
        return IndividualSolutionState(s, keep);
      },
      IndividualSolutionFromState, "Reads what save() wrote; `like` as for IlqrSolution.load.");
  DefSaving<HybridProblem>(
      m, "HybridProblem",
      [](const HybridProblem& p, Keep keep) -> py::object {
        py::dict state = ProblemState(p, keep);
        return std::move(state);  // pickle refuses parts without pickle support, naming them
      },
      [](py::handle state, const HybridProblem* like) { return *ProblemFromState(state, like); },
      "Reads the numbers save() wrote (initial state and time; each phase's mode, steps, "
      "duration, time cost weight, bounds and nominal control; each switch's transition) onto a "
      "copy of `like`, which supplies the system and costs (same phases and switches), or "
      "without system and costs.");
  const char* plain = "Reads what save() wrote (every field). `like` is ignored.";
  DefSaving<IlqrSummary>(m, "IlqrSummary", RecordState<IlqrSummary>(), RecordRestore<IlqrSummary>(),
                         plain);
  DefSaving<TemporalSummary>(m, "TemporalSummary", RecordState<TemporalSummary>(),
                             RecordRestore<TemporalSummary>(), plain);
  DefSaving<SimulationResult>(m, "SimulationResult", RecordState<SimulationResult>(),
                              RecordRestore<SimulationResult>(), plain);
  DefSaving<Trajectory>(m, "Trajectory", RecordState<Trajectory>(), RecordRestore<Trajectory>(),
                        plain);
  DefPartsPickle();
}

}  // namespace python
}  // namespace multiphase
