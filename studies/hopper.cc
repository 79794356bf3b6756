// The hopper of the paper's Sec. IV-C (Figs. 6-7): one hopping cycle (flight, then stance)
// optimized with time optimization, as a whole (hop.complete_timeopt) and phase by phase
// (hop.ind_timeopt), and at the passive durations (hop.complete_fixed, hop.ind_fixed: 0.410 s
// and 0.080 s, also the paper's individual ones), on each integrator; then, on the event-based
// dynamics, the feedback designs of models/hopper_analysis.h on each cycle for many cycles
// (hop.multicycle) and under the paper's two pushes (hop.push, Fig. 7): the paper's one-cycle
// gains (ids hop.multicycle.*, hop.push.*) and our periodic ones (hop.periodic.*,
// hop.periodic_bryson.*), with scans of the gains (0: open loop, 0.5, 2) and of the pushes.
//
// Time optimization: the library's Ceres L-BFGS (--temporal-method gd: the paper's descent),
// the complete case warm-started from the complete solution at the passive durations, each
// individual phase from the individual solution there. The solver settings are the model's
// (HopperSolverSettings, models/hopper.h; --inner-tolerance and --learning-rate change them).
// The notes on the ids are written by the report (studies/hopper_notes.py).
#include "models/hopper.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>

#include "hybrid/cycle_design.h"
#include "hybrid/policy_batch.h"
#include "hybrid/rollout.h"
#include "integrators/integrator_factory.h"
#include "integrators/validation.h"
#include "models/hopper_analysis.h"
#include "studies/study_support.h"
#include "temporal/method_comparison.h"
#include "temporal/temporal_optimizer.h"

namespace multiphase {
namespace studies {
namespace {

using namespace hopper;

constexpr char kStudy[] = "hopper";
const std::vector<std::string> kStateNames = {"x",  "y",  "th",  "phi",  "r",
                                              "xd", "yd", "thd", "phid", "rd"};
const std::vector<std::string> kEventNames = {"touchdown", "liftoff"};  // by HopperTransition
// The nominal cycles, in the order of every table of feedback designs.
const char* const kCases[] = {"complete_timeopt", "ind_timeopt", "complete_fixed", "ind_fixed"};
const HopperFeedback kDesigns[] = {HopperFeedback::kOneCycle, HopperFeedback::kPeriodic,
                                   HopperFeedback::kPeriodicBryson};

struct HopperStudyOptions {
  StudyOptions common;
  double multicycle_time = 60.0, push_time = 6.0;
  double sim_rtol = 1e-10, sim_atol = 1e-12;
  HopperSolverSettings solver;  // the command line's defaults
  std::string method = "lbfgs";
  bool feed_back_x = false, no_gain_scan = false;
  double terminal_weight_scale = 1.0;
};

// False after --help. Throws std::invalid_argument on bad values.
bool ParseHopperOptions(int argc, char** argv, HopperStudyOptions* o) {
  namespace po = boost::program_options;
  IlqrOptions& ilqr = o->solver.ilqr;
  double inner_tolerance = ilqr.function_tolerance;
  po::options_description extra("Hopper options");
  extra.add_options()("multicycle-time",
                      po::value<double>(&o->multicycle_time)->default_value(o->multicycle_time),
                      "length of the multi-cycle runs (s); they end earlier at a fall")(
      "push-time", po::value<double>(&o->push_time)->default_value(o->push_time),
      "length of the push runs (s); Fig. 7 shows 0-6 s")(
      "sim-rtol", po::value<double>(&o->sim_rtol)->default_value(o->sim_rtol),
      "relative tolerance of the event simulator (CVODES Adams with root finding)")(
      "sim-atol", po::value<double>(&o->sim_atol)->default_value(o->sim_atol),
      "absolute tolerance of the event simulator")(
      "temporal-method", po::value<std::string>(&o->method)->default_value(o->method),
      "time optimization: lbfgs (Ceres L-BFGS) or gd (the paper's descent (28))")(
      "learning-rate",
      po::value<double>(&o->solver.temporal.learning_rate)
          ->default_value(o->solver.temporal.learning_rate),
      "eta of the paper's descent (28), for --temporal-method gd")(
      "inner-tolerance", po::value<double>(&inner_tolerance)->default_value(inner_tolerance),
      "iLQR function and expected-reduction tolerance of every solve (CVODES's J carries noise of "
      "about 1e-7 at the default --rtol, below which line searches only fail)")(
      "terminal-weight-scale", po::value<double>(&o->terminal_weight_scale)->default_value(1.0),
      "multiplies the ASSUMED periodicity weight Q_Tf (a sensitivity study of that value)")(
      "no-gain-scan", po::bool_switch(&o->no_gain_scan),
      "skip the scans: runs with the one-cycle gains scaled by 0, 0.5 and 2, push runs with the "
      "forces scaled")(
      "feedback-on-x", po::bool_switch(&o->feed_back_x),
      "keep the absolute x in the feedback deviation (by default its entry is set to 0)");
  if (!ParseStudyOptions(argc, argv, kStudy, {"euler", "cvodes_bdf"}, &extra, &o->common)) {
    return false;
  }
  if (o->method != "lbfgs" && o->method != "gd") {
    throw std::invalid_argument("--temporal-method '" + o->method + "': expected lbfgs or gd");
  }
  RequirePositive("--multicycle-time", o->multicycle_time);
  RequirePositive("--push-time", o->push_time);
  RequirePositive("--inner-tolerance", inner_tolerance);
  ilqr.function_tolerance = ilqr.expected_reduction_tolerance = inner_tolerance;
  ilqr = StudyIlqrOptions(o->common, ilqr);
  o->solver.temporal.method =
      o->method == "gd" ? TemporalMethod::kGradientDescent : TemporalMethod::kLbfgs;
  RequireNonNegative("--terminal-weight-scale", o->terminal_weight_scale);
  if (o->common.quick) {  // the test suite's sizes: 98 steps a cycle, short runs
    o->multicycle_time = std::min(o->multicycle_time, 4.0);
    o->push_time = std::min(o->push_time, 3.0);
    o->no_gain_scan = true;
  }
  return true;
}

nlohmann::json RunSummary(const SimulationResult& r, const Vector& x0) {
  const HopperRunMetrics m = MeasureHopperRun(r, x0);
  nlohmann::json j = {{"termination", ToString(r.termination)},
                      {"final_time", r.final_time},
                      {"hops", m.hops},
                      {"touchdowns", m.touchdowns},
                      {"wall_time", r.wall_time_seconds}};
  const std::vector<double>& d = m.liftoff_deviations;
  if (!d.empty()) {
    j["first_liftoff_deviation"] = d.front();
    j["max_liftoff_deviation"] = *std::max_element(d.begin(), d.end());
    j["last_liftoff_deviation"] = d.back();
  }
  if (std::isfinite(m.mean_speed)) j["mean_speed"] = m.mean_speed;
  if (!r.message.empty()) j["message"] = r.message;
  return j;
}

// A case's instants, its cost and the cost's parts, and the touchdown residuals (pre-impact,
// at T_1-).
void SetCycleResults(ResultFile* results, const std::string& id, const std::string& name,
                     const HopperParameters& p, const NominalCycle& c) {
  const CostBreakdown& cost = c.trajectory.cost;
  results->Set(id + ".T", name, ToJson(c.problem.switch_times()));
  results->Set(id + ".J", name, cost.total());
  results->Set(id + ".J_running", name, cost.running);
  results->Set(id + ".J_via", name, cost.via);
  results->Set(id + ".J_terminal", name, cost.terminal);
  results->Set(id + ".phase_running", name, cost.phase_running);
  const Vector& x = c.trajectory.phases[0].x.back();
  results->Set(id + ".touchdown_y_foot", name, HopperFootHeight(p, x.data()));
  results->Set(id + ".touchdown_mu", name, HopperMu(p, x.data()));
  results->Set(id + ".touchdown_leg_angle_deg", name, x[kTh] * 180 / kPi);
}

void WriteSamples(CsvWriter* csv, const std::string& run, const std::string& integrator,
                  const SimulationResult& r) {
  WriteSimulationSamples(csv, run, integrator, r, kControls);
}

// What a time optimization did, whichever method ran it.
int OuterIterations(const TemporalSummary& s) {
  return s.iterations.empty() ? 0 : static_cast<int>(s.iterations.size()) - 1;
}
std::string Termination(const TemporalSummary& s) {
  return std::string(ToString(s.method)) + ": " +
         (s.IsSolutionUsable() ? std::string(ToString(s.termination)) + ": " + s.message
                               : "FAILURE: " + s.message);
}

NominalCycle CycleOf(const HybridProblem& problem, const IlqrSolution& solution) {
  return {problem, solution.trajectory, solution.gains};
}

// The prefix of every id of a run's results: the paper's one-cycle runs under the paper's names
// (hop.multicycle.<case>_*, and under the pushes hop.push.* for the complete time-optimized
// cycle, hop.push.complete_fixed_* for the passive one; the other cases' push runs have no
// ids), ours under their design's (hop.<design>.[push_]<case>_*).
std::string RunIdPrefix(HopperFeedback design, const std::string& c, bool push) {
  if (design != HopperFeedback::kOneCycle) {
    return "hop." + ToString(design) + "." + (push ? "push_" : "") + c + "_";
  }
  if (!push) return "hop.multicycle." + c + "_";
  if (c == "complete_timeopt") return "hop.push.";
  return c == "complete_fixed" ? "hop.push.complete_fixed_" : "";
}

// The four nominal cycles of one integrator, by case name, with their ids: the four ways of
// CompareMethods, each timed one warm-started from its fixed solution.
std::map<std::string, NominalCycle> OptimizeCycles(
    const HybridProblem& problem, const HopperStudyOptions& o, const HopperParameters& params,
    const Integrator& integrator, const TemporalOptions& temporal, ResultFile* results) {
  const std::string name = integrator.name();
  Progress(kStudy, name +
                       ": complete and individual (flight, then stance) cycles at the passive "
                       "durations, then with time optimization (" +
                       o.method + ")");
  MethodComparisonOptions ways;  // each timed way from its fixed solution
  // What kind of point the complete one is: d2J*/dtau2 by differences of the gradient.
  ways.analyze_complete_curvature = !o.common.quick;
  const MethodComparison c = CompareMethods(problem, integrator, o.solver.ilqr, temporal, ways);
  if (!c.IsSolutionUsable()) throw std::runtime_error(name + " " + c.message);
  std::map<std::string, NominalCycle> cycles;
  const IlqrSummary& fs = c.complete_fixed.summary;
  cycles["complete_fixed"] = CycleOf(problem, c.complete_fixed.solution);
  results->Set("hop.complete_fixed.iterations", name, fs.iterations.size());
  results->Set("hop.complete_fixed.wall_time", name, fs.total_time);

  const TemporalSummary& cs = c.complete_timed.summary;
  const TemporalSolution& timed = c.complete_timed.solution;
  Progress(kStudy, "  " + cs.BriefReport());
  const std::string c_id = "hop.complete_timeopt";
  results->Set(c_id + ".gradient_norm", name, cs.final_gradient_norm);
  results->Set(c_id + ".outer_iterations", name, OuterIterations(cs));
  results->Set(c_id + ".inner_solves", name, cs.num_inner_solves);
  results->Set(c_id + ".inner_iterations", name, cs.num_inner_iterations);
  results->Set(c_id + ".termination", name, Termination(cs));
  cycles["complete_timeopt"] = CycleOf(timed.problem, timed.solution);
  results->Set(c_id + ".wall_time", name, cs.total_time + fs.total_time);
  if (c.complete_timed.curvature) {
    const CurvatureReport& curvature = *c.complete_timed.curvature;
    results->Set(c_id + ".curvature", name, curvature.classification);
    results->Set(c_id + ".hessian_eigenvalues", name, ToJson(curvature.eigenvalues));
    // How far the stationary point is, by a Newton step (s): independent of J's scale.
    const Vector newton = curvature.hessian.ldlt().solve(timed.gradient.duration);
    results->Set(c_id + ".newton_step", name, ToJson(newton));
  }

  // Individual: flight, then stance from its end mapped through the touchdown.
  const IndividualSolution& ind_fixed = c.individual_fixed.solution;
  cycles["ind_fixed"] = CycleOf(ind_fixed.problem, ind_fixed.combined);
  results->Set("hop.ind_fixed.phase_costs", name, ind_fixed.phase_costs);

  const IndividualSolution& ind = c.individual_timed.solution;
  cycles["ind_timeopt"] = CycleOf(ind.problem, ind.combined);
  const Vector Ti = ind.problem.switch_times();
  const std::string i_id = "hop.ind_timeopt";
  results->Set(i_id + ".stance", name, Ti[1] - Ti[0]);
  results->Set(i_id + ".phase_costs", name, ind.phase_costs);
  nlohmann::json gradients = nlohmann::json::array(), iterations = nlohmann::json::array(),
                 terminations = nlohmann::json::array();
  double ind_time = 0.0;
  for (const TemporalSummary& s : c.individual_timed.phase_summaries) {
    gradients.push_back(s.final_gradient_norm);
    iterations.push_back(OuterIterations(s));
    terminations.push_back(Termination(s));
    ind_time += s.total_time;
  }
  results->Set(i_id + ".gradient_norm", name, gradients);
  results->Set(i_id + ".outer_iterations", name, iterations);
  results->Set(i_id + ".termination", name, terminations);
  results->Set(i_id + ".wall_time", name, ind_time);
  for (const char* case_name : kCases)
    SetCycleResults(results, "hop." + std::string(case_name), name, params, cycles.at(case_name));
  Progress(kStudy, "  complete T = " + FormatVector(timed.problem.switch_times()) +
                       ", J = " + FormatNumber(timed.solution.cost()) + "; individual T = " +
                       FormatVector(Ti) + ", J = " + FormatNumber(ind.cost()));
  return cycles;
}

// The controllers of one integrator, per design per case, with their ids; the design tables
// (hop.<design>.gains, .hops, .ran_on, .push_survived) go into *tables.
CycleControllers DesignControllers(const std::map<std::string, NominalCycle>& cycles,
                                   const HopperStudyOptions& o, const HopperTaskParameters& task,
                                   const std::string& name, TrajectoryEvaluator* evaluator,
                                   ResultFile* results, nlohmann::json* tables) {
  CycleControllers controllers;
  for (const char* c : kCases) {
    for (const HopperFeedback design : kDesigns) {
      const CycleController& k = controllers[ToString(design)][c] = DesignCycleController(
          cycles.at(c), HopperCycleDesign(design, task, o.feed_back_x), evaluator);
      if (design == HopperFeedback::kOneCycle) {
        // Its lift-off-to-lift-off map in the time-based model it was designed in (< 1: it
        // stabilizes the cycle repeated with switches at their instants), and event-based.
        const std::string id = RunIdPrefix(design, c, false);
        results->Set(id + "time_based_radius", name, k.time_based_radius);
        results->Set(id + "event_based_radius", name, k.event_based_radius);
        results->Set(id + "max_gain", name, k.max_gain);
        results->Set(id + "gain_x_column", name, k.max_gain_by_state[kX]);  // 0: x not fed back
        Progress(kStudy, "  one-cycle gains, " + std::string(c) + ": time-based cycle map radius " +
                             FormatNumber(k.time_based_radius));
        continue;
      }
      (*tables)[ToString(design)]["gains"][c] = {{"converged", k.periodic.converged},
                                                 {"cycles", k.periodic.cycles},
                                                 {"event_based_radius", k.event_based_radius},
                                                 {"max_gain", k.max_gain}};
      Progress(kStudy, "  " + ToString(design) + " gains, " + c + ": " + k.periodic.BriefReport() +
                           "; event-based cycle map radius " + FormatNumber(k.event_based_radius));
    }
  }
  return controllers;
}

std::string Num(double v) {
  char s[32];
  std::snprintf(s, sizeof s, "%.4g", v);
  return s;
}

// The ids and records of one integrator's runs. The records follow the runs' order of the
// tables: per design, per case, the multi-cycle run, then the push run.
void SetRunResults(const PolicyBatchResults& runs, const HopperRunOptions& run_options,
                   const HopperStudyOptions& o, const Vector& x0, const std::string& name,
                   ResultFile* results, nlohmann::json* tables, CsvWriter* csv,
                   CsvWriter* events_csv) {
  auto run_of = [&](HopperFeedback d, const std::string& c, const char* scenario,
                    double scale = 1.0) -> const SimulationResult& {
    return runs.at({ToString(d), c, scenario, scale});
  };
  for (const HopperFeedback d : kDesigns) {
    const std::string design = ToString(d);
    const bool paper = d == HopperFeedback::kOneCycle;
    for (const char* c : kCases) {
      for (const bool push : {false, true}) {
        const SimulationResult& r = run_of(d, c, push ? kHopperPush : kHopperMulticycle);
        const bool ran_on = r.termination == SimulationTermination::kTimeLimit;
        nlohmann::json& table = (*tables)[design];
        if (push) {
          table["push_survived"][c] = ran_on;
        } else {
          table["hops"][c] = r.completed_cycles;
          table["ran_on"][c] = ran_on;
        }
        // File labels: the one-cycle runs keep their names; the others carry their design's.
        const std::string label =
            (paper ? "" : design + "_") + (push ? "push_" : "multicycle_") + c;
        Progress(kStudy, "  " + label + ": " + r.BriefReport());
        WriteSimulationEvents(events_csv, label, name, r, kEventNames);
        const bool figure_case =
            c == std::string("complete_timeopt") || c == std::string("complete_fixed");
        if (push && figure_case) WriteSamples(csv, label, name, r);
        const std::string id = RunIdPrefix(d, c, push);
        if (id.empty()) continue;
        results->Set(id + "run", name, RunSummary(r, x0));
        if (!paper) continue;
        if (push) {
          results->Set(id + "survived", name, ran_on);
          results->Set(id + "final_time", name, r.final_time);
          const double before = HopperMeanSpeed(r, 0.0, 1.0),
                       after = HopperMeanSpeed(r, o.push_time - 2.0, o.push_time);
          if (std::isfinite(before)) results->Set(id + "mean_speed_before", name, before);
          if (std::isfinite(after)) results->Set(id + "mean_speed_last_2s", name, after);
        } else {
          std::vector<double> first_events;  // the first cycle's touchdown and lift-off times
          for (std::size_t e = 0; e < r.events.size() && e < 2; ++e)
            first_events.push_back(r.events[e].time);
          results->Set(id + "first_events", name, first_events);
          results->Set(id + "final_time", name, r.final_time);  // the fall time, or the length
          results->Set(id + "hops", name, r.completed_cycles);
        }
      }
    }
  }
  if (!o.no_gain_scan) {
    nlohmann::json gain_scan = nlohmann::json::object(), push_scan = nlohmann::json::object();
    for (const std::string& c : run_options.gain_scan_cases)
      for (const double scale : run_options.gain_scales)
        gain_scan[c][Num(scale)] =
            run_of(HopperFeedback::kOneCycle, c, kHopperMulticycle, scale).completed_cycles;
    for (const HopperFeedback d : kDesigns) {
      for (const char* c : kCases) {
        push_scan[ToString(d)][c][Num(1.0)] = (*tables)[ToString(d)]["push_survived"][c];
        for (const double scale : run_options.push_scales)
          push_scan[ToString(d)][c][Num(scale)] =
              run_of(d, c, kHopperPush, scale).termination == SimulationTermination::kTimeLimit;
      }
    }
    results->Set("hop.push_scale_scan", name, push_scan);
    results->Set("hop.multicycle.gain_scan_hops", name, gain_scan);
    Progress(kStudy, "  push runs with both forces scaled (true: runs on): " + push_scan.dump());
    Progress(kStudy, "  hops with the gains scaled by 0, 0.5, 2: " + gain_scan.dump());
  }
  const SimulationResult& complete =
      run_of(HopperFeedback::kOneCycle, "complete_timeopt", kHopperMulticycle);
  const SimulationResult& individual =
      run_of(HopperFeedback::kOneCycle, "ind_timeopt", kHopperMulticycle);
  results->Set("hop.multicycle.complete_hops", name, complete.completed_cycles);
  results->Set("hop.multicycle.individual_hops", name, individual.completed_cycles);
  for (const HopperFeedback d : {HopperFeedback::kPeriodic, HopperFeedback::kPeriodicBryson}) {
    const std::string id = "hop." + ToString(d) + ".";
    const nlohmann::json& t = (*tables)[ToString(d)];
    for (const char* table : {"gains", "hops", "push_survived"})
      results->Set(id + table, name, t[table]);
    results->Set(id + "complete_hops", name, t["hops"]["complete_timeopt"]);
    results->Set(id + "individual_hops", name, t["hops"]["ind_timeopt"]);
    results->Set(id + "push.survived", name, t["push_survived"]["complete_timeopt"]);
  }
  WriteSamples(csv, "multicycle_complete_timeopt", name, complete);
  WriteSamples(csv, "multicycle_ind_timeopt", name, individual);
}

void PrintTable(const nlohmann::json& r, const std::map<std::string, nlohmann::json>& tables,
                const HopperStudyOptions& o, double dt) {
  std::printf("\nHopper (Sec. IV-C), step %g s; event-based runs %g s\n", dt, o.multicycle_time);
  std::printf("%-13s %-22s %-20s %9s | %-16s | %-16s | %-16s\n", "", "", "", "", "one-cycle gains",
              "periodic", "periodic, Bryson");
  std::printf("%-13s %-22s %-20s %9s | %-16s | %-16s | %-16s\n", "integrator", "case",
              "(T_1, T_f) [s]", "J", "hops  push", "hops  push", "hops  push");
  const char* const labels[] = {"complete, time opt.", "individual, time opt.",
                                "complete, passive T", "individual, passive T"};
  for (const std::string& name : o.common.integrators) {
    for (int d = 0; d < 4; ++d) {
      const std::string id = std::string("hop.") + kCases[d];
      const std::vector<double> T = r.at(id + ".T").at(name);
      char Ts[48];
      std::snprintf(Ts, sizeof Ts, "(%.4f, %.4f)", T[0], T[1]);
      std::printf("%-13s %-22s %-20s %9.4g", name.c_str(), labels[d], Ts,
                  r.at(id + ".J").at(name).get<double>());
      for (const HopperFeedback design : kDesigns) {
        const nlohmann::json& t = tables.at(name).at(ToString(design));
        std::printf(" | %4d%-2s %-9s", t["hops"][kCases[d]].get<int>(),
                    t["ran_on"][kCases[d]].get<bool>() ? "+" : "",
                    t["push_survived"][kCases[d]].get<bool>() ? "survives" : "falls");
      }
      std::printf("\n");
    }
  }
  std::printf(
      "(+: still running at the end; paper: complete (0.410, 0.487) J 1.624 runs on, survives the "
      "pushes; individual (0.410, 0.490) J 1.686, falls after 25 hops)\nwritten: %s\n",
      o.common.out.c_str());
}

int Main(int argc, char** argv) {
  HopperStudyOptions o;
  if (!ParseHopperOptions(argc, argv, &o)) return 0;
  const StudyOptions& options = o.common;
  const HopperParameters params;
  HopperTaskParameters task;
  if (options.dt > 0) task.dt = options.dt;
  if (options.quick) task.dt = 5e-3;
  task.Q_Tf *= o.terminal_weight_scale;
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
  EventSimulatorOptions simulator;
  simulator.rtol = o.sim_rtol;
  simulator.atol = o.sim_atol;
  // The unpowered gait from the same lift-off state, for reference.
  const SimulationResult passive =
      SimulatePassiveHopper(problem.system, ic, simulator, o.multicycle_time);
  results.Set("hop.multicycle.passive_hops", "simulator", passive.completed_cycles);
  results.Set("hop.multicycle.passive_run", "simulator", RunSummary(passive, ic.state));
  Progress(kStudy, "unpowered: " + passive.BriefReport());

  const std::string csv_path = options.out_dir + "/fig7_hopper.csv";
  const std::string cycle_path = options.out_dir + "/hopper_cycle.csv";
  const std::string events_path = options.out_dir + "/hopper_events.csv";
  const std::vector<std::string> columns = TrajectoryColumns(kStateNames, {"u1", "u2", "u3", "u4"});
  auto csv = std::make_unique<CsvWriter>(csv_path, columns);
  auto cycle_csv = std::make_unique<CsvWriter>(cycle_path, columns);
  auto events_csv = std::make_unique<CsvWriter>(events_path, EventColumns(kStateNames));

  std::map<std::string, nlohmann::json> design_tables;  // per integrator
  for (const std::string& name : options.integrators) {
    const auto integrator_start = std::chrono::steady_clock::now();
    auto integrator = MakeIntegrator(name, options.integrator_options);
    TemporalOptions temporal = o.solver.TimeOptimization();
    temporal.log_to_stderr = options.verbose;
    if (options.quick) temporal.max_iterations = 4;

    const std::map<std::string, NominalCycle> cycles =
        OptimizeCycles(problem, o, params, *integrator, temporal, &results);
    nlohmann::json& tables = design_tables[name];
    TrajectoryEvaluator evaluator(*integrator, o.solver.ilqr.num_threads);
    const CycleControllers controllers =
        DesignControllers(cycles, o, task, name, &evaluator, &results, &tables);
    HopperRunOptions run_options;
    run_options.simulator = simulator;
    run_options.simulator.sample_interval = 0.01;
    run_options.simulator.record_event_samples = true;  // every phase's start in the figures
    run_options.multicycle_time = o.multicycle_time;
    run_options.push_time = o.push_time;
    if (!o.no_gain_scan) {
      run_options.gain_scan_cases = {"complete_timeopt", "complete_fixed", "ind_fixed"};
      run_options.gain_scales = {0.0, 0.5, 2.0};
      run_options.push_scales = {0.25, 0.5, 0.75, 1.25, 1.5, 2.0};
    }
    Progress(kStudy, name + ": event-based runs (" + FormatNumber(o.multicycle_time) +
                         " s, pushes " + FormatNumber(o.push_time) + " s)");
    const PolicyBatchResults runs = MakeHopperRuns(params, controllers, ic.state, run_options)
                                        .Simulate(problem.system, options.threads);
    SetRunResults(runs, run_options, o, ic.state, name, &results, &tables, csv.get(),
                  events_csv.get());
    for (const char* c : kCases) {
      WriteTrajectory(cycle_csv.get(), c, name, cycles.at(c).problem, cycles.at(c).trajectory);
    }
    results.Set(
        "hop.wall_time", name,
        std::chrono::duration<double>(std::chrono::steady_clock::now() - integrator_start).count());
  }
  csv->Commit();  // written before the plots read them
  cycle_csv->Commit();
  events_csv->Commit();

  std::map<std::string, std::string> figures;  // --no-plots: no figure is drawn, none named
  for (const auto& [key, file] :
       {std::pair<const char*, const char*>{"figure", "fig7_hopper.png"},
        {"strip", "fig7_hopper_strip.png"},
        {"periodic_bryson_figure", "fig7_hopper_periodic_bryson.png"},
        {"periodic_bryson_strip", "fig7_hopper_periodic_bryson_strip.png"}}) {
    figures[key] = options.out_dir + "/" + file;
    if (options.plots) results.Set("fig7.hopper", key, figures[key]);
  }
  results.Set("fig7.hopper", "data", csv_path);
  results.Set("fig7.hopper", "events", events_path);
  results.Set("fig7.hopper", "cycles", cycle_path);
  results.Set(
      "hop.wall_time", "total",
      std::chrono::duration<double>(std::chrono::steady_clock::now() - study_start).count());
  results.Set("hop.terminal_weight_scale", "all", o.terminal_weight_scale);
  results.Write(options.out);  // a variant's ids are renamed when merged (studies/manifest.json)
  if (options.plots) {
    RunPlotScript("fig7_hopper.py", {csv_path, events_path, figures["figure"], figures["strip"]});
    RunPlotScript("fig7_hopper.py", {csv_path, events_path, figures["periodic_bryson_figure"],
                                     figures["periodic_bryson_strip"], "periodic_bryson",
                                     "periodic event-based gains, Bryson weights (ours)"});
  }
  PrintTable(results.json(), design_tables, o, task.dt);
  return 0;
}

}  // namespace
}  // namespace studies
}  // namespace multiphase

int main(int argc, char** argv) {
  return multiphase::studies::RunStudy(multiphase::studies::Main, argc, argv);
}
