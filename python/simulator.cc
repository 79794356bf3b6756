// hybrid/event_simulator.h: the event-based closed-loop simulator, its options and results,
// disturbances, simulate_policies.
#include <memory>
#include <optional>
#include <utility>
#include <vector>

#include "hybrid/event_simulator.h"
#include "python/binding_support.h"
#include "python/python_dynamics.h"

namespace multiphase {
namespace python {

void BindSimulator(py::module_& m) {
  py::class_<ForcePulse> pulse(m, "ForcePulse", "A constant force on [start, start + duration).");
  pulse.def_readwrite("start", &ForcePulse::start)
      .def_readwrite("duration", &ForcePulse::duration)
      .def_readwrite("value", &ForcePulse::value);
  DefKeywordInit(pulse, {});
  py::class_<Disturbance> disturbance(m, "Disturbance",
                                      "An additive xdot term term(mode, t, x), smooth between "
                                      "its breakpoints.");
  disturbance.def_readwrite("term", &Disturbance::term)
      .def_readwrite("breakpoints", &Disturbance::breakpoints);
  DefKeywordInit(disturbance, {});
  m.def("make_pulse_disturbance", &MakePulseDisturbance, py::arg("pulses"), py::arg("input_map"));

  py::class_<EventSimulatorOptions> options(m, "EventSimulatorOptions",
                                            "The simulator's settings (event_simulator.h).");
  py::enum_<EventSimulatorOptions::Method>(options, "Method")
      .value(MULTIPHASE_ENUM_VALUE(EventSimulatorOptions::Method, kAdams))
      .value(MULTIPHASE_ENUM_VALUE(EventSimulatorOptions::Method, kBdf));
  options.def_readwrite(MULTIPHASE_FIELD(EventSimulatorOptions, method))
      .def_readwrite(MULTIPHASE_FIELD(EventSimulatorOptions, rtol))
      .def_readwrite(MULTIPHASE_FIELD(EventSimulatorOptions, atol))
      .def_readwrite(MULTIPHASE_FIELD(EventSimulatorOptions, max_time))
      .def_readwrite(MULTIPHASE_FIELD(EventSimulatorOptions, control_interval))
      .def_readwrite(MULTIPHASE_FIELD(EventSimulatorOptions, sample_interval))
      .def_readwrite(MULTIPHASE_FIELD(EventSimulatorOptions, record_event_samples))
      .def_readwrite(MULTIPHASE_FIELD(EventSimulatorOptions, max_events))
      .def_readwrite(MULTIPHASE_FIELD(EventSimulatorOptions, max_internal_steps))
      .def_readwrite(MULTIPHASE_FIELD(EventSimulatorOptions, max_step))
      .def_readwrite(MULTIPHASE_FIELD(EventSimulatorOptions, min_event_interval));
  DefKeywordInit(options, std::function<void(const EventSimulatorOptions&)>(
                              &CheckValid<EventSimulatorOptions>));
  DefIsValid(options);

  py::enum_<SimulationTermination>(m, "SimulationTermination")
      .value(MULTIPHASE_ENUM_VALUE(SimulationTermination, kTimeLimit))
      .value(MULTIPHASE_ENUM_VALUE(SimulationTermination, kFall))
      .value(MULTIPHASE_ENUM_VALUE(SimulationTermination, kEventLimit))
      .value(MULTIPHASE_ENUM_VALUE(SimulationTermination, kNumericalFailure))
      .value(MULTIPHASE_ENUM_VALUE(SimulationTermination, kZeno))
      .value(MULTIPHASE_ENUM_VALUE(SimulationTermination, kPolicyMismatch));
  py::class_<SimulationEvent>(m, "SimulationEvent")
      .def_readonly("time", &SimulationEvent::time)
      .def_readonly("transition", &SimulationEvent::transition)
      .def_readonly("from_mode", &SimulationEvent::from_mode)
      .def_readonly("to_mode", &SimulationEvent::to_mode)
      .def_readonly("state_before", &SimulationEvent::state_before)
      .def_readonly("state_after", &SimulationEvent::state_after);
  py::class_<SimulationResult>(m, "SimulationResult", "What a simulated run did.")
      .def_readonly("termination", &SimulationResult::termination)
      .def_readonly("message", &SimulationResult::message)
      .def_property_readonly(
          "events", [](const SimulationResult& r) { return Records(r.events); },
          "A list of SimulationEvent records.")
      .def_property_readonly(
          "times",
          [](const SimulationResult& r) {
            Vector t(static_cast<Eigen::Index>(r.samples.size()));
            for (size_t i = 0; i < r.samples.size(); ++i) t[Eigen::Index(i)] = r.samples[i].time;
            return t;
          },
          "The samples' times.")
      .def_property_readonly(
          "modes",
          [](const SimulationResult& r) {
            std::vector<int> modes;
            for (const SimulationSample& s : r.samples) modes.push_back(s.mode);
            return modes;
          },
          "The samples' modes.")
      .def_property_readonly(
          "states",
          [](const SimulationResult& r) {
            std::vector<Vector> x;
            for (const SimulationSample& s : r.samples) x.push_back(s.x);
            return StackRows(x, r.samples.empty() ? 0 : r.samples.front().x.size());
          },
          "(samples, n): the states at the samples.")
      .def_property_readonly(
          "controls",
          [](const SimulationResult& r) {
            std::vector<Vector> u;
            for (const SimulationSample& s : r.samples) u.push_back(s.u);
            return StackRows(u, r.samples.empty() ? 0 : r.samples.front().u.size());
          },
          "(samples, m): the control held from each sample.")
      .def_readonly("completed_cycles", &SimulationResult::completed_cycles)
      .def_readonly("final_time", &SimulationResult::final_time)
      .def_readonly("final_mode", &SimulationResult::final_mode)
      .def_readonly("final_state", &SimulationResult::final_state)
      .def_readonly("control_samples", &SimulationResult::control_samples)
      .def_readonly("internal_steps", &SimulationResult::internal_steps)
      .def_readonly("rhs_evaluations", &SimulationResult::rhs_evaluations)
      .def_readonly("wall_time_seconds", &SimulationResult::wall_time_seconds)
      .def("brief_report", &SimulationResult::BriefReport);

  py::class_<EventSimulator>(m, "EventSimulator", R"doc(
Event-based closed-loop simulation of a HybridSystem (event_simulator.h): each transition fires
when its guard crosses zero in its direction, then its jump; a zero-order-hold controller.

EventSimulator(system, options=EventSimulatorOptions()): ValueError on invalid options, an
invalid system or a transition without a guard.
simulate(initial_mode, x0, law, disturbance=None, fall=None, t0=0.0): law(mode, time_in_mode,
x) -> u, sampled every options.control_interval.
simulate(x0, policy, disturbance=None, fall=None, t0=0.0, initial_phase=0): a Policy, sampled at
the step of its current phase (policy.options.indexing decides what starts a phase).
Both run without the GIL when every mode is a C++ model (Python callables -- laws, guards,
disturbances, fall predicates -- take it for each call).)doc")
      .def(py::init([](std::shared_ptr<HybridSystem> system, const EventSimulatorOptions& o) {
             return EventSimulator(std::move(system), o);
           }),
           py::arg("system"), py::arg("options") = EventSimulatorOptions{})
      .def(
          "simulate",
          [](const EventSimulator& s, const Vector& x0, const Policy& policy,
             std::optional<Disturbance> push, const FallPredicate& fall, double t0,
             int initial_phase) {
            return RunWithPythonModels(&s.system(), [&](bool) {
              return s.Simulate(x0, policy, push.value_or(Disturbance{}), fall, t0, initial_phase);
            });
          },
          py::arg("x0"), py::arg("policy"), py::arg("disturbance") = py::none(),
          py::arg("fall") = py::none(), py::arg("t0") = 0.0, py::arg("initial_phase") = 0)
      .def(
          "simulate",
          [](const EventSimulator& s, int initial_mode, const Vector& x0,
             const EventControlLaw& law, std::optional<Disturbance> push, const FallPredicate& fall,
             double t0) {
            if (!law) throw std::invalid_argument("simulate: law is None");
            return RunWithPythonModels(&s.system(), [&](bool) {
              return s.Simulate(initial_mode, x0, law, push.value_or(Disturbance{}), fall, t0);
            });
          },
          py::arg("initial_mode"), py::arg("x0"), py::arg("law"),
          py::arg("disturbance") = py::none(), py::arg("fall") = py::none(), py::arg("t0") = 0.0)
      .def_property_readonly("system",
                             [](const EventSimulator& s) {
                               return std::const_pointer_cast<HybridSystem>(s.shared_system());
                             })
      .def_property_readonly("options", &EventSimulator::options);

  py::class_<PolicyRun> run(m, "PolicyRun",
                            "One run of simulate_policies: EventSimulator.simulate's arguments "
                            "with its own options.");
  run.def_readwrite("options", &PolicyRun::options)
      .def_readwrite("x0", &PolicyRun::x0)
      .def_readwrite("policy", &PolicyRun::policy)
      .def_readwrite("disturbance", &PolicyRun::disturbance)
      .def_readwrite("fall", &PolicyRun::fall)
      .def_readwrite("t0", &PolicyRun::t0)
      .def_readwrite("initial_phase", &PolicyRun::initial_phase);
  DefKeywordInit(run, {});
  m.def(
      "simulate_policies",
      [](std::shared_ptr<HybridSystem> system, const std::vector<PolicyRun>& runs, int threads) {
        return RunWithPythonModels(system.get(), [&](bool python_model) {
          return SimulatePolicies(system, runs, python_model ? 1 : threads);
        });
      },
      py::arg("system"), py::arg("runs"), py::arg("threads") = 1,
      "Every run on `system` on up to `threads` threads (one with a Python model), the results "
      "in the runs' order; without the GIL for C++ models.");
}

}  // namespace python
}  // namespace multiphase
