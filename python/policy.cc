// hybrid/ (policy.h, periodic_gains.h): the feedback Policy and its options, the periodic
// event-based gains of a cycle.
#include "hybrid/policy.h"

#include <utility>

#include "hybrid/periodic_gains.h"
#include "python/binding_support.h"

namespace multiphase {
namespace python {

void BindPolicy(py::module_& m) {
  py::enum_<PolicyIndexing>(m, "PolicyIndexing", "What time into a phase means (policy.h).")
      .value(MULTIPHASE_ENUM_VALUE(PolicyIndexing, kTimeInPhase))
      .value(MULTIPHASE_ENUM_VALUE(PolicyIndexing, kTimeSinceEvent));
  py::enum_<PastPhaseEnd>(m, "PastPhaseEnd", "The reference past a phase's end (policy.h).")
      .value(MULTIPHASE_ENUM_VALUE(PastPhaseEnd, kHold))
      .value(MULTIPHASE_ENUM_VALUE(PastPhaseEnd, kExtrapolate));

  py::class_<PolicyOptions> options(m, "PolicyOptions",
                                    "How a Policy is indexed and run; each field in policy.h.");
  options.def_readwrite(MULTIPHASE_FIELD(PolicyOptions, indexing))
      .def_readwrite(MULTIPHASE_FIELD(PolicyOptions, past_end))
      .def_readwrite(MULTIPHASE_FIELD(PolicyOptions, cyclic))
      .def_readwrite(MULTIPHASE_FIELD(PolicyOptions, feedback_scale))
      .def_readwrite(MULTIPHASE_FIELD(PolicyOptions, ignored_states));
  DefKeywordInit(options, std::function<void(const PolicyOptions&)>(&CheckValid<PolicyOptions>));
  DefIsValid(options);

  py::class_<Policy>(m, "Policy", R"doc(
u = u_ff,k + s L_k (x - x_ref,k), clamped into the phase's bounds (policy.h): the one feedback
policy type of the optimizer's rollouts and the EventSimulator.

Policy(problem, reference, gains, options=PolicyOptions()): `reference` a Trajectory of
`problem`, gains per phase a (n_j, m, n) array (IlqrSolution.gains); ValueError with the C++
message on sizes that do not match. IlqrSolution.make_policy(problem, options) builds the
iLQR's own.)doc")
      .def(py::init<>(), "An empty policy (no phases).")
      .def(py::init([](const HybridProblem& problem, const Trajectory& reference, py::handle gains,
                       const PolicyOptions& policy_options) {
             return Policy(problem, reference, MatricesFromPython(gains, "gains"), policy_options);
           }),
           py::arg("problem"), py::arg("reference"), py::arg("gains"),
           py::arg("options") = PolicyOptions{})
      .def("control_at_step", &Policy::ControlAtStep, py::arg("phase"), py::arg("step"),
           py::arg("x"), "u at step `step` of phase `phase`, as in a time-based rollout.")
      .def("control_at_time", &Policy::ControlAtTime, py::arg("phase"), py::arg("time_in_phase"),
           py::arg("x"), "u at time `time_in_phase` into phase `phase` (options.indexing).")
      .def_property_readonly("phase_count", &Policy::phase_count)
      .def("mode", &Policy::mode, py::arg("phase"))
      .def("steps", &Policy::steps, py::arg("phase"))
      .def("duration", &Policy::duration, py::arg("phase"))
      .def("step_length", &Policy::step_length, py::arg("phase"))
      .def("next_phase", &Policy::NextPhase, py::arg("phase"),
           "phase + 1; after the last, 0 if cyclic, else -1.")
      .def_property("options", &Policy::options, &Policy::set_options,
                    "Assigning checks them (ValueError).")
      .def(
          "feedforward",
          [](const Policy& p, int phase) {
            const std::vector<Vector>& u = p.feedforward(phase);
            return StackRows(u, u.empty() ? 0 : u.front().size());
          },
          py::arg("phase"),
          "(n_j, m): u_ff of each step, the controls the policy plays at x = x_ref (a "
          "solution's policy: its optimal controls u_opt; not IlqrSolution.update_feedforward, "
          "the iLQR's last correction).")
      .def(
          "reference",
          [](const Policy& p, int phase) {
            const std::vector<Vector>& x = p.reference(phase);
            return StackRows(x, x.empty() ? 0 : x.front().size());
          },
          py::arg("phase"), "(n_j + 1, n): x_ref of each step.")
      .def(
          "gains", [](const Policy& p) { return StackMatrices(p.gains()); },
          "Per phase a (n_j, m, n) array.")
      .def("__copy__", [](const Policy& p) { return Policy(p); })
      .def(
          "__deepcopy__", [](const Policy& p, py::dict) { return Policy(p); }, py::arg("memo"));

  py::class_<CycleEvents> events(m, "CycleEvents",
                                 "How the phases of a cycle end on event-based dynamics, and how "
                                 "it closes (periodic_gains.h).");
  events.def_readwrite("switch_guard_gradients", &CycleEvents::switch_guard_gradients)
      .def_readwrite("end_guard_gradient", &CycleEvents::end_guard_gradient)
      .def_readwrite("closure_jacobian", &CycleEvents::closure_jacobian)
      .def("time_based", &CycleEvents::TimeBased);
  DefKeywordInit(events, {});
  m.def("make_cycle_events", &MakeCycleEvents, py::arg("problem"), py::arg("cycle"),
        py::arg("closing_transition") = -1,
        "The cycle's events from the problem's system: guard gradients and the closing jump's "
        "Jacobian at the nominal cycle.");

  py::class_<PeriodicGainOptions> gain_options(m, "PeriodicGainOptions",
                                               "The periodic gains' recursion (periodic_gains.h).");
  gain_options.def_readwrite(MULTIPHASE_FIELD(PeriodicGainOptions, max_cycles))
      .def_readwrite(MULTIPHASE_FIELD(PeriodicGainOptions, tolerance))
      .def_readwrite(MULTIPHASE_FIELD(PeriodicGainOptions, bound_tolerance))
      .def_readwrite(MULTIPHASE_FIELD(PeriodicGainOptions, policy));
  DefKeywordInit(gain_options,
                 std::function<void(const PeriodicGainOptions&)>(&CheckValid<PeriodicGainOptions>));
  DefIsValid(gain_options);

  py::class_<PeriodicGainSummary>(m, "PeriodicGainSummary", "How the periodic recursion ended.")
      .def_readonly("converged", &PeriodicGainSummary::converged)
      .def_readonly("cycles", &PeriodicGainSummary::cycles)
      .def_readonly("relative_change", &PeriodicGainSummary::relative_change)
      .def_readonly("start_hessian", &PeriodicGainSummary::start_hessian)
      .def_readonly("message", &PeriodicGainSummary::message)
      .def("brief_report", &PeriodicGainSummary::BriefReport);
  m.def(
      "compute_periodic_gains",
      [](const HybridProblem& problem, const Trajectory& trajectory,
         const Linearization& linearization, const CycleEvents& cycle_events,
         const PeriodicGainOptions& gain_settings) {
        Policy policy;
        PeriodicGainSummary summary = ComputePeriodicGains(problem, trajectory, linearization,
                                                           cycle_events, gain_settings, &policy);
        return py::make_tuple(std::move(summary), std::move(policy));
      },
      py::arg("problem"), py::arg("trajectory"), py::arg("linearization"), py::arg("events"),
      py::arg("options") = PeriodicGainOptions{},
      "The periodic event-based gains of a cycle: (PeriodicGainSummary, Policy).");
  m.def(
      "closed_loop_cycle_map",
      [](const HybridProblem& problem, const Trajectory& trajectory,
         const Linearization& linearization, const CycleEvents& cycle_events, py::handle gains) {
        return ClosedLoopCycleMap(problem, trajectory, linearization, cycle_events,
                                  MatricesFromPython(gains, "gains"));
      },
      py::arg("problem"), py::arg("trajectory"), py::arg("linearization"), py::arg("events"),
      py::arg("gains"), "The linearized closed-loop map dx_0 -> dx_0 of the next cycle.");
}

}  // namespace python
}  // namespace multiphase
