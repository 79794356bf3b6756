// Sec. IV-B of the paper (Figs. 4, 5): the two-link brachiating robot with a MACCEPA actuator
// swings up from hanging at rest to a bar at d1 = 0.45 m, then on to bars at d2 = 0.40,
// d3 = 0.42 and d4 = 0.44 m (each from the current handhold). Two cases, for each integrator:
//   brach.ind_fixed          individual (sequential) optimization at the paper's fixed switch
//                            times (2.0, 2.6, 3.1, 3.75);
//   brach.complete_timeopt   complete optimization of all four swings with time optimization
//                            (switch instants and T_f free; the time cost w_T T_1 is part of J).
// Reported: J and its parts, switch instants and T_f, the gripper's position error (mm) and
// speed at each bar, the peak spring tension, iterations and wall time; Fig. 4 (stick figures
// of the complete solution, joint and servo angles of both cases) and Fig. 5 (cumulative
// running cost of both cases).
//
// ASSUMED (docs/models.md Sec. 2; the paper publishes none of them): the cost weights R1, R2,
// Q_Tj = Q_Tf, w_T, the initial state (hanging at rest) and the nominal step (1 ms). They are
// the defaults of BrachiationTaskParameters and are written into the result file.
//
// Strategy (what makes the study fit in its time budget, and why; measured on this task):
//   - Euler is the baseline, at the paper's nominal step (1 ms, ASSUMED) by default (--dt).
//   - The adaptive integrators (cvodes_bdf, cvodes_adams) use a coarser control grid (10 ms by
//     default, --coarse-dt): their accuracy does not depend on the grid, but a step with
//     sensitivities costs about 1.3 ms (10 ms of motion, 8 states, 11 parameters), ten times a
//     plain step. The commands are then held for 10 ms, half the servos' time constant
//     1/alpha = 20 ms. Their tolerances default to rtol 1e-6, atol 1e-8 here unless --rtol /
//     --atol are given: J moves by 5e-6 (relative) from rtol 1e-8, the solves get 40% cheaper.
//   - First guess (ASSUMED, deterministic). Hanging at rest with zero commands is an
//     equilibrium at which the elbow torque has zero derivative with respect to both commands
//     (at a = qm1 - q2 = 0 and qm2 = 0 both the MACCEPA moment arm and the spring tension
//     vanish), so u = 0 is a stationary point of J and iLQR started there stops at once (the
//     study shows it: brach.zero_first_guess). The swing-up starts instead from a pumping
//     command qm1 = A sin(omega t), qm2 = c (A = 1 rad, omega = 5.5 rad/s, just below the rigid
//     robot's pendulum frequency of 5.8 rad/s, c = 0.8 rad of pretension); each later swing from
//     qm1 = qm1(0+) cos(pi t / tau), qm2 = qm2(0+): the lever turns from its post-grasp angle
//     to the mirrored one over the swing, the pretension is held.
//   - The individual case optimizes each swing from that guess. The complete case starts from
//     the individual solution (the sequential method of the authors' earlier work [6]) at the
//     paper's fixed times.
//   - Time optimization: the paper's gradient descent on beta (28), eta = 5e-3, by default;
//     each trial is warm-started from the last accepted solution. Ceres L-BFGS
//     (--temporal-method lbfgs) reaches the same optimum on Euler but needed 5x the iLQR
//     iterations (1741 against 334, 73 s against 10 s): its first line-search trials move the
//     durations by up to 0.15 s, and each trial warm-starts from the previous trial, so the
//     inner solves start far from their optimum.
//   - When Euler has run first, the adaptive integrators are warm-started from the Euler
//     solution of the same case resampled to their grid (each phase in normalized time, at
//     Euler's optimized durations for the complete case).
//   - iLQR and time optimization: the model's settings (BrachiationSolverSettings,
//     models/brachiation.h; --ilqr-tolerance, --ilqr-iterations, --outer-iterations,
//     --learning-rate, --min-duration change them): line search alpha in {1, 0.3, 0.09}, then
//     the regularization doubles, never below 1e-3 (the defaults, halving alpha down to 1e-4
//     and climbing from 1e-8, spent most of their rollouts on tiny steps here); stop when an
//     accepted step changes J by less than 3e-6 J. The outer loop stops at |dJ/dtau| <=
//     0.01 (1 + |J|) (about 0.05 /s at J = 4.3, i.e. about 0.15 ms from the optimum at the
//     curvature measured along tau_2, ~370 /s^2).
// The notes on the ids are written by the report (studies/brachiation_notes.py).
#include "models/brachiation.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>

#include "hybrid/individual.h"
#include "integrators/integrator_factory.h"
#include "integrators/validation.h"
#include "studies/study_support.h"
#include "temporal/method_comparison.h"
#include "temporal/temporal_optimizer.h"

namespace multiphase {
namespace studies {
namespace {

constexpr char kStudy[] = "brachiation";
using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point since) {
  return std::chrono::duration<double>(Clock::now() - since).count();
}

// What the task asks for at each bar, and the rest of the report, at one trajectory.
struct Measures {
  Vector T;  // T_1, T_2, T_3, T_f
  CostBreakdown cost;
  std::vector<double> error_mm;  // |r - r*| at each bar, mm (pre-grasp; the end)
  std::vector<double> speed;     // |rdot| there, m/s
  double peak_tension = 0.0;     // max F, N
  double max_abs_q2 = 0.0;       // rad; >= pi would put link 2 through link 1 (no joint limit)
  double bound_violation = 0.0;  // max distance of a command outside its bounds
  std::vector<int> steps;
};

Measures Measure(const BrachiationParameters& parameters, const BrachiationTaskParameters& task,
                 const HybridProblem& problem, const Trajectory& trajectory) {
  Measures m;
  m.T = problem.switch_times();
  m.cost = trajectory.cost;
  for (double error : BrachiationBarErrors(parameters, task, trajectory))
    m.error_mm.push_back(1e3 * error);
  for (int j = 0; j < problem.phase_count(); ++j) {
    const BrachiationLinkParameters& links = parameters.links(j % 2 == 0 ? 1 : 2);
    const PhaseTrajectory& pt = trajectory.phases[j];
    const Vector& x = pt.x.back();
    double rd[2];
    GripperVelocity(links, x.data(), x.data() + 2, rd);
    m.speed.push_back(std::hypot(rd[0], rd[1]));
    for (const Vector& s : pt.x) {
      m.peak_tension =
          std::max(m.peak_tension, MaccepaTension(parameters.maccepa, s[1], s[4], s[5]));
      m.max_abs_q2 = std::max(m.max_abs_q2, std::abs(s[1]));
    }
    const Phase& phase = problem.phases[j];
    for (const Vector& u : pt.u) {
      m.bound_violation = std::max(m.bound_violation, (phase.control_lower - u).maxCoeff());
      m.bound_violation = std::max(m.bound_violation, (u - phase.control_upper).maxCoeff());
    }
    m.steps.push_back(phase.steps);
  }
  return m;
}

struct CaseResult {
  HybridProblem problem;
  Trajectory trajectory;
  Measures measures;
  bool time_optimized = false;
  int outer_iterations = 0;  // of the time optimization
  int ilqr_iterations = 0;
  double wall_time = 0.0;
  double fixed_time_J = 0.0;  // complete case: J* at the durations it started from
  Vector start_durations;
  std::string termination;
};

void Store(ResultFile* results, const std::string& id, const std::string& integrator,
           const CaseResult& c) {
  const Measures& m = c.measures;
  results->Set(id + ".T", integrator, ToJson(m.T));
  results->Set(id + ".J", integrator, m.cost.total());
  results->Set(id + ".J_running", integrator, m.cost.running);
  results->Set(id + ".J_via", integrator, m.cost.via);
  results->Set(id + ".J_terminal", integrator, m.cost.terminal);
  results->Set(id + ".J_time", integrator, m.cost.time);
  results->Set(id + ".phase_running", integrator, m.cost.phase_running);
  std::vector<double> point = m.cost.switch_via;
  point.push_back(m.cost.terminal);
  results->Set(id + ".bar_costs", integrator, point);
  results->Set(id + ".gripper_error_mm", integrator, m.error_mm);
  results->Set(id + ".gripper_speed", integrator, m.speed);
  results->Set(id + ".max_gripper_error_mm", integrator,
               *std::max_element(m.error_mm.begin(), m.error_mm.end()));
  results->Set(id + ".bars_reached", integrator,
               *std::max_element(m.error_mm.begin(), m.error_mm.end()) < 10.0);
  results->Set(id + ".peak_tension", integrator, m.peak_tension);
  results->Set(id + ".max_abs_elbow_angle", integrator, m.max_abs_q2);
  results->Set(id + ".command_bound_violation", integrator, m.bound_violation);
  results->Set(id + ".steps", integrator, m.steps);
  results->Set(id + ".ilqr_iterations", integrator, c.ilqr_iterations);
  results->Set(id + ".wall_time", integrator, c.wall_time);
  results->Set(id + ".termination", integrator, c.termination);
  if (c.time_optimized) {
    results->Set(id + ".outer_iterations", integrator, c.outer_iterations);
    results->Set(id + ".J_at_start_times", integrator, c.fixed_time_J);
    results->Set(id + ".start_durations", integrator, ToJson(c.start_durations));
  }
}

// Trajectory rows for Figs. 4 and 5: world positions of the elbow and the gripper (the
// handhold of phase j is bar j, at the sum of the earlier distances), joint and servo angles,
// commands, tension and the cumulative running cost.
void WriteTrajectory(CsvWriter* csv, const std::string& case_name, const std::string& integrator,
                     const BrachiationParameters& parameters, const BrachiationTaskParameters& task,
                     const HybridProblem& problem, const Trajectory& trajectory) {
  double t0 = problem.initial_time, handhold = 0.0, cumulative = 0.0;
  for (int j = 0; j < problem.phase_count(); ++j) {
    const BrachiationLinkParameters& links = parameters.links(j % 2 == 0 ? 1 : 2);
    const PhaseTrajectory& pt = trajectory.phases[j];
    const double h = problem.phases[j].step_length();
    for (size_t k = 0; k < pt.x.size(); ++k) {
      const Vector& x = pt.x[k];
      const Vector& u = pt.u[std::min(k, pt.u.size() - 1)];
      double r[2];
      GripperPosition(links, x.data(), r);
      const double ex = handhold + links.l1 * std::sin(x[0]), ey = -links.l1 * std::cos(x[0]);
      csv->Row({case_name, integrator, std::to_string(j), Cell(t0 + k * h), Cell(x[0]), Cell(x[1]),
                Cell(x[4]), Cell(x[5]), Cell(u[0]), Cell(u[1]),
                Cell(MaccepaTension(parameters.maccepa, x[1], x[4], x[5])), Cell(cumulative),
                Cell(handhold), Cell(handhold + task.bar_distances[j]), Cell(ex), Cell(ey),
                Cell(handhold + r[0]), Cell(r[1])});
      if (k < pt.step_cost.size()) cumulative += pt.step_cost[k];
    }
    t0 += problem.phases[j].duration;
    handhold += task.bar_distances[j];
  }
}

double Number(const ResultFile& results, const std::string& id, const std::string& key) {
  return results.json().at(id).at(key).get<double>();
}

// The ratios J_ind_fixed / J_complete_timeopt, with and without the time cost w_T T_1, per
// integrator: what must hold of the ASSUMED weights (the notes on them: brachiation_notes.py).
void SetRatios(ResultFile* results, const std::vector<std::string>& integrators) {
  for (const std::string& name : integrators) {
    const double complete = Number(*results, "brach.complete_timeopt.J", name);
    const double individual = Number(*results, "brach.ind_fixed.J", name);
    const double complete_rest = complete - Number(*results, "brach.complete_timeopt.J_time", name);
    const double individual_rest = individual - Number(*results, "brach.ind_fixed.J_time", name);
    results->Set("brach.J_ratio", name, individual / complete);
    results->Set("brach.J_ratio_without_time_cost", name, individual_rest / complete_rest);
  }
}

struct BrachiationStudyOptions {
  StudyOptions common;
  double fine_dt = 0.0;  // Euler's and RK4's step (--dt, else the task's nominal step)
  double coarse_dt = 0.01;
  BrachiationSolverSettings solver;  // the command line's defaults
  BrachiationFirstGuess guess;
};

// False after --help. Throws std::invalid_argument on bad values; every option is checked
// here, before the first solve (not after the Euler run).
bool ParseBrachiationOptions(int argc, char** argv, const BrachiationTaskParameters& nominal_task,
                             BrachiationStudyOptions* o) {
  namespace po = boost::program_options;
  std::string method_name = "gradient_descent";
  BrachiationFirstGuess& guess = o->guess;
  IlqrOptions& ilqr = o->solver.ilqr;
  TemporalOptions& temporal = o->solver.temporal;
  po::options_description extra("Brachiation options");
  extra.add_options()(
      "coarse-dt", po::value<double>(&o->coarse_dt)->default_value(o->coarse_dt),
      "control step of the adaptive integrators (cvodes_*), s; --dt sets Euler's and RK4's")(
      "temporal-method", po::value<std::string>(&method_name)->default_value(method_name),
      "time optimization: gradient_descent (the paper's (28)) or lbfgs (Ceres)")(
      "learning-rate",
      po::value<double>(&temporal.learning_rate)->default_value(temporal.learning_rate),
      "eta of the paper's gradient descent on beta (28)")(
      "outer-iterations",
      po::value<int>(&temporal.max_iterations)->default_value(temporal.max_iterations),
      "iteration limit of the time optimization")(
      "ilqr-tolerance",
      po::value<double>(&ilqr.function_tolerance)->default_value(ilqr.function_tolerance),
      "iLQR stops when an accepted step changes J by less than this times J")(
      "ilqr-iterations", po::value<int>(&ilqr.max_iterations)->default_value(ilqr.max_iterations),
      "iteration limit of each iLQR solve")(
      "min-duration",
      po::value<double>(&o->solver.min_duration)->default_value(o->solver.min_duration),
      "lbfgs: lower bound on each phase duration, s")(
      "pump-amplitude",
      po::value<double>(&guess.pump_amplitude)->default_value(guess.pump_amplitude),
      "first guess: qm1 command amplitude of the swing-up, rad")(
      "pump-frequency",
      po::value<double>(&guess.pump_frequency)->default_value(guess.pump_frequency),
      "first guess: frequency of the swing-up's qm1 command, rad/s")(
      "pump-pretension",
      po::value<double>(&guess.pump_pretension)->default_value(guess.pump_pretension),
      "first guess: qm2 command during the swing-up, rad");
  StudyOptions& options = o->common;
  if (!ParseStudyOptions(argc, argv, kStudy, {"euler", "cvodes_bdf"}, &extra, &options))
    return false;
  if (method_name != "gradient_descent" && method_name != "lbfgs")
    throw std::invalid_argument("--temporal-method '" + method_name +
                                "': expected gradient_descent or lbfgs");
  temporal.method =
      method_name == "lbfgs" ? TemporalMethod::kLbfgs : TemporalMethod::kGradientDescent;
  if (!(o->coarse_dt > 0))
    throw std::invalid_argument("--coarse-dt = " + FormatNumber(o->coarse_dt) + ": must be > 0");
  RequirePositive("--learning-rate", temporal.learning_rate);
  RequireAtLeastOne("--outer-iterations", temporal.max_iterations);
  RequireNonNegative("--ilqr-tolerance", ilqr.function_tolerance);
  RequireAtLeastOne("--ilqr-iterations", ilqr.max_iterations);
  RequirePositive("--min-duration", o->solver.min_duration);
  if (temporal.method != TemporalMethod::kLbfgs && options.given.count("min-duration")) {
    throw std::invalid_argument("--min-duration = " + FormatNumber(o->solver.min_duration) +
                                ": applies only to --temporal-method lbfgs (the paper's gradient "
                                "descent takes no duration bounds)");
  }
  CheckFinite("--pump-amplitude", guess.pump_amplitude);
  CheckFinite("--pump-frequency", guess.pump_frequency);
  CheckFinite("--pump-pretension", guess.pump_pretension);

  // CVODES tolerances: this study's defaults are rtol 1e-6, atol 1e-8 unless --rtol / --atol
  // are given. Measured on this task: J changes by 5e-6 relative from rtol 1e-8 to 1e-6, while
  // the sensitivity solves (most of the study's time) get 40% cheaper.
  // --quick (the test suite): 1e-4 / 1e-6, only to keep the program from rotting.
  if (!options.rtol_given) options.integrator_options.rtol = options.quick ? 1e-4 : 1e-6;
  if (!options.atol_given) options.integrator_options.atol = options.quick ? 1e-6 : 1e-8;
  std::string error;
  if (!options.integrator_options.IsValid(&error)) throw std::invalid_argument(error);

  o->fine_dt = options.dt > 0 ? options.dt : nominal_task.step;
  if (options.quick) {
    o->fine_dt = std::max(o->fine_dt, 5e-3);
    o->coarse_dt = std::max(o->coarse_dt, 0.025);
    temporal.max_iterations = std::min(temporal.max_iterations, 2);
    ilqr.max_iterations = std::min(ilqr.max_iterations, 25);
  }
  ilqr = StudyIlqrOptions(options, ilqr);
  return true;
}

// The ASSUMED values, the CVODES tolerances and the strategy, as results (their notes:
// studies/brachiation_notes.py).
void SetSetupResults(const BrachiationStudyOptions& o, const BrachiationTaskParameters& task,
                     ResultFile* results) {
  const BrachiationFirstGuess& guess = o.guess;
  const IntegratorOptions& cvodes = o.common.integrator_options;
  nlohmann::json assumed = {{"R1", ToJson(task.R1)},
                            {"R2", task.R2},
                            {"Q_Tj", ToJson(task.via_weights)},
                            {"Q_Tf", ToJson(task.terminal_weights)},
                            {"w_T", task.time_weight},
                            {"x0", ToJson(task.initial_state)},
                            {"nominal_step", task.step},
                            {"first_guess",
                             {{"swing_up", "qm1 = A sin(omega t), qm2 = c"},
                              {"A", guess.pump_amplitude},
                              {"omega", guess.pump_frequency},
                              {"c", guess.pump_pretension},
                              {"later_swings", "qm1 = qm1(0+) cos(pi t / tau), qm2 = qm2(0+)"}}}};
  results->Set("brach.assumed", "all", assumed);
  results->Set("brach.cvodes_tolerances", "all", {{"rtol", cvodes.rtol}, {"atol", cvodes.atol}});
  const TemporalOptions& temporal = o.solver.temporal;
  const std::string strategy =
      "euler at " + FormatNumber(o.fine_dt) + " s; adaptive integrators on a " +
      FormatNumber(o.coarse_dt) +
      " s control grid, warm-started from the euler solution resampled; complete case started "
      "from the individual solution at the paper's times; time optimization by " +
      (temporal.method == TemporalMethod::kGradientDescent
           ? "the paper's gradient descent on beta (28), eta = " +
                 FormatNumber(temporal.learning_rate)
           : std::string("Ceres L-BFGS")) +
      " (free final time), alternating with warm-started iLQR";
  results->Set("brach.strategy", "all", strategy);
  // The strategy's settings as numbers: studies/brachiation_notes.py words the note from them.
  nlohmann::json settings = {{"fine_dt", o.fine_dt},
                             {"coarse_dt", o.coarse_dt},
                             {"time_optimization", ToString(temporal.method)}};
  if (temporal.method == TemporalMethod::kGradientDescent)
    settings["learning_rate"] = temporal.learning_rate;
  results->Set("brach.strategy_settings", "all", settings);
}

// The individual optimization at the paper's fixed times, swing after swing, each from the
// first guess or (warm_start) from Euler's solution of the same swing resampled; first, why a
// first guess is needed: the swing-up alone from u = 0.
CaseResult SolveIndividualFixed(const BrachiationStudyOptions& o,
                                const BrachiationParameters& parameters,
                                const BrachiationTaskParameters& task,
                                const HybridProblem& fixed_problem, const Integrator& integrator,
                                HybridIlqr* solver, const CaseResult* warm_start,
                                ResultFile* results) {
  const std::string name = integrator.name();
  {
    const HybridProblem swing_up = PhaseSubproblem(fixed_problem, 0, fixed_problem.initial_state);
    IlqrSolution zero;
    const IlqrSummary s = solver->Solve(swing_up, nullptr, &zero);
    results->Set("brach.zero_first_guess", name,
                 {{"J", zero.cost()},
                  {"iterations", s.iterations.size()},
                  {"max_abs_Qu", s.iterations.empty() ? 0.0 : s.iterations.back().gradient_norm},
                  {"termination", std::string(ToString(s.termination)) + ": " + s.message}});
  }
  const auto t0 = Clock::now();
  MethodComparisonOptions ways;  // the individual way alone
  ways.complete_fixed = ways.complete_timed = ways.individual_timed = false;
  ways.phase_guess = [&](const HybridProblem& sub, int j) {
    return warm_start
               ? ResamplePhaseControls(warm_start->trajectory.phases[j].u, sub.phases[0].steps)
               : BrachiationGuessControls(sub.phases[0], j, sub.initial_state, o.guess);
  };
  const MethodComparison comparison =
      CompareMethods(fixed_problem, integrator, solver->options(), TemporalOptions{}, ways);
  if (!comparison.IsSolutionUsable()) throw std::runtime_error(name + ": " + comparison.message);
  const IndividualSolution& ind = comparison.individual_fixed.solution;
  int ind_iterations = 0;
  std::string ind_termination;
  for (size_t j = 0; j < ind.summaries.size(); ++j) {
    const IlqrSummary& s = ind.summaries[j];
    ind_iterations += static_cast<int>(s.iterations.size());
    ind_termination += (j ? "; " : "") + std::string(ToString(s.termination));
    Progress(kStudy, "  swing " + std::to_string(j + 1) + ": " + s.BriefReport());
  }
  CaseResult c;
  c.problem = ind.problem;
  c.trajectory = ind.combined.trajectory;
  c.measures = Measure(parameters, task, ind.problem, ind.combined.trajectory);
  c.ilqr_iterations = ind_iterations;
  c.wall_time = Seconds(t0);
  c.termination = ind_termination;
  Store(results, "brach.ind_fixed", name, c);
  results->Set("brach.ind_fixed.phase_costs", name, ind.phase_costs);
  return c;
}

// The complete optimization with time optimization, from `start_problem` and its controls.
CaseResult SolveCompleteTimeopt(const BrachiationStudyOptions& o,
                                const BrachiationParameters& parameters,
                                const BrachiationTaskParameters& task,
                                const HybridProblem& start_problem, const Controls& start_controls,
                                const Integrator& integrator, ResultFile* results) {
  const std::string name = integrator.name();
  Progress(kStudy, name + ": complete optimization with time optimization from durations " +
                       FormatVector(start_problem.durations()));
  TemporalOptions temporal = o.solver.TimeOptimization(start_problem.phase_count());
  temporal.log_to_stderr = true;
  MethodComparisonOptions ways;  // the complete timed way alone, from the given controls
  ways.complete_fixed = ways.individual_fixed = ways.individual_timed = false;
  ways.complete_timed_start = TimedStart::kGiven;
  ways.given_controls = start_controls;
  const auto t0 = Clock::now();
  const MethodComparison comparison =
      CompareMethods(start_problem, integrator, temporal.inner, temporal, ways);
  if (!comparison.IsSolutionUsable()) throw std::runtime_error(name + ": " + comparison.message);
  const TemporalSummary& summary = comparison.complete_timed.summary;
  const TemporalSolution& complete = comparison.complete_timed.solution;
  Progress(kStudy, "  " + summary.BriefReport());
  CaseResult c;
  c.problem = complete.problem;
  c.trajectory = complete.solution.trajectory;
  c.measures = Measure(parameters, task, complete.problem, complete.solution.trajectory);
  c.time_optimized = true;
  c.outer_iterations = std::max(0, static_cast<int>(summary.iterations.size()) - 1);
  c.ilqr_iterations = summary.num_inner_iterations;
  c.wall_time = Seconds(t0);
  c.fixed_time_J = summary.initial_cost;
  c.start_durations = start_problem.durations();
  c.termination = std::string(ToString(summary.termination)) + ": " + summary.message;
  Store(results, "brach.complete_timeopt", name, c);
  results->Set("brach.complete_timeopt.gradient_norm", name, summary.final_gradient_norm);
  return c;
}

// Two lines of the printed summary for one case.
std::string SummaryLine(const std::string& id, const std::string& name, const CaseResult& c) {
  const Measures& m = c.measures;
  char line[512];
  std::snprintf(line, sizeof line,
                "%-23s %-11s J %8.4f (run %.4f via %.4f term %.4f time %.4f)  T (%.3f, %.3f, "
                "%.3f, %.3f)\n"
                "%35s error [mm] (%.1f, %.1f, %.1f, %.1f)  speed [m/s] (%.3f, %.3f, %.3f, %.3f)  "
                "F_max %.1f N  iLQR it %d  outer %d  %.1f s",
                id.c_str(), name.c_str(), m.cost.total(), m.cost.running, m.cost.via,
                m.cost.terminal, m.cost.time, m.T[0], m.T[1], m.T[2], m.T[3], "", m.error_mm[0],
                m.error_mm[1], m.error_mm[2], m.error_mm[3], m.speed[0], m.speed[1], m.speed[2],
                m.speed[3], m.peak_tension, c.ilqr_iterations, c.outer_iterations, c.wall_time);
  return line;
}

// The figures' entries (the CSV, and the figure unless --no-plots) and, after the results are
// written, the figures themselves (so that a plot failure loses no result).
std::string Fig4Path(const StudyOptions& options, const std::string& integrator) {
  return options.out_dir + "/fig4_brachiation_" + integrator + ".png";
}
std::string Fig5Path(const StudyOptions& options) {
  return options.out_dir + "/fig5_brachiation.png";
}

void SetFigureResults(const StudyOptions& options, const std::string& csv_path,
                      ResultFile* results) {
  for (const std::string& name : options.integrators) {
    // --no-plots: no figure is drawn, so none is named.
    nlohmann::json fig4_entry = {{"data", csv_path}}, fig5_entry = {{"data", csv_path}};
    if (options.plots) {
      fig4_entry["figure"] = Fig4Path(options, name);
      fig5_entry["figure"] = Fig5Path(options);
    }
    results->Set("fig4.brachiation", name, fig4_entry);
    results->Set("fig5.brachiation", name, fig5_entry);
  }
}
void DrawFigures(const StudyOptions& options, const std::string& csv_path) {
  std::vector<std::string> fig4_arguments = {csv_path};
  for (const std::string& name : options.integrators) {
    fig4_arguments.push_back(Fig4Path(options, name));
    fig4_arguments.push_back(name);
  }
  RunPlotScript("fig4_brachiation.py", fig4_arguments);
  RunPlotScript("fig5_brachiation.py", {csv_path, Fig5Path(options)});
}

int Main(int argc, char** argv) {
  const auto study_start = Clock::now();
  const BrachiationParameters parameters;
  const BrachiationTaskParameters nominal_task;  // the ASSUMED weights
  BrachiationStudyOptions o;
  if (!ParseBrachiationOptions(argc, argv, nominal_task, &o)) return 0;
  const StudyOptions& options = o.common;
  ResultFile results(kStudy);
  SetSetupResults(o, nominal_task, &results);

  const std::string csv_path = options.out_dir + "/brachiation_trajectories.csv";
  auto csv = std::make_unique<CsvWriter>(
      csv_path, std::vector<std::string>{"case", "integrator", "phase", "t", "q1", "q2", "qm1",
                                         "qm2", "u1", "u2", "F", "cum_running", "bar_x", "target_x",
                                         "elbow_x", "elbow_y", "gripper_x", "gripper_y"});
  std::map<std::string, CaseResult> euler_cases;  // warm starts for the adaptive integrators
  std::vector<std::string> summary_lines;
  for (const std::string& name : options.integrators) {
    auto integrator = MakeIntegrator(name, options.integrator_options);
    const bool adaptive = integrator->is_adaptive();
    BrachiationTaskParameters task = nominal_task;
    task.step = adaptive ? o.coarse_dt : o.fine_dt;
    const bool warm = adaptive && euler_cases.count("ind_fixed");
    const IlqrOptions& ilqr = o.solver.ilqr;
    const HybridProblem fixed_problem = MakeBrachiationProblem(parameters, task);
    Progress(kStudy,
             name + ": individual optimization at the fixed times (2.0, 2.6, 3.1, 3.75), step " +
                 FormatNumber(task.step) + " s" + (warm ? ", warm-started from euler" : ""));
    HybridIlqr solver(*integrator, ilqr);
    const CaseResult ind_case =
        SolveIndividualFixed(o, parameters, task, fixed_problem, *integrator, &solver,
                             warm ? &euler_cases["ind_fixed"] : nullptr, &results);

    // The complete case starts from the individual solution at the paper's times, or from
    // Euler's optimized durations and controls resampled.
    HybridProblem start_problem = fixed_problem;
    Controls start_controls = ind_case.trajectory.controls();
    if (warm && euler_cases.count("complete_timeopt")) {
      const CaseResult& e = euler_cases["complete_timeopt"];
      BrachiationTaskParameters at = task;
      const Vector tau = e.problem.durations();
      at.durations.assign(tau.data(), tau.data() + tau.size());
      start_problem = MakeBrachiationProblem(parameters, at);
      start_controls = ResampleControls(e.trajectory.controls(), start_problem);
    }
    const CaseResult complete_case = SolveCompleteTimeopt(o, parameters, task, start_problem,
                                                          start_controls, *integrator, &results);

    WriteTrajectory(csv.get(), "ind_fixed", name, parameters, task, ind_case.problem,
                    ind_case.trajectory);
    WriteTrajectory(csv.get(), "complete_timeopt", name, parameters, task, complete_case.problem,
                    complete_case.trajectory);
    results.Set("brach.control_step", name, task.step);
    results.Set("brach.wall_time", name, ind_case.wall_time + complete_case.wall_time);
    if (name == "euler") {
      euler_cases["ind_fixed"] = ind_case;
      euler_cases["complete_timeopt"] = complete_case;
    }
    summary_lines.push_back(SummaryLine("brach.ind_fixed", name, ind_case));
    summary_lines.push_back(SummaryLine("brach.complete_timeopt", name, complete_case));
  }
  csv->Commit();  // written before the plots read it

  SetFigureResults(options, csv_path, &results);
  SetRatios(&results, options.integrators);
  const double total = Seconds(study_start);
  results.Set("brach.study_wall_time", "all", total);
  results.Write(options.out);
  if (options.plots) DrawFigures(options, csv_path);

  std::printf(
      "\nBrachiation (Sec. IV-B): ASSUMED weights R1 = diag(%g, %g), R2 = %g, Q_Tj = Q_Tf = "
      "diag(%g, %g, %g, %g), w_T = %g\n",
      nominal_task.R1[0], nominal_task.R1[1], nominal_task.R2, nominal_task.via_weights[0],
      nominal_task.via_weights[1], nominal_task.via_weights[2], nominal_task.via_weights[3],
      nominal_task.time_weight);
  std::printf("paper: complete_timeopt J %.2f T %s; ind_fixed J %.2f T %s\n",
              PaperValue("brach.complete_timeopt.J").get<double>(),
              PaperValue("brach.complete_timeopt.T").dump().c_str(),
              PaperValue("brach.ind_fixed.J").get<double>(),
              PaperValue("brach.ind_fixed.T").dump().c_str());
  for (const auto& line : summary_lines) std::printf("%s\n", line.c_str());
  std::printf("total %.1f s; written: %s\n", total, options.out.c_str());
  return 0;
}

}  // namespace
}  // namespace studies
}  // namespace multiphase

int main(int argc, char** argv) {
  return multiphase::studies::RunStudy(multiphase::studies::Main, argc, argv);
}
