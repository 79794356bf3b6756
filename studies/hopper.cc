// The hopper of the paper's Sec. IV-C (Figs. 6-7): one hopping cycle (flight, then stance)
// optimized with time optimization, as a whole (hop.complete_timeopt) and phase by phase
// (hop.ind_timeopt), on each integrator; then the feedback controllers on the event-based
// dynamics (CVODES root finding on touchdown and lift-off) for many cycles (hop.multicycle),
// and the complete controller under the paper's two pushes (hop.push, Fig. 7).
//
// Feedback designs. The paper's controller is the iLQR's own gains (one_cycle: one cycle with
// time-based switching, ending in the terminal cost). Ours, run beside it on the same nominal
// cycles: periodic event-based gains (hybrid/periodic_gains.h: the cycle's quadratic model
// repeated indefinitely, with the touchdown and lift-off events' projections), from the
// problem's own costs (periodic) and with the control weights by Bryson's rule, 1/u_max^2 from
// the ASSUMED bounds (periodic_bryson; u3's weight goes from 1e-7 to 1e-4. With docs/models.md's
// weight the linear design leans on the cheap hip stiffness: after the -250 N push its u3
// sits on the bound 0 for much of the next flight while the hip torque u1 hardly acts.) The nominal
// trajectories, and so T_1, T_f and J, are the same for all three; only the gains differ. Ids:
// hop.multicycle.* and hop.push.* for one_cycle (the paper's), hop.periodic.* and
// hop.periodic_bryson.* for ours.
//
// Extra cases, to separate what the durations do from what the gains do: the complete and the
// individual optimization at the passive durations (hop.complete_fixed, hop.ind_fixed; the
// passive flight and stance times, 0.410 s and 0.080 s, are also the paper's individual ones);
// the event-based runs with the gains scaled by 0 (open loop), 0.5 and 2; and the spectral
// radius of each design's closed-loop cycle map in its own time-based linear model.
//
// The time-indexed law on event-based dynamics. How the paper indexes
// u = u_opt(k) + L(k) (x - x_opt(k)) there is not stated. ASSUMED (docs/models.md Sec. 3): k counts
// the steps of the phase the robot is in, since the last lift-off in flight and since the last
// touchdown in stance, the last stored step held past the end of a phase (for the periodic
// designs the reference past the end is extrapolated along the nominal flow instead, which
// their event model assumes: periodic_gains.h). The controller is
// sampled at each phase's own step h_j, in phase with the event that started the phase (a
// Policy indexed by events: one event-simulator run for all the cycles), so that u is held
// exactly as in the optimization. A single sample clock at the nominal 1 ms slides against h_j =
// tau_j / n_j by up to a step per phase; the stance stiffness u4 ramps by up to 2e3 N/m per step,
// and applied that early it put rd 0.07 m/s off the optimized stance within one stance. The
// horizontal position x is left out of the deviation (its entry set to 0): no cost and no dynamics
// depend on x, so the optimal gains' x column is zero (the study reports its size), and a law that
// ignores x is the same law on every cycle wherever it starts. (x relative to the cycle's start,
// the other choice, would feed back the distance travelled since lift-off, which no cost asks for.)
//
// Time optimization: the library's Ceres L-BFGS (--temporal-method gd: the paper's descent),
// the complete case warm-started from the complete solution at the passive durations, each
// individual phase from the individual solution there.
// Inner tolerance 1e-7 (--inner-tolerance): below it CVODES's J (rtol 1e-8) is noise, and the
// iLQR would spend its last iterations on line searches that cannot succeed.
#include "models/hopper.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <map>
#include <thread>
#include <tuple>

#include "hybrid/individual.h"
#include "hybrid/periodic_gains.h"
#include "hybrid/rollout.h"
#include "integrators/integrator_factory.h"
#include "integrators/validation.h"
#include "studies/study_support.h"
#include "temporal/temporal_optimizer.h"

namespace multiphase {
namespace studies {
namespace {

using namespace hopper;

constexpr char kStudy[] = "hopper";
const char* const kStateNames[] = {"x", "y", "th", "phi", "r", "xd", "yd", "thd", "phid", "rd"};

// One optimized cycle: the problem with its durations, the trajectory and the gains per phase.
struct Cycle {
  HybridProblem problem;
  std::vector<PhaseTrajectory> phases;
  std::vector<std::vector<Matrix>> gains;
  CostBreakdown cost;
};

Cycle CycleOf(const HybridProblem& problem, const IlqrSolution& solution) {
  return {problem, solution.trajectory.phases, solution.gains, solution.trajectory.cost};
}
// The individual controller: each phase's own gains, on the stitched trajectory.
Cycle CycleOf(const IndividualSolution& ind) { return CycleOf(ind.problem, ind.combined); }

// The spectral radius of a lift-off-to-lift-off cycle map over the states that are free at
// lift-off (x advances; r = r0 and rd = 0 there).
double LiftoffRadius(const Matrix& M) {
  const int free_states[] = {kY, kTh, kPhi, kXd, kYd, kThd, kPhid};
  Matrix P(7, 7);
  for (int i = 0; i < 7; ++i)
    for (int j = 0; j < 7; ++j) P(i, j) = M(free_states[i], free_states[j]);
  return P.eigenvalues().cwiseAbs().maxCoeff();
}

// The cycle's trajectory as one Trajectory of its problem.
Trajectory TrajectoryOf(const Cycle& c) {
  Trajectory t;
  t.phases = c.phases;
  t.cost = c.cost;
  return t;
}

// The cycle's derivatives as one problem (the individual design's phases were linearized as
// separate subproblems), with the costs of `problem`: c's, or the same with other weights.
Linearization LinearizeCycle(const HybridProblem& problem, const Trajectory& trajectory,
                             TrajectoryEvaluator* evaluator) {
  Linearization linearization;
  std::string error;
  if (!evaluator->Linearize(problem, trajectory, &linearization, &error))
    throw std::runtime_error("hopper cycle linearization: " + error);
  return linearization;
}

double MaxXColumn(const Cycle& c) {
  double m = 0.0;
  for (const auto& phase : c.gains)
    for (const Matrix& L : phase) m = std::max(m, L.col(kX).cwiseAbs().maxCoeff());
  return m;
}
double MaxGain(const Cycle& c) {
  double m = 0.0;
  for (const auto& phase : c.gains)
    for (const Matrix& L : phase) m = std::max(m, L.cwiseAbs().maxCoeff());
  return m;
}

// The cycle's feedback law on the event-based dynamics, u = u_opt(k) + s L(k) (x - x_opt(k)),
// k counting the steps since the event that started the phase, the cycle repeated; s = 1 is
// the optimized law, other values are for the study's scan of what the feedback contributes
// (0: the optimized controls open loop). extrapolate: past a phase's end the reference is
// x_opt(n) + f_n (t - tau_j), along the nominal final flow, instead of docs/models.md's held
// x_opt(n-1).
Policy CyclePolicy(const Cycle& c, bool zero_x, double gain_scale, bool extrapolate) {
  PolicyOptions options;
  options.indexing = PolicyIndexing::kTimeSinceEvent;
  options.cyclic = true;
  options.past_end = extrapolate ? PastPhaseEnd::kExtrapolate : PastPhaseEnd::kHold;
  options.feedback_scale = gain_scale;
  if (zero_x) options.ignored_states = {kX};
  return Policy(c.problem, TrajectoryOf(c), c.gains, options);
}

int Touchdowns(const SimulationResult& r) {
  int count = 0;
  for (const SimulationEvent& e : r.events) count += e.transition == kHopperTouchdown;
  return count;
}

// Forward speed averaged over whole cycles (lift-off to lift-off) within [t0, t1].
double MeanSpeed(const SimulationResult& r, double t0, double t1) {
  const SimulationEvent* first = nullptr;
  const SimulationEvent* last = nullptr;
  for (const SimulationEvent& e : r.events) {
    if (e.transition != kHopperLiftoff || e.time < t0 || e.time > t1) continue;
    if (!first) first = &e;
    last = &e;
  }
  if (!first || first == last) return std::nan("");
  return (last->state_after[kX] - first->state_after[kX]) / (last->time - first->time);
}

// How far the lift-off states stray from x0 (x and r, rd excluded: x advances, r = r0 and
// rd = 0 at every lift-off): the largest |x_lo - x0| over the other states, per lift-off.
std::vector<double> LiftoffDeviations(const SimulationResult& r, const Vector& x0) {
  std::vector<double> d;
  for (const SimulationEvent& e : r.events) {
    if (e.transition != kHopperLiftoff) continue;
    Vector dx = e.state_after - x0;
    dx[kX] = dx[kR] = dx[kRd] = 0.0;
    d.push_back(dx.cwiseAbs().maxCoeff());
  }
  return d;
}

nlohmann::json RunSummary(const SimulationResult& r, const Vector& x0) {
  nlohmann::json j = {{"termination", ToString(r.termination)},
                      {"final_time", r.final_time},
                      {"hops", r.completed_cycles},
                      {"touchdowns", Touchdowns(r)},
                      {"wall_time", r.wall_time_seconds}};
  const std::vector<double> d = LiftoffDeviations(r, x0);
  if (!d.empty()) {
    j["first_liftoff_deviation"] = d.front();
    j["max_liftoff_deviation"] = *std::max_element(d.begin(), d.end());
    j["last_liftoff_deviation"] = d.back();
  }
  const double speed = MeanSpeed(r, 0.0, r.final_time);
  if (std::isfinite(speed)) j["mean_speed"] = speed;
  if (!r.message.empty()) j["message"] = r.message;
  return j;
}

// The first cycle's event times (touchdown, lift-off), beside the optimized T_1, T_f.
std::vector<double> FirstCycleEvents(const SimulationResult& r) {
  std::vector<double> t;
  for (std::size_t i = 0; i < r.events.size() && i < 2; ++i) t.push_back(r.events[i].time);
  return t;
}

// The cost's parts and the touchdown residuals of a case, as numeric ids (checkable by the
// report): <id>.J_running, .J_via, .J_terminal, .phase_running; .touchdown_y_foot,
// .touchdown_mu, .touchdown_leg_angle_deg (pre-impact, at T_1-).
void SetCycleResults(ResultFile* results, const std::string& id, const std::string& name,
                     const HopperParameters& p, const Cycle& c) {
  results->Set(id + ".J_running", name, c.cost.running);
  results->Set(id + ".J_via", name, c.cost.via);
  results->Set(id + ".J_terminal", name, c.cost.terminal);
  results->Set(id + ".phase_running", name, c.cost.phase_running);
  const Vector& x = c.phases[0].x.back();
  results->Set(id + ".touchdown_y_foot", name, HopperFootHeight(p, x.data()));
  results->Set(id + ".touchdown_mu", name, HopperMu(p, x.data()));
  results->Set(id + ".touchdown_leg_angle_deg", name, x[kTh] * 180 / kPi);
}

std::vector<std::string> SampleColumns() {
  std::vector<std::string> c = {"run", "integrator", "t", "mode"};
  for (const char* name : kStateNames) c.push_back(name);
  for (const char* name : {"u1", "u2", "u3", "u4"}) c.push_back(name);
  return c;
}
void SampleRow(CsvWriter* csv, const std::string& run, const std::string& integrator, double t,
               int mode, const Vector& x, const Vector& u) {
  std::vector<std::string> row = {run, integrator, Cell(t), std::to_string(mode)};
  for (int i = 0; i < kStates; ++i) row.push_back(Cell(x[i]));
  for (int i = 0; i < kControls; ++i) row.push_back(u.size() ? Cell(u[i]) : "nan");
  csv->Row(row);
}
void WriteSamples(CsvWriter* csv, const std::string& run, const std::string& integrator,
                  const SimulationResult& r) {
  for (const SimulationSample& s : r.samples)
    SampleRow(csv, run, integrator, s.time, s.mode, s.x, s.u);
}
// The optimized cycle (time-based switching), one row per step (u of the step it starts).
void WriteCycle(CsvWriter* csv, const std::string& case_name, const std::string& integrator,
                const Cycle& c) {
  double t0 = c.problem.initial_time;
  for (int j = 0; j < c.problem.phase_count(); ++j) {
    const PhaseTrajectory& pt = c.phases[j];
    const double h = c.problem.phases[j].step_length();
    for (std::size_t k = 0; k < pt.x.size(); ++k) {
      SampleRow(csv, case_name, integrator, t0 + k * h, j, pt.x[k],
                pt.u[std::min(k, pt.u.size() - 1)]);
    }
    t0 += c.problem.phases[j].duration;
  }
}
void WriteEvents(CsvWriter* csv, const std::string& run, const std::string& integrator,
                 const SimulationResult& r) {
  for (const SimulationEvent& e : r.events) {
    std::vector<std::string> row = {run, integrator, Cell(e.time),
                                    e.transition == kHopperTouchdown ? "touchdown" : "liftoff"};
    for (int i = 0; i < kStates; ++i) row.push_back(Cell(e.state_before[i]));
    for (int i = 0; i < kStates; ++i) row.push_back(Cell(e.state_after[i]));
    csv->Row(row);
  }
}

// What a time optimization did, whichever method ran it.
struct TimeOptReport {
  std::string method, termination;
  bool converged = false;
  int iterations = 0, inner_solves = 0, inner_iterations = 0;
  double initial_cost = 0.0, final_cost = 0.0, gradient_norm = 0.0, time = 0.0;
};

TimeOptReport Report(const TemporalSummary& s) {
  TimeOptReport r;
  r.method = ToString(s.method);
  r.termination = std::string(ToString(s.termination)) + ": " + s.message;
  r.converged = s.termination == TemporalTermination::kConvergence;
  r.iterations = s.iterations.empty() ? 0 : static_cast<int>(s.iterations.size()) - 1;
  r.inner_solves = s.num_inner_solves;
  r.inner_iterations = s.num_inner_iterations;
  r.initial_cost = s.initial_cost;
  r.final_cost = s.final_cost;
  r.gradient_norm = s.final_gradient_norm;
  r.time = s.total_time;
  if (!s.IsSolutionUsable()) r.termination = "FAILURE: " + s.message;
  return r;
}

std::string Percent(double ours, double paper) {
  char s[32];
  std::snprintf(s, sizeof s, "%+.1f%%", 100.0 * (ours - paper) / std::abs(paper));
  return s;
}
std::string Num(double v, int digits = 4) {
  char s[32];
  std::snprintf(s, sizeof s, "%.*g", digits, v);
  return s;
}

// The nominal cycles, in the order of every table of feedback designs.
constexpr int kDesignCount = 4;
const char* const kDesigns[kDesignCount] = {"complete_timeopt", "ind_timeopt", "complete_fixed",
                                            "ind_fixed"};

// A feedback design: a law for each of the nominal cycles (kDesigns' order).
struct FeedbackDesign {
  std::string name;
  std::vector<Cycle> cycles;
};

// One event-based run: a design's controller for one cycle, its gain scale, the pushes (and
// their scale) or none, and the outcome.
struct Run {
  const FeedbackDesign* design;
  int cycle;
  double gain_scale;
  bool push;
  SimulationResult result;
  double push_scale = 1.0;
};

// The paper's two pushes, both forces multiplied by `scale`.
Disturbance PaperPushes(const HopperParameters& params, double scale) {
  std::vector<ForcePulse> pulses(2);
  pulses[0] = {1.0, 0.05, (Vector(1) << 150.0 * scale).finished()};   // [PAPER]
  pulses[1] = {2.0, 0.05, (Vector(1) << -250.0 * scale).finished()};  // [PAPER]
  return MakePulseDisturbance(pulses, MakeHopperPushInputMap(params));
}

// One line of explanation on each of the paper's ids, from the numbers just computed.
void AddNotes(ResultFile* results, const std::vector<std::string>& integrators) {
  const nlohmann::json& r = results->json();
  auto value = [&](const std::string& id, const std::string& key) { return r.at(id).at(key); };
  // The integrator named first in the note: cvodes_bdf when it ran.
  std::vector<std::string> order = integrators;
  std::stable_sort(order.begin(), order.end(), [](const std::string& a, const std::string& b) {
    return a == "cvodes_bdf" && b != "cvodes_bdf";
  });
  auto per_integrator = [&](const std::function<std::string(const std::string&)>& text) {
    std::string s;
    for (const std::string& name : order) s += (s.empty() ? "" : "; ") + name + ": " + text(name);
    return s;
  };
  const std::vector<double> paper_T = PaperValue("hop.complete_timeopt.T");
  const std::vector<double> passive_T = value("hop.passive.T", "all");

  results->Set("hop.complete_timeopt.T", "note",
               per_integrator([&](const std::string& n) {
                 const std::vector<double> T = value("hop.complete_timeopt.T", n);
                 return "T_1 " + Percent(T[0], paper_T[0]) + ", T_f " + Percent(T[1], paper_T[1]) +
                        " from the paper; from the "
                        "passive start T_1 moved " +
                        Num(1e3 * (T[0] - passive_T[0]), 2) + " ms and the stance " +
                        Num(1e3 * ((T[1] - T[0]) - (passive_T[1] - passive_T[0])), 2) + " ms (to " +
                        Num(1e3 * (T[1] - T[0]), 3) + " ms against the paper's 77 ms); |dJ/dtau| " +
                        Num(value("hop.complete_timeopt.gradient_norm", n).get<double>(), 2);
               }) + "; passive gait (" +
                   Num(passive_T[0], 3) + ", " + Num(passive_T[1], 3) + ") s");

  results->Set("hop.complete_timeopt.J", "note",
               per_integrator([&](const std::string& n) {
                 const double J = value("hop.complete_timeopt.J", n);
                 auto part = [&](const char* what) {
                   return 100 *
                          value(std::string("hop.complete_timeopt.J_") + what, n).get<double>() / J;
                 };
                 return "J " + Num(J) + " = running " + Num(part("running"), 3) + "% + via " +
                        Num(part("via"), 2) + "% + terminal " + Num(part("terminal"), 3) + "%";
               }) + ". The paper's weights and robot parameters are unpublished; ours are ASSUMED "
                    "(docs/models.md Sec. 3), so "
                    "only J's make-up and the comparison with the individual case are meaningful, "
                    "not its size");

  const std::string ind_note = per_integrator([&](const std::string& n) {
    const std::vector<double> Ti = value("hop.ind_timeopt.T", n);
    const std::vector<double> fixed_costs = value("hop.ind_fixed.phase_costs", n);
    const std::vector<double> costs = value("hop.ind_timeopt.phase_costs", n);
    return "flight cost " + Num(fixed_costs[0], 2) + " at T_1 = " + Num(passive_T[0], 3) + " s, " +
           Num(costs[0], 2) + " at the optimized T_1 = " + Num(Ti[0], 3) +
           " s (touchdown leg angle " +
           Num(value("hop.ind_timeopt.touchdown_leg_angle_deg", n).get<double>(), 3) +
           " deg), and the stance from there costs " + Num(costs[1], 3);
  });
  const std::string ind_why =
      ". At the passive (= the paper's individual) durations the individual J is " +
      per_integrator(
          [&](const std::string& n) { return Num(value("hop.ind_fixed.J", n).get<double>()); }) +
      " (hop.ind_fixed.J)";
  for (const std::string id :
       {"hop.ind_timeopt.T", "hop.ind_timeopt.stance", "hop.ind_timeopt.J"}) {
    results->Set(id, "note", ind_note + ind_why);
  }

  auto hops = [&](const std::string& run, const std::string& n) {
    const auto& s = value("hop.multicycle." + run + "_run", n);
    const int count = s["hops"];
    if (s["termination"] == "time limit") {
      return std::to_string(count) + " hops, runs on for the whole " +
             Num(s["final_time"].get<double>(), 3) + " s" +
             (s.contains("mean_speed") ? " at " + Num(s["mean_speed"].get<double>(), 3) + " m/s"
                                       : "");
    }
    return "falls after " + std::to_string(count) +
           " hops (t = " + Num(s["final_time"].get<double>(), 3) + " s)";
  };
  auto radius = [&](const std::string& run, const std::string& n) {
    const std::string id = "hop.multicycle." + run + "_time_based_radius";
    return r.contains(id) && r.at(id).contains(n) ? Num(r.at(id).at(n).get<double>(), 3)
                                                  : std::string("?");
  };
  auto min_radius = [&](const std::string& run) {
    double m = std::numeric_limits<double>::infinity();
    const std::string id = "hop.multicycle." + run + "_time_based_radius";
    for (const std::string& n : order)
      if (r.contains(id) && r.at(id).contains(n)) m = std::min(m, r.at(id).at(n).get<double>());
    return m;
  };
  results->Set(
      "hop.multicycle.complete_hops", "note",
      "complete, time-optimized: " + per_integrator([&](const std::string& n) {
        return hops("complete_timeopt", n);
      }) + ". Complete at the passive durations: " +
          per_integrator([&](const std::string& n) { return hops("complete_fixed", n); }) +
          ". Unpowered: " +
          std::to_string(value("hop.multicycle.passive_hops", "simulator").get<int>()) +
          " hops. Spectral radius of the time-based closed-loop cycle map (< 1: stable): " +
          per_integrator([&](const std::string& n) { return radius("complete_timeopt", n); }) +
          (min_radius("complete_timeopt") > 1 ? ", so even repeated with time-based switching the "
                                                "one-cycle design does not stabilize its cycle"
                                              : "") +
          ". The paper: runs on stably");
  results->Set("hop.multicycle.individual_hops", "note",
               "individual, time-optimized: " +
                   per_integrator([&](const std::string& n) { return hops("ind_timeopt", n); }) +
                   " (touchdown leg angle " + per_integrator([&](const std::string& n) {
                     return Num(value("hop.ind_timeopt.touchdown_leg_angle_deg", n).get<double>(),
                                3) +
                            " deg";
                   }) +
                   "). Individual at the passive durations: " +
                   per_integrator([&](const std::string& n) { return hops("ind_fixed", n); }) +
                   ". Spectral radius of the time-based closed-loop cycle map (the design's own "
                   "model; < 1: stable): " +
                   per_integrator([&](const std::string& n) {
                     return radius("ind_fixed", n) + " individual, " + radius("complete_fixed", n) +
                            " complete, at the passive durations";
                   }) +
                   ". The paper: falls after 25");
  for (const std::string design : {"periodic", "periodic_bryson"}) {
    const std::string id = "hop." + design + ".";
    if (!r.contains(id + "hops")) continue;
    auto cases = [&](const std::string& n, const std::string& table,
                     const std::function<std::string(const nlohmann::json&)>& text) {
      std::string s;
      for (const char* c : kDesigns)
        s += (s.empty() ? "" : ", ") + std::string(c) + " " + text(value(id + table, n).at(c));
      return s;
    };
    results->Set(
        id + "complete_hops", "note",
        per_integrator([&](const std::string& n) {
          return "hops in " +
                 Num(value(id + "complete_timeopt_run", n)["final_time"].get<double>(), 3) +
                 " s: " +
                 cases(n, "hops",
                       [](const nlohmann::json& v) { return std::to_string(v.get<int>()); }) +
                 "; event-based cycle-map radius " + cases(n, "gains", [](const nlohmann::json& v) {
                   return Num(v["event_based_radius"].get<double>(), 2);
                 });
        }) + ". The same nominal cycles as hop.multicycle, other gains (the study's header)");
    results->Set(id + "push.survived", "note",
                 per_integrator([&](const std::string& n) {
                   return cases(n, "push_survived", [](const nlohmann::json& v) {
                     return v.get<bool>() ? "runs on" : "falls";
                   });
                 }) + " (pushes at 1.0 s and 2.0 s; fall times in " +
                     id + "push_<case>_run)");
  }
  if (r.contains("hop.push_scale_scan")) {
    // The margin: the largest scale up to which every scale tried is survived.
    results->Set("hop.push_scale_scan", "note",
                 per_integrator([&](const std::string& n) {
                   std::string s;
                   const nlohmann::json scan =
                       value("hop.push_scale_scan", n);  // items() must not outlive it
                   for (const auto& [design, cycles] : scan.items()) {
                     s += (s.empty() ? "" : "; ") + design + ":";
                     for (const char* c : kDesigns) {
                       std::vector<std::pair<double, bool>> outcomes;
                       for (const auto& [scale, survived] : cycles.at(c).items())
                         outcomes.push_back({std::stod(scale), survived.get<bool>()});
                       std::sort(outcomes.begin(), outcomes.end());
                       double margin = 0.0;
                       for (const auto& [scale, survived] : outcomes) {
                         if (!survived) break;
                         margin = scale;
                       }
                       s += std::string(" ") + c + " " + Num(margin, 3);
                     }
                   }
                   return s;
                 }) + " (push margin: the largest force scale up to which every scale tried, 0.25 "
                      "to 2, is survived; 0: not even 0.25)");
  }
  results->Set("hop.push.survived", "note",
               per_integrator([&](const std::string& n) {
                 const auto& s = value("hop.push.run", n);
                 const auto& f = value("hop.push.complete_fixed_run", n);
                 auto outcome = [](const nlohmann::json& run) {
                   return run["termination"] == "time limit"
                              ? std::string("runs on")
                              : "falls at t = " + Num(run["final_time"].get<double>(), 3) + " s";
                 };
                 return "time-optimized controller " + outcome(s) + "; at the passive durations " +
                        outcome(f);
               }) + " (pushes at 1.0 s and 2.0 s)");
}

int Main(int argc, char** argv) {
  namespace po = boost::program_options;
  double multicycle_time = 60.0, push_time = 6.0;
  double sim_rtol = 1e-10, sim_atol = 1e-12;
  double inner_tolerance = 1e-7, learning_rate = 1e-4;
  std::string method = "lbfgs";
  bool keep_x = false, no_gain_scan = false;
  double terminal_weight_scale = 1.0;
  po::options_description extra("Hopper options");
  extra.add_options()("multicycle-time",
                      po::value<double>(&multicycle_time)->default_value(multicycle_time),
                      "length of the multi-cycle runs (s); they end earlier at a fall")(
      "push-time", po::value<double>(&push_time)->default_value(push_time),
      "length of the push runs (s); Fig. 7 shows 0-6 s")(
      "sim-rtol", po::value<double>(&sim_rtol)->default_value(sim_rtol),
      "relative tolerance of the event simulator (CVODES Adams with root finding)")(
      "sim-atol", po::value<double>(&sim_atol)->default_value(sim_atol),
      "absolute tolerance of the event simulator")(
      "temporal-method", po::value<std::string>(&method)->default_value(method),
      "time optimization: lbfgs (Ceres L-BFGS) or gd (the paper's descent (28))")(
      "learning-rate", po::value<double>(&learning_rate)->default_value(learning_rate),
      "eta of the paper's descent (28), for --temporal-method gd")(
      "inner-tolerance", po::value<double>(&inner_tolerance)->default_value(inner_tolerance),
      "iLQR function and expected-reduction tolerance of every solve (CVODES's J carries noise of "
      "about 1e-7 at the default --rtol, below which line searches only fail)")(
      "terminal-weight-scale", po::value<double>(&terminal_weight_scale)->default_value(1.0),
      "multiplies the ASSUMED periodicity weight Q_Tf (a sensitivity study of that value)")(
      "no-gain-scan", po::bool_switch(&no_gain_scan),
      "skip the scans: runs with the one-cycle gains scaled by 0, 0.5 and 2, push runs with the "
      "forces scaled")(
      "feedback-on-x", po::bool_switch(&keep_x),
      "keep the absolute x in the feedback deviation (by default its entry is set to 0)");
  StudyOptions options;
  if (!ParseStudyOptions(argc, argv, kStudy, {"euler", "cvodes_bdf"}, &extra, &options)) return 0;
  if (method != "lbfgs" && method != "gd") {
    throw std::invalid_argument("--temporal-method '" + method + "': expected lbfgs or gd");
  }
  for (const auto& [what, v] :
       {std::pair<const char*, double>{"--multicycle-time", multicycle_time},
        {"--push-time", push_time},
        {"--inner-tolerance", inner_tolerance}}) {
    if (!(v > 0) || !std::isfinite(v))
      throw std::invalid_argument(std::string(what) + " = " + FormatNumber(v) + ": must be > 0");
  }

  const HopperParameters params;
  HopperTaskParameters task;
  if (options.dt > 0) task.dt = options.dt;
  if (!(terminal_weight_scale >= 0) || !std::isfinite(terminal_weight_scale)) {
    throw std::invalid_argument("--terminal-weight-scale = " + FormatNumber(terminal_weight_scale) +
                                ": must be >= 0");
  }
  task.Q_Tf *= terminal_weight_scale;
  if (options.quick) {  // the test suite's sizes: 98 steps a cycle, short runs
    task.dt = 5e-3;
    multicycle_time = std::min(multicycle_time, 4.0);
    push_time = std::min(push_time, 3.0);
    no_gain_scan = true;
  }
  const auto study_start = std::chrono::steady_clock::now();

  ResultFile results(kStudy);
  Progress(kStudy, "passive initial condition (xd0 = 2 m/s, th0 = -6 deg), step " +
                       FormatNumber(task.dt) + " s");
  const HopperInitialCondition ic = ComputePassiveInitialCondition(params, task);
  const HybridProblem problem = MakeHopperProblem(params, task, ic);
  results.Set("hop.passive.k_h", "all", ic.k_h);
  results.Set("hop.passive.k_r", "all", ic.k_r);
  results.Set("hop.passive.T", "all",
              std::vector<double>{ic.flight_time, ic.flight_time + ic.stance_time});
  results.Set("hop.step", "all", task.dt);
  results.Set("hop.steps", "all",
              std::vector<int>{problem.phases[0].steps, problem.phases[1].steps});

  EventSimulatorOptions sim_options;
  sim_options.rtol = sim_rtol;
  sim_options.atol = sim_atol;
  sim_options.sample_interval = 0.01;
  sim_options.record_event_samples = true;  // every phase's first sample in the figures' data
  const FallPredicate fall = MakeHopperFallPredicate();
  {  // The unpowered gait from the same lift-off state, for reference: one hold of u.
    EventSimulatorOptions o = sim_options;
    o.max_time = o.control_interval = multicycle_time;
    const Vector u = ic.nominal_control();
    const SimulationResult passive = MakeHopperSimulator(params, o).Simulate(
        kHopperFlight, ic.state, [u](int, double, const Vector&) { return u; }, {}, fall);
    results.Set("hop.multicycle.passive_hops", "simulator", passive.completed_cycles);
    results.Set("hop.multicycle.passive_run", "simulator", RunSummary(passive, ic.state));
    Progress(kStudy, "unpowered: " + passive.BriefReport());
  }

  const std::string csv_path = options.out_dir + "/fig7_hopper.csv";
  const std::string cycle_path = options.out_dir + "/hopper_cycle.csv";
  const std::string events_path = options.out_dir + "/hopper_events.csv";
  auto csv = std::make_unique<CsvWriter>(csv_path, SampleColumns());
  auto cycle_csv = std::make_unique<CsvWriter>(cycle_path, SampleColumns());
  std::vector<std::string> event_columns = {"run", "integrator", "t", "event"};
  for (const char* when : {"before_", "after_"})
    for (const char* name : kStateNames) event_columns.push_back(std::string(when) + name);
  auto events_csv = std::make_unique<CsvWriter>(events_path, event_columns);

  const Disturbance pushes = PaperPushes(params, 1.0);

  std::map<std::string, nlohmann::json> design_tables;  // per integrator
  for (const std::string& name : options.integrators) {
    const auto integrator_start = std::chrono::steady_clock::now();
    auto integrator = MakeIntegrator(name, options.integrator_options);
    IlqrOptions ilqr = StudyIlqrOptions(options);
    ilqr.function_tolerance = ilqr.expected_reduction_tolerance = inner_tolerance;
    TemporalOptions temporal;
    temporal.method = method == "gd" ? TemporalMethod::kGradientDescent : TemporalMethod::kLbfgs;
    temporal.learning_rate = learning_rate;
    temporal.inner = ilqr;
    temporal.log_to_stderr = options.verbose;
    if (options.quick) temporal.max_iterations = 4;

    // Complete, at the passive durations; then with time optimization from there.
    Progress(kStudy, name + ": complete cycle at the passive durations");
    HybridIlqr solver(*integrator, ilqr);
    IlqrSolution fixed;
    const IlqrSummary fs = solver.Solve(problem, nullptr, &fixed);
    if (!fs.IsSolutionUsable())
      throw std::runtime_error(name + " complete, fixed durations: " + fs.BriefReport());
    const Cycle complete_fixed = CycleOf(problem, fixed);
    results.Set("hop.complete_fixed.T", name, ToJson(problem.switch_times()));
    results.Set("hop.complete_fixed.J", name, fixed.cost());
    SetCycleResults(&results, "hop.complete_fixed", name, params, complete_fixed);
    results.Set("hop.complete_fixed.iterations", name, fs.iterations.size());
    results.Set("hop.complete_fixed.wall_time", name, fs.total_time);

    Progress(kStudy, name + ": complete cycle, time optimization (" + method + ")");
    TemporalOptimizer optimizer(*integrator, temporal);
    TemporalSolution timed;
    const Controls fixed_controls = fixed.trajectory.controls();
    const TimeOptReport cs = Report(optimizer.Solve(problem, &fixed_controls, &timed));
    Progress(kStudy, "  " + cs.termination + ": J " + FormatNumber(cs.initial_cost) + " -> " +
                         FormatNumber(cs.final_cost) + ", |dJ/dtau| " +
                         FormatNumber(cs.gradient_norm) + ", " + std::to_string(cs.iterations) +
                         " iterations, " + std::to_string(cs.inner_solves) + " inner solves, " +
                         std::to_string(cs.inner_iterations) + " iLQR iterations, " +
                         FormatNumber(cs.time) + " s");
    if (timed.solution.trajectory.phases.empty())
      throw std::runtime_error(name + " complete: " + cs.termination);
    const Cycle complete = CycleOf(timed.problem, timed.solution);
    const std::string c_id = "hop.complete_timeopt";
    results.Set(c_id + ".T", name, ToJson(timed.problem.switch_times()));
    results.Set(c_id + ".J", name, timed.solution.cost());
    SetCycleResults(&results, c_id, name, params, complete);
    results.Set(c_id + ".gradient_norm", name, cs.gradient_norm);
    results.Set(c_id + ".outer_iterations", name, cs.iterations);
    results.Set(c_id + ".inner_solves", name, cs.inner_solves);
    results.Set(c_id + ".inner_iterations", name, cs.inner_iterations);
    results.Set(c_id + ".wall_time", name, cs.time + fs.total_time);
    results.Set(c_id + ".termination", name, cs.method + ": " + cs.termination);
    if (!options
             .quick) {  // what kind of point it is: d2J*/dtau2 by differences of the exact gradient
      const CurvatureReport curvature = AnalyzeCurvature(optimizer, timed);
      results.Set(c_id + ".curvature", name, curvature.classification);
      results.Set(c_id + ".hessian_eigenvalues", name, ToJson(curvature.eigenvalues));
      // How far the stationary point is, by a Newton step (s): the measure of convergence that
      // does not depend on J's scale.
      const Vector newton = curvature.hessian.ldlt().solve(timed.gradient.duration);
      results.Set(c_id + ".newton_step", name, ToJson(newton));
    }

    // Individual: flight, then stance from its end mapped through the touchdown; at the
    // passive durations, then with each phase's duration optimized, warm-started from there.
    Progress(kStudy, name + ": individual (flight, then stance) at the passive durations");
    const IndividualSolution ind_fixed = SolveIndividually(problem, solver);
    if (!ind_fixed.IsSolutionUsable())
      throw std::runtime_error(name + ": individual optimization failed: " + ind_fixed.message);
    const Cycle individual_fixed = CycleOf(ind_fixed);
    results.Set("hop.ind_fixed.T", name, ToJson(problem.switch_times()));
    results.Set("hop.ind_fixed.J", name, ind_fixed.cost());
    results.Set("hop.ind_fixed.phase_costs", name, ind_fixed.phase_costs);
    SetCycleResults(&results, "hop.ind_fixed", name, params, individual_fixed);

    Progress(kStudy, name + ": individual, time optimization of each phase (" + method + ")");
    std::vector<TemporalSummary> phase_summaries;
    const Controls ind_fixed_controls = ind_fixed.combined.trajectory.controls();
    const IndividualSolution ind = SolveIndividuallyWithTimeOptimization(
        problem, optimizer, &phase_summaries, &ind_fixed_controls);
    std::vector<TimeOptReport> phase_reports;
    for (const TemporalSummary& s : phase_summaries) phase_reports.push_back(Report(s));
    if (!ind.IsSolutionUsable())
      throw std::runtime_error(name + ": individual time optimization failed: " + ind.message);
    const Cycle individual = CycleOf(ind);
    const Vector Ti = ind.problem.switch_times();
    const std::string i_id = "hop.ind_timeopt";
    results.Set(i_id + ".T", name, ToJson(Ti));
    results.Set(i_id + ".stance", name, Ti[1] - Ti[0]);
    results.Set(i_id + ".J", name, ind.cost());
    results.Set(i_id + ".phase_costs", name, ind.phase_costs);
    SetCycleResults(&results, i_id, name, params, individual);
    nlohmann::json gradients = nlohmann::json::array(), iterations = nlohmann::json::array(),
                   terminations = nlohmann::json::array();
    double ind_time = 0.0;
    for (const TimeOptReport& r : phase_reports) {
      gradients.push_back(r.gradient_norm);
      iterations.push_back(r.iterations);
      terminations.push_back(r.method + ": " + r.termination);
      ind_time += r.time;
    }
    results.Set(i_id + ".gradient_norm", name, gradients);
    results.Set(i_id + ".outer_iterations", name, iterations);
    results.Set(i_id + ".termination", name, terminations);
    results.Set(i_id + ".wall_time", name, ind_time);
    Progress(kStudy, "  complete T = " + FormatVector(timed.problem.switch_times()) +
                         ", J = " + FormatNumber(timed.solution.cost()) + "; individual T = " +
                         FormatVector(Ti) + ", J = " + FormatNumber(ind.cost()));

    // The feedback designs on the four nominal cycles (kDesigns' order): the iLQR's own gains
    // (one_cycle, the paper's controller), and periodic event-based gains with the problem's
    // control weights (periodic) or with Bryson's (periodic_bryson).
    const std::vector<const Cycle*> one_cycle = {&complete, &individual, &complete_fixed,
                                                 &individual_fixed};
    std::vector<FeedbackDesign> designs = {
        {"one_cycle", {}}, {"periodic", {}}, {"periodic_bryson", {}}};
    const Eigen::Vector4d bryson = HopperBrysonWeights(task);
    // Per design, per cycle: "gains" (periodic designs), "hops", "ran_on", "push_survived".
    nlohmann::json& tables = design_tables[name];
    for (int d = 0; d < kDesignCount; ++d) {
      const Cycle& c = *one_cycle[d];
      designs[0].cycles.push_back(c);
      const Trajectory trajectory = TrajectoryOf(c);
      const CycleEvents events = MakeCycleEvents(c.problem, trajectory, kHopperLiftoff);
      const Linearization own = LinearizeCycle(c.problem, trajectory, &solver.evaluator());
      // The one-cycle gains' lift-off-to-lift-off map in the time-based model they were designed
      // in (< 1: they stabilize the cycle repeated with switches at their instants), and in the
      // event-based one.
      const CycleEvents time_based = events.TimeBased();
      const std::string id = "hop.multicycle." + std::string(kDesigns[d]);
      const double time_radius =
          LiftoffRadius(ClosedLoopCycleMap(c.problem, trajectory, own, time_based, c.gains));
      results.Set(id + "_time_based_radius", name, time_radius);
      results.Set(id + "_event_based_radius", name,
                  LiftoffRadius(ClosedLoopCycleMap(c.problem, trajectory, own, events, c.gains)));
      Progress(kStudy, "  one-cycle gains, " + std::string(kDesigns[d]) +
                           ": time-based cycle map radius " + FormatNumber(time_radius));
      for (FeedbackDesign* design : {&designs[1], &designs[2]}) {
        HybridProblem feedback_problem = c.problem;
        const bool reweighted = design == &designs[2];
        if (reweighted) {
          for (Phase& phase : feedback_problem.phases)
            phase.running_cost = MakeHopperControlCost(bryson);
        }
        const Linearization linearization =
            reweighted ? LinearizeCycle(feedback_problem, trajectory, &solver.evaluator()) : own;
        Cycle p = c;
        Policy periodic;
        const PeriodicGainSummary summary = ComputePeriodicGains(
            feedback_problem, trajectory, linearization, events, {}, &periodic);
        p.gains = periodic.gains();
        const double radius = LiftoffRadius(
            ClosedLoopCycleMap(c.problem, trajectory, linearization, events, p.gains));
        tables[design->name]["gains"][kDesigns[d]] = {{"converged", summary.converged},
                                                      {"cycles", summary.cycles},
                                                      {"event_based_radius", radius},
                                                      {"max_gain", MaxGain(p)}};
        Progress(kStudy, "  " + design->name + " gains, " + kDesigns[d] + ": " +
                             summary.BriefReport() + "; event-based cycle map radius " +
                             FormatNumber(radius));
        design->cycles.push_back(std::move(p));
      }
    }

    // The controllers on the event-based dynamics, two runs at a time: every design and cycle
    // for 60 s and under the pushes; the one-cycle gains scaled, for what the feedback does.
    std::vector<Run> runs;
    for (const FeedbackDesign& design : designs)
      for (int d = 0; d < kDesignCount; ++d)
        for (const bool push : {false, true}) runs.push_back({&design, d, 1.0, push, {}});
    const std::vector<double> push_scales = {0.25, 0.5, 0.75, 1.25, 1.5, 2.0};
    if (!no_gain_scan) {
      for (const int d : {0, 2, 3})
        for (const double scale : {0.0, 0.5, 2.0})
          runs.push_back({&designs[0], d, scale, false, {}});
      // How far from the edge the push outcomes are: both forces scaled.
      for (const FeedbackDesign& design : designs)
        for (int d = 0; d < kDesignCount; ++d)
          for (const double scale : push_scales) runs.push_back({&design, d, 1.0, true, {}, scale});
    }
    Progress(kStudy, name + ": " + std::to_string(runs.size()) + " event-based runs (" +
                         FormatNumber(multicycle_time) + " s, pushes " + FormatNumber(push_time) +
                         " s)");
    std::atomic<std::size_t> next{0};
    auto worker = [&] {
      for (std::size_t i; (i = next++) < runs.size();) {
        Run& run = runs[i];
        const Cycle& cycle = run.design->cycles[run.cycle];
        // The periodic gains assume a late event keeps the nominal control (periodic_gains.h).
        const Policy policy =
            CyclePolicy(cycle, !keep_x, run.gain_scale, run.design->name != "one_cycle");
        EventSimulatorOptions o = sim_options;
        if (run.push && run.push_scale == 1.0) o.sample_interval = 0.0;  // the figure's resolution
        o.max_time = run.push ? push_time : multicycle_time;
        run.result = EventSimulator(cycle.problem.system, o)
                         .Simulate(ic.state, policy,
                                   !run.push               ? Disturbance{}
                                   : run.push_scale == 1.0 ? pushes
                                                           : PaperPushes(params, run.push_scale),
                                   fall);
      }
    };
    if (options.threads >= 2) {
      std::thread second(worker);
      worker();
      second.join();
    } else {
      worker();
    }
    nlohmann::json scan = nlohmann::json::object(), push_scan = nlohmann::json::object();
    for (const Run& run : runs) {
      const std::string design = kDesigns[run.cycle];
      if (run.push) {
        push_scan[run.design->name][design][Num(run.push_scale)] =
            run.result.termination == SimulationTermination::kTimeLimit;
        if (run.push_scale != 1.0) continue;
      }
      const Cycle& cycle = run.design->cycles[run.cycle];
      const bool paper = run.design->name == "one_cycle";
      if (run.gain_scale != 1.0) {
        scan[design][Num(run.gain_scale)] = run.result.completed_cycles;
        continue;
      }
      const bool ran_on = run.result.termination == SimulationTermination::kTimeLimit;
      nlohmann::json& table = tables[run.design->name];
      if (run.push) {
        table["push_survived"][design] = ran_on;
      } else {
        table["hops"][design] = run.result.completed_cycles;
        table["ran_on"][design] = ran_on;
      }
      // File labels: the one-cycle runs keep their names; the others carry their design's.
      const std::string label =
          (paper ? "" : run.design->name + "_") + (run.push ? "push_" : "multicycle_") + design;
      Progress(kStudy, "  " + label + ": " + run.result.BriefReport());
      WriteEvents(events_csv.get(), label, name, run.result);
      if (run.push && (run.cycle == 0 || run.cycle == 2))
        WriteSamples(csv.get(), label, name, run.result);
      if (!paper) {
        const std::string id = "hop." + run.design->name + ".";
        results.Set(id + (run.push ? "push_" : "") + design + "_run", name,
                    RunSummary(run.result, ic.state));
        continue;
      }
      if (run.push) {
        if (run.cycle != 0 && run.cycle != 2) continue;
        const SimulationResult& push = run.result;
        const std::string prefix = run.cycle == 0 ? "hop.push." : "hop.push.complete_fixed_";
        results.Set(prefix + "survived", name, ran_on);
        results.Set(prefix + "run", name, RunSummary(push, ic.state));
        results.Set(prefix + "final_time", name, push.final_time);
        const double before = MeanSpeed(push, 0.0, 1.0),
                     after = MeanSpeed(push, push_time - 2.0, push_time);
        if (std::isfinite(before)) results.Set(prefix + "mean_speed_before", name, before);
        if (std::isfinite(after)) results.Set(prefix + "mean_speed_last_2s", name, after);
        continue;
      }
      const std::string id = "hop.multicycle." + design;
      results.Set(id + "_run", name, RunSummary(run.result, ic.state));
      results.Set(id + "_first_events", name, FirstCycleEvents(run.result));
      results.Set(id + "_final_time", name,
                  run.result.final_time);  // the fall time, or the run's length
      results.Set(id + "_hops", name, run.result.completed_cycles);
      results.Set(id + "_max_gain", name, MaxGain(cycle));
      results.Set(id + "_gain_x_column", name, MaxXColumn(cycle));  // 0: x is not fed back
    }
    if (!no_gain_scan) {
      results.Set("hop.push_scale_scan", name, push_scan);
      Progress(kStudy, "  push runs with both forces scaled (true: runs on): " + push_scan.dump());
    }
    if (!scan.empty()) {
      results.Set("hop.multicycle.gain_scan_hops", name, scan);
      Progress(kStudy, "  hops with the gains scaled by 0, 0.5, 2: " + scan.dump());
    }
    results.Set("hop.multicycle.complete_hops", name, runs[0].result.completed_cycles);
    results.Set("hop.multicycle.individual_hops", name, runs[2].result.completed_cycles);
    for (const FeedbackDesign* design : {&designs[1], &designs[2]}) {
      const std::string id = "hop." + design->name + ".";
      const nlohmann::json& t = tables[design->name];
      for (const char* table : {"gains", "hops", "push_survived"})
        results.Set(id + table, name, t[table]);
      results.Set(id + "complete_hops", name, t["hops"]["complete_timeopt"]);
      results.Set(id + "individual_hops", name, t["hops"]["ind_timeopt"]);
      results.Set(id + "push.survived", name, t["push_survived"]["complete_timeopt"]);
    }
    WriteSamples(csv.get(), "multicycle_complete_timeopt", name, runs[0].result);
    WriteSamples(csv.get(), "multicycle_ind_timeopt", name, runs[2].result);
    WriteCycle(cycle_csv.get(), "complete_timeopt", name, complete);
    WriteCycle(cycle_csv.get(), "ind_timeopt", name, individual);
    WriteCycle(cycle_csv.get(), "complete_fixed", name, complete_fixed);
    WriteCycle(cycle_csv.get(), "ind_fixed", name, individual_fixed);
    results.Set(
        "hop.wall_time", name,
        std::chrono::duration<double>(std::chrono::steady_clock::now() - integrator_start).count());
  }
  csv->Commit();  // written before the plots read them
  cycle_csv->Commit();
  events_csv->Commit();

  const std::string png = options.out_dir + "/fig7_hopper.png";
  const std::string strip = options.out_dir + "/fig7_hopper_strip.png";
  const std::string periodic_png = options.out_dir + "/fig7_hopper_periodic_bryson.png";
  const std::string periodic_strip = options.out_dir + "/fig7_hopper_periodic_bryson_strip.png";
  if (options.plots) {  // --no-plots: no figure is drawn, so none is named
    results.Set("fig7.hopper", "figure", png);
    results.Set("fig7.hopper", "strip", strip);
    results.Set("fig7.hopper", "periodic_bryson_figure", periodic_png);
    results.Set("fig7.hopper", "periodic_bryson_strip", periodic_strip);
  }
  results.Set("fig7.hopper", "data", csv_path);
  results.Set("fig7.hopper", "events", events_path);
  results.Set("fig7.hopper", "cycles", cycle_path);
  AddNotes(&results, options.integrators);
  results.Set(
      "hop.wall_time", "total",
      std::chrono::duration<double>(std::chrono::steady_clock::now() - study_start).count());
  results.Set("hop.terminal_weight_scale", "all", terminal_weight_scale);
  results.Write(options.out);  // a variant's ids are renamed when merged (studies/manifest.json)
  if (options.plots) {
    RunPlotScript("fig7_hopper.py", {csv_path, events_path, png, strip});
    RunPlotScript("fig7_hopper.py",
                  {csv_path, events_path, periodic_png, periodic_strip, "periodic_bryson",
                   "periodic event-based gains, Bryson weights (ours)"});
  }

  const nlohmann::json& r = results.json();
  std::printf("\nHopper (Sec. IV-C), step %g s; event-based runs %g s\n", task.dt, multicycle_time);
  std::printf("%-13s %-22s %-20s %9s | %-16s | %-16s | %-16s\n", "", "", "", "", "one-cycle gains",
              "periodic", "periodic, Bryson");
  std::printf("%-13s %-22s %-20s %9s | %-16s | %-16s | %-16s\n", "integrator", "case",
              "(T_1, T_f) [s]", "J", "hops  push", "hops  push", "hops  push");
  for (const std::string& name : options.integrators) {
    for (int d = 0; d < kDesignCount; ++d) {
      const char* const labels[] = {"complete, time opt.", "individual, time opt.",
                                    "complete, passive T", "individual, passive T"};
      const char* const ids[] = {"hop.complete_timeopt", "hop.ind_timeopt", "hop.complete_fixed",
                                 "hop.ind_fixed"};
      const std::vector<double> T = r.at(std::string(ids[d]) + ".T").at(name);
      char Ts[48];
      std::snprintf(Ts, sizeof Ts, "(%.4f, %.4f)", T[0], T[1]);
      std::printf("%-13s %-22s %-20s %9.4g", name.c_str(), labels[d], Ts,
                  r.at(std::string(ids[d]) + ".J").at(name).get<double>());
      for (const char* design : {"one_cycle", "periodic", "periodic_bryson"}) {
        const nlohmann::json& t = design_tables[name][design];
        std::printf(" | %4d%-2s %-9s", t["hops"][kDesigns[d]].get<int>(),
                    t["ran_on"][kDesigns[d]].get<bool>() ? "+" : "",
                    t["push_survived"][kDesigns[d]].get<bool>() ? "survives" : "falls");
      }
      std::printf("\n");
    }
  }
  std::printf(
      "(+: still running at the end; paper: complete (0.410, 0.487) J 1.624 runs on, survives the "
      "pushes; "
      "individual (0.410, 0.490) J 1.686, falls after 25 hops)\nwritten: %s\n",
      options.out.c_str());
  return 0;
}

}  // namespace
}  // namespace studies
}  // namespace multiphase

int main(int argc, char** argv) {
  return multiphase::studies::RunStudy(multiphase::studies::Main, argc, argv);
}
