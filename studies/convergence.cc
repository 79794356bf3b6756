// Convergence and accuracy: how J*, the optimized switch instants and |dJ/dbeta| depend on the
// step count (euler, rk4) and on the tolerance (cvodes_bdf, cvodes_adams), for the paper's
// problems; observed orders; work-precision data; the bias of the Euler baseline at the
// paper's step.
//
// Two different limits are measured. Refining the step of euler and rk4 refines the control
// grid too (u is held over each step), so J* tends to the continuous-time optimum; its
// reference is rk4 on the finest grid, halved once more. Tightening the tolerance of CVODES on
// a fixed grid tends to the exact flow on that grid; its reference is cvodes_bdf at rtol 1e-12
// on the same grid. The references are solved after the sweeps, warm-started from the sweep's
// most accurate point (see Main).
// The notes on the ids are written by the report (studies/convergence_notes.py).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>

#include "hybrid/ilqr.h"
#include "hybrid/individual.h"
#include "hybrid/rollout.h"
#include "hybrid/step_profile.h"
#include "integrators/integrator_factory.h"
#include "integrators/validation.h"
#include "models/brachiation.h"
#include "models/hopper.h"
#include "models/linear_switching.h"
#include "studies/study_support.h"
#include "temporal/temporal_optimizer.h"

namespace multiphase {
namespace studies {
namespace {

constexpr char kStudy[] = "convergence";

struct ProblemCase {
  std::string name;
  std::function<HybridProblem(double step)> make;  // the problem at a nominal step
  std::vector<double> steps;                       // euler/rk4 grid, coarse to fine
  double paper_step;                               // the step the paper's baseline uses
  double cvodes_step;                              // the grid of the tolerance study
  bool time_optimize;                              // optimize the durations too
  std::string description;
  // Individual (sequential) optimization instead of complete, each phase started from
  // phase_guess(subproblem, phase) unless warm-started.
  bool individual = false;
  std::function<std::vector<Vector>(const HybridProblem& subproblem, int phase)> phase_guess =
      nullptr;
  // The model's iLQR settings with this study's stopping tests (AccurateStops).
  IlqrOptions ilqr = IlqrOptions();
  std::vector<double> tolerances = {1e-4, 1e-6, 1e-8, 1e-10};  // CVODES rtol (atol = rtol/100)
};

// A model's iLQR settings (its SolverSettings, models/*.h) with this study's stopping tests:
// it measures errors of J* down to 1e-6 |J_ref| and below, so every solve stops far below them
// (the library's default tolerances unless given), where the models' own studies stop earlier
// (the hopper at 1e-7, brachiation at 3e-6 J). The rest (line search, regularization,
// iterations) is the model's.
IlqrOptions AccurateStops(IlqrOptions model,
                          double function_tolerance = IlqrOptions().function_tolerance) {
  model.function_tolerance = function_tolerance;
  model.expected_reduction_tolerance = IlqrOptions().expected_reduction_tolerance;
  return model;
}

struct Measurement {
  double setting = 0;
  double J = 0;
  Vector T;
  double gradient_beta = 0;  // max |dJ/dbeta_j|
  double wall_time = 0;
  int iterations = 0;
  Controls controls;
  HybridProblem problem;
};

Measurement SolveIndividual(const ProblemCase& c, Integrator& integrator, HybridProblem problem,
                            const IlqrOptions& ilqr, const Measurement* warm) {
  const auto start = std::chrono::steady_clock::now();
  const Controls initial = warm ? ResampleControls(warm->controls, problem) : Controls();
  HybridIlqr solver(integrator, ilqr);
  Measurement m;
  int phase = 0;
  const IndividualSolution ind =
      SolveIndividually(problem, integrator, [&](HybridProblem* sub, IlqrSolution* out) {
        const Controls guess = {warm ? initial[phase] : c.phase_guess(*sub, phase)};
        ++phase;
        const IlqrSummary s = solver.Solve(*sub, &guess, out);
        m.iterations += static_cast<int>(s.iterations.size());
        return s;
      });
  if (!ind.IsSolutionUsable())
    throw std::runtime_error(c.name + " " + integrator.name() +
                             ": individual optimization failed: " + ind.message);
  m.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  m.J = ind.cost();
  m.T = problem.switch_times();
  for (int j = 0; j < problem.phase_count(); ++j) {  // each phase's own dJ_j/dbeta_j
    const double g =
        ComputeDurationGradient(ind.subproblems[j], *ind.phases[j].linearization).duration[0];
    m.gradient_beta = std::max(m.gradient_beta, std::abs(problem.phases[j].duration * g));
  }
  m.controls = ind.combined.trajectory.controls();
  m.problem = std::move(problem);
  return m;
}

Measurement Solve(const ProblemCase& c, const std::string& integrator_name,
                  const IntegratorOptions& integrator_options, double step, const IlqrOptions& ilqr,
                  const Measurement* warm) {
  auto integrator = MakeIntegrator(integrator_name, integrator_options);
  HybridProblem problem = c.make(step);
  if (warm) problem.set_durations(warm->problem.durations());
  if (c.individual) {
    Measurement m = SolveIndividual(c, *integrator, problem, ilqr, warm);
    m.setting = step;
    return m;
  }
  const Controls initial =
      warm ? ResampleControls(warm->controls, problem) : NominalControls(problem);
  const auto start = std::chrono::steady_clock::now();
  Measurement m;
  m.setting = step;
  TemporalOptions temporal;
  temporal.inner = ilqr;
  TemporalOptimizer optimizer(*integrator, temporal);
  TemporalSolution solution;
  if (c.time_optimize) {
    const TemporalSummary s = optimizer.Solve(problem, &initial, &solution);
    if (!s.IsSolutionUsable())
      throw std::runtime_error(c.name + " " + integrator_name + ": " + s.BriefReport());
    m.iterations = s.num_inner_iterations;
  } else {
    IlqrSummary inner;
    if (!optimizer.Evaluate(problem, problem.durations(), &initial, &solution, &inner)) {
      throw std::runtime_error(c.name + " " + integrator_name + ": " + inner.BriefReport());
    }
    m.iterations = static_cast<int>(inner.iterations.size());
  }
  m.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  m.J = solution.solution.cost();
  m.T = solution.problem.switch_times();
  const Vector tau = solution.problem.durations();
  m.gradient_beta = ScalingGradient(tau, Vector::Ones(tau.size()), solution.gradient.duration)
                        .cwiseAbs()
                        .maxCoeff();
  m.controls = solution.solution.trajectory.controls();
  m.problem = solution.problem;
  return m;
}

// Least-squares slope of log y against log x over the last `points` entries (the finest ones,
// where the leading error term dominates).
double Slope(const std::vector<double>& x, const std::vector<double>& y, size_t points = 3) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  int n = 0;
  for (size_t i = x.size() > points ? x.size() - points : 0; i < x.size(); ++i) {
    if (!(y[i] > 0)) continue;
    const double a = std::log(x[i]), b = std::log(y[i]);
    sx += a, sy += b, sxx += a * a, sxy += a * b, ++n;
  }
  return n >= 2 ? (n * sxy - sx * sy) / (n * sxx - sx * sx) : NAN;
}

nlohmann::json Column(const std::vector<Measurement>& ms, double Measurement::*field) {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& m : ms) out.push_back(m.*field);
  return out;
}

// The work-precision target of the accurate path: on one discretized problem (the
// tolerance study's grid) and against its exact-flow J*, cvodes_bdf at the cheapest tolerance
// of the sweep with |J* - J_ref| <= 1e-6 |J_ref| costs at most 3x the wall time of rk4 on the
// same grid. The cheapest, not the loosest: noise in J* and in the gradients at loose
// tolerances costs iterations (linear, time-optimized: rtol 1e-8 took 12 s, 1e-10 4 s). Both
// are warm-started from the same seed; one solve each, so the ratio carries the machine's
// timing noise (bench/work_precision_bench repeats it).
constexpr double kWorkPrecisionTarget = 1e-6, kWorkPrecisionRatio = 3.0;

// Where the ratio comes from: each control step of the solution taken again with derivatives
// (the linearization's step) by cvodes_bdf at the measurement's tolerance and by rk4, one
// after the other. The solve's ratio is below vs_rk4 times the ratio of iLQR iterations: the
// backward pass costs the same on both.
struct ControlStepCost {
  double internal_steps = 0;  // CVODES internal steps per control step
  double vs_rk4 = 0;          // a cvodes_bdf control step over an rk4 one, wall time
};

ControlStepCost MeasureControlSteps(const Measurement& m) {
  const auto rk4 = MakeIntegrator("rk4");
  IntegratorOptions o;
  o.rtol = m.setting;
  o.atol = m.setting * 1e-2;
  const auto bdf = MakeIntegrator("cvodes_bdf", o);
  Trajectory trajectory;
  std::string error;
  if (!TrajectoryEvaluator(*rk4, 1).Rollout(m.problem, m.controls, &trajectory, &error))
    throw std::runtime_error("work-precision step profile: rollout failed: " + error);
  const StepProfile r = ProfileSteps(m.problem, trajectory, *rk4, StepOutput::kDerivatives, 5);
  const StepProfile b = ProfileSteps(m.problem, trajectory, *bdf, StepOutput::kDerivatives, 2);
  return {b.internal_steps, b.seconds_per_step / r.seconds_per_step};
}

void RecordWorkPrecision(const ProblemCase& c, double J_ref, const Measurement& rk4,
                         double rk4_error, const std::vector<Measurement>& bdf,
                         ResultFile* results) {
  const double bound = kWorkPrecisionTarget * std::abs(J_ref);
  const Measurement* met = nullptr;
  for (const Measurement& m : bdf) {
    if (std::abs(m.J - J_ref) <= bound && (!met || m.wall_time < met->wall_time)) met = &m;
  }
  const std::string wp = "conv.work_precision." + c.name,
                    ratio_id = "conv.work_precision_ratio." + c.name;
  results->Set(wp, "rk4",
               {{"step", c.cvodes_step},
                {"relative_error", rk4_error / std::abs(J_ref)},
                {"wall_time", rk4.wall_time},
                {"iterations", rk4.iterations}});
  // No note: studies/convergence_notes.py words the ratio from these numbers.
  nlohmann::json ratio = nullptr;
  if (met) {
    results->Set(wp, "cvodes_bdf",
                 {{"rtol", met->setting},
                  {"relative_error", std::abs(met->J - J_ref) / std::abs(J_ref)},
                  {"wall_time", met->wall_time},
                  {"iterations", met->iterations}});
    ratio = met->wall_time / rk4.wall_time;
  } else {
    results->Set(wp, "cvodes_bdf", nullptr);
  }
  results->Set(ratio_id, "cvodes_bdf", ratio);
  results->Set(ratio_id, "target", kWorkPrecisionRatio);
  // Where the time goes, at the point of the ratio (the most accurate one if none met it).
  const Measurement& profiled = met ? *met : bdf.back();
  const ControlStepCost cost = MeasureControlSteps(profiled);
  const std::string steps_id = "conv.work_precision_steps." + c.name;
  results->Set(steps_id, "cvodes_bdf",
               {{"rtol", profiled.setting},
                {"internal_steps_per_control_step", cost.internal_steps},
                {"control_step_vs_rk4", cost.vs_rk4},
                {"internal_step_vs_rk4_step", cost.vs_rk4 / cost.internal_steps}});
  Progress(kStudy,
           c.name + " work-precision: cvodes_bdf over rk4 " +
               (met ? FormatNumber(ratio.get<double>()) + " at rtol " + FormatNumber(met->setting)
                    : std::string("n/a: no tolerance reached 1e-6 |J_ref|")));
}

constexpr char kAllProblems[] = "linear,brachiation,hopper";

// The problems named by --problems: whole names only (not substrings), each known, at least
// one; checked before any work. --quick (the test suite) leaves brachiation out unless asked
// for: its solves take seconds.

std::set<std::string> ParseProblems(std::string option, bool quick) {
  if (quick && option == kAllProblems) option = "linear,hopper";
  std::set<std::string> problems;
  std::stringstream list(option);
  for (std::string name; std::getline(list, name, ',');) {
    if (name.empty()) continue;
    if (name != "linear" && name != "brachiation" && name != "hopper") {
      throw std::invalid_argument("--problems: unknown problem '" + name +
                                  "'; known: linear, brachiation, hopper");
    }
    problems.insert(name);
  }
  if (problems.empty())
    throw std::invalid_argument("--problems '" + option + "': expected at least one name");
  return problems;
}

// The studied problems with their grids and tolerances (smaller with --quick).
std::vector<ProblemCase> MakeProblemCases(const std::set<std::string>& problems, bool quick) {
  std::vector<ProblemCase> cases;
  if (problems.count("linear")) {
    cases.push_back(
        {"linear",
         [](double step) {
           LinearSwitchingParameters p;
           p.step = step;
           HybridProblem problem = MakeLinearSwitchingProblem(p);
           // A unit time cost on every phase makes the optimal switch instants a
           // strict local minimum (without it J* keeps falling; see table1_linear).
           for (Phase& phase : problem.phases) phase.time_cost_weight = 1.0;
           return problem;
         },
         {0.04, 0.02, 0.01, 0.005, 0.0025},
         0.01,
         0.01,
         true,
         "linear switching system with a unit time cost per phase, switch instants optimized"});
    cases.back().ilqr = AccurateStops(LinearSwitchingSolverSettings().ilqr);
    // 1e-9 too: at 1e-8 the error of J* is 0.9e-6 |J_ref|, too close to the work-precision
    // target (1e-6) to count on.
    cases.back().tolerances = {1e-4, 1e-6, 1e-8, 1e-9, 1e-10};
  }
  if (problems.count("brachiation")) {
    const BrachiationParameters bp;
    const BrachiationTaskParameters task;
    ProblemCase c{
        "brachiation",
        [bp, task](double step) {
          BrachiationTaskParameters t = task;
          t.step = step;
          return MakeBrachiationProblem(bp, t);
        },
        {0.004, 0.002, 0.001, 0.0005},
        task.step,
        0.01,
        false,
        "brachiation, individual optimization at the paper's fixed times (2.0, 2.6, 3.1, 3.75)"};
    c.individual = true;
    c.phase_guess = [](const HybridProblem& sub, int phase) {
      return BrachiationGuessControls(sub.phases[0], phase, sub.initial_state);
    };
    c.steps = {0.004, 0.002, 0.001};
    c.tolerances = {1e-4, 1e-6, 1e-8};
    // Stops at 1e-9 J, this case's own tolerance since it was written (the model's 3e-6 J would
    // hide the errors measured).
    c.ilqr = AccurateStops(BrachiationSolverSettings().ilqr, 1e-9);
    cases.push_back(c);
  }
  if (problems.count("hopper")) {
    const HopperParameters hp;
    const HopperTaskParameters task;
    const HopperInitialCondition ic = ComputePassiveInitialCondition(hp, task);
    cases.push_back({"hopper",
                     [hp, task, ic](double step) {
                       HopperTaskParameters t = task;
                       t.dt = step;
                       return MakeHopperProblem(hp, t, ic);
                     },
                     {0.004, 0.002, 0.001, 0.0005},
                     task.dt,
                     0.002,
                     false,
                     "hopper cycle at the passive flight and stance durations"});
    // 1e-11 too: J* is small (0.036), and at rtol 1e-10 its error is still 1.1e-6 |J_ref|.
    cases.back().tolerances = {1e-4, 1e-6, 1e-8, 1e-10, 1e-11};
    cases.back().ilqr = AccurateStops(HopperSolverSettings().ilqr);
  }
  if (quick) {
    for (ProblemCase& c : cases) {
      c.steps = {c.steps[0], c.steps[1]};
      c.cvodes_step = c.steps[0];
      c.paper_step = c.steps[1];
      c.tolerances = {1e-4, 1e-6};
    }
  }
  return cases;
}

// One row of conv_data.csv: a measurement and its error against its reference.
void WriteRow(const ProblemCase& c, const std::string& integrator, const char* setting_kind,
              double setting, const Measurement& m, double error, CsvWriter* csv) {
  std::string T;
  for (int k = 0; k < m.T.size(); ++k) T += (k ? ";" : "") + Cell(m.T[k]);
  csv->Row({c.name, integrator, setting_kind, Cell(setting), Cell(m.J), Cell(error), T,
            Cell(m.gradient_beta), Cell(m.wall_time), std::to_string(m.iterations)});
}

bool IsFixedStep(const std::string& integrator) {
  return !MakeIntegrator(integrator)->is_adaptive();
}

// One integrator's sweep against its reference (the finest rk4 for the fixed-step integrators,
// cvodes_bdf at rtol 1e-12 for the adaptive ones): CSV rows, errors, observed order, and the
// work-precision and Euler-bias records.
void RecordSweep(const ProblemCase& c, const std::string& name, const std::vector<Measurement>& ms,
                 const Measurement& step_reference, const Measurement& tolerance_reference,
                 const Measurement& grid_rk4, double grid_rk4_error, CsvWriter* csv,
                 ResultFile* results) {
  const std::string id = "conv." + c.name;
  const bool fixed_step = IsFixedStep(name);
  std::vector<double> settings, errors, times, T_errors;
  const Measurement& reference = fixed_step ? step_reference : tolerance_reference;
  for (const Measurement& m : ms) {
    const double error = std::abs(m.J - reference.J);
    Progress(kStudy, c.name + " " + name + (fixed_step ? " step " : " rtol ") +
                         FormatNumber(m.setting) + ": |J - J_ref| " + FormatNumber(error));
    WriteRow(c, name, fixed_step ? "step" : "rtol", m.setting, m, error, csv);
    settings.push_back(m.setting);
    errors.push_back(error);
    times.push_back(m.wall_time);
    T_errors.push_back((m.T - reference.T).cwiseAbs().maxCoeff());
  }
  results->Set(id + ".settings", name, settings);
  results->Set(id + ".J", name, Column(ms, &Measurement::J));
  results->Set(id + ".J_error", name, errors);
  results->Set(id + ".gradient_beta", name, Column(ms, &Measurement::gradient_beta));
  results->Set(id + ".wall_time", name, times);
  if (c.time_optimize) results->Set(id + ".T_error", name, T_errors);
  results->Set(id + ".observed_order", name, Slope(settings, errors));
  if (name == "cvodes_bdf") {
    RecordWorkPrecision(c, tolerance_reference.J, grid_rk4, grid_rk4_error, ms, results);
  }
  if (fixed_step) {
    for (const Measurement& m : ms) {
      if (name == "euler" && std::abs(m.setting - c.paper_step) < 1e-12) {
        results->Set(id + ".euler_bias_at_paper_step", "euler",
                     (m.J - step_reference.J) / step_reference.J);
        results->Set(id + ".euler_bias_at_paper_step", "paper_step", c.paper_step);
      }
    }
  }
}

// One problem: the seed, rk4 on the tolerance study's grid, the sweeps of every integrator,
// the two references, and the records.
void StudyProblem(const ProblemCase& c, const StudyOptions& options, CsvWriter* csv,
                  ResultFile* results) {
  const std::string id = "conv." + c.name;
  const std::vector<double>& tolerances = c.tolerances;
  const IlqrOptions problem_ilqr = StudyIlqrOptions(options, c.ilqr);
  Progress(kStudy, c.name + ": " + c.description);
  // Every solve starts from one seed, rk4 on the coarsest grid, so that all of them find the
  // same local optimum.
  IntegratorOptions tight;
  tight.rtol = 1e-12;
  tight.atol = 1e-14;
  Progress(kStudy, c.name + ": seed rk4 at step " + FormatNumber(c.steps.front()));
  const Measurement seed = Solve(c, "rk4", tight, c.steps.front(), problem_ilqr, nullptr);
  // Work-precision on one discretized problem: rk4 on the tolerance study's grid, against the
  // same reference as CVODES (the exact flow on that grid).
  Progress(kStudy,
           c.name + ": rk4 on the tolerance study's grid, step " + FormatNumber(c.cvodes_step));
  const Measurement grid_rk4 = Solve(c, "rk4", tight, c.cvodes_step, problem_ilqr, &seed);
  // The sweeps, each point from the seed (their wall times are the work-precision data).
  std::map<std::string, std::vector<Measurement>> sweeps;
  for (const std::string& name : options.integrators) {
    const bool fixed_step = IsFixedStep(name);
    for (size_t i = 0; i < (fixed_step ? c.steps.size() : tolerances.size()); ++i) {
      IntegratorOptions o = options.integrator_options;
      double step = c.cvodes_step;
      if (fixed_step) {
        step = c.steps[i];
      } else {
        o.rtol = tolerances[i];
        o.atol = tolerances[i] * 1e-2;
      }
      Measurement m = Solve(c, name, o, step, problem_ilqr, &seed);
      m.setting = fixed_step ? step : tolerances[i];
      Progress(kStudy, c.name + " " + name + (fixed_step ? " step " : " rtol ") +
                           FormatNumber(m.setting) + ": J " + FormatNumber(m.J) + ", " +
                           FormatNumber(m.wall_time) + " s");
      sweeps[name].push_back(std::move(m));
    }
  }
  // The references, after the sweeps: each warm-started from the most accurate point of its
  // sweep (rk4 on the finest grid, cvodes_bdf at the tightest tolerance; the seed if that
  // integrator did not run), the same local optimum a few iterations away. From the seed,
  // brachiation's cvodes_bdf reference at rtol 1e-12 alone took several minutes of CPU, more
  // than all its sweeps together. A reference's J moves only within its solve's tolerance.
  const double finest = c.steps.back() / 2;
  const Measurement* step_warm = sweeps.count("rk4") ? &sweeps["rk4"].back() : &seed;
  const Measurement* tolerance_warm =
      sweeps.count("cvodes_bdf") ? &sweeps["cvodes_bdf"].back() : &seed;
  Progress(kStudy, c.name + ": reference rk4 at step " + FormatNumber(finest) +
                       (step_warm == &seed ? ", from the seed" : ", from the finest rk4"));
  const Measurement step_reference = Solve(c, "rk4", tight, finest, problem_ilqr, step_warm);
  Progress(kStudy,
           c.name + ": reference cvodes_bdf at rtol 1e-12, step " + FormatNumber(c.cvodes_step) +
               (tolerance_warm == &seed ? ", from the seed" : ", from the tightest cvodes_bdf"));
  const Measurement tolerance_reference =
      Solve(c, "cvodes_bdf", tight, c.cvodes_step, problem_ilqr, tolerance_warm);
  const double grid_rk4_error = std::abs(grid_rk4.J - tolerance_reference.J);
  WriteRow(c, "rk4", "grid", c.cvodes_step, grid_rk4, grid_rk4_error, csv);
  results->Set(id + ".reference", "step",
               {{"integrator", "rk4"},
                {"step", finest},
                {"J", step_reference.J},
                {"T", ToJson(step_reference.T)}});
  results->Set(id + ".reference", "tolerance",
               {{"integrator", "cvodes_bdf"},
                {"rtol", 1e-12},
                {"step", c.cvodes_step},
                {"J", tolerance_reference.J}});
  for (const std::string& name : options.integrators) {
    RecordSweep(c, name, sweeps[name], step_reference, tolerance_reference, grid_rk4,
                grid_rk4_error, csv, results);
  }
}

int Main(int argc, char** argv) {
  namespace po = boost::program_options;
  po::options_description extra("Convergence options");
  std::string problems_option = kAllProblems;
  extra.add_options()("problems",
                      po::value<std::string>(&problems_option)->default_value(problems_option),
                      "problems to study, comma-separated (linear, brachiation, hopper)");
  StudyOptions options;
  if (!ParseStudyOptions(argc, argv, kStudy, {"euler", "rk4", "cvodes_bdf", "cvodes_adams"}, &extra,
                         &options))
    return 0;
  const std::vector<ProblemCase> cases =
      MakeProblemCases(ParseProblems(problems_option, options.quick), options.quick);

  ResultFile results(kStudy);
  const std::string csv_path = options.out_dir + "/conv_data.csv";
  auto csv = std::make_unique<CsvWriter>(
      csv_path, std::vector<std::string>{"problem", "integrator", "setting_kind", "setting", "J",
                                         "error", "T", "grad_beta", "wall_time", "iterations"});
  for (const ProblemCase& c : cases) StudyProblem(c, options, csv.get(), &results);
  csv->Commit();
  results.Set("conv.data", "csv", csv_path);
  results.Write(options.out);
  if (options.plots) {
    for (const ProblemCase& c : cases) {
      RunPlotScript("convergence.py",
                    {csv_path, c.name, options.out_dir + "/conv_" + c.name + ".png"});
    }
  }
  std::printf("written: %s\n", options.out.c_str());
  return 0;
}

}  // namespace
}  // namespace studies
}  // namespace multiphase

int main(int argc, char** argv) {
  return multiphase::studies::RunStudy(multiphase::studies::Main, argc, argv);
}
