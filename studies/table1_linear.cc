// Table I of the paper: the linear switching system (Sec. IV-A), four cases
//   (1) individual, no time optimization     (2) individual, time optimization
//   (3) complete, no time optimization       (4) complete, time optimization
// for each integrator, beside the paper's values. For the time-optimized rows it also reports
// |dJ/dtau|, the curvature of J*(tau) (strict local minimum or flat stretch), the paper's
// gradient descent against the Ceres L-BFGS refinement, and J* at the paper's own switch times.
// The notes on the ids are written by the report (studies/table1_notes.py).
#include <cstdio>
#include <iostream>

#include "integrators/integrator_factory.h"
#include "integrators/validation.h"
#include "models/linear_switching.h"
#include "studies/study_support.h"
#include "temporal/method_comparison.h"
#include "temporal/temporal_optimizer.h"

namespace multiphase {
namespace studies {
namespace {

constexpr char kStudy[] = "table1_linear";

Vector DurationsFromSwitchTimes(const Vector& T) {
  Vector tau(T.size());
  for (Eigen::Index j = 0; j < T.size(); ++j) tau[j] = T[j] - (j ? T[j - 1] : 0.0);
  return tau;
}

struct Row {
  std::string id, integrator;
  Vector T;
  double J;
};

void SetRow(ResultFile* results, std::vector<Row>* rows, const std::string& id,
            const std::string& integrator, const Vector& T, double J) {
  results->Set(id + ".T", integrator, ToJson(T));
  results->Set(id + ".J", integrator, J);
  rows->push_back({id, integrator, T, J});
}

// Row (4) as it is: the stationary point of the discretized complete problem against the steps
// per phase, its flat direction, and J* along it. On rk4, whose step derivatives are exact and
// whose steps agree with the exact flow to about 1e-9 here (the cvodes_bdf rows are the check).
void AnalyzeStationaryPoint(const LinearSwitchingParameters& base, const IlqrOptions& ilqr,
                            const StudyOptions& options, ResultFile* results) {
  auto rk4 = MakeIntegrator("rk4");
  TemporalOptions o;  // run to convergence: the library's L-BFGS defaults
  o.inner = ilqr;
  o.log_to_stderr = options.verbose;
  TemporalOptimizer optimizer(*rk4, o);
  const std::vector<int> steps_per_phase =
      options.quick ? std::vector<int>{10, 20} : std::vector<int>{25, 50, 100, 200, 400};
  nlohmann::json scan = nlohmann::json::array();
  const std::string csv_path = options.out_dir + "/table1_stationary.csv";
  CsvWriter csv(csv_path, {"kind", "steps_per_phase", "s", "J", "smallest_eigenvalue"});
  for (const int n : steps_per_phase) {
    LinearSwitchingParameters parameters = base;
    parameters.step = 1.0 / n;
    const HybridProblem problem = MakeLinearSwitchingProblem(parameters);
    Progress(kStudy, "stationary point on rk4 with " + std::to_string(n) + " steps per phase");
    TemporalSolution solution;
    const TemporalSummary summary = optimizer.Solve(problem, nullptr, &solution);
    if (!summary.IsSolutionUsable()) throw std::runtime_error(summary.BriefReport());
    const CurvatureReport curvature = AnalyzeCurvature(optimizer, solution);
    scan.push_back(
        {{"steps_per_phase", n},
         {"T", ToJson(solution.problem.switch_times())},
         {"J", solution.solution.cost()},
         {"eigenvalues", ToJson(curvature.eigenvalues)},
         {"flat_direction", ToJson(curvature.eigenvectors.col(0))},
         {"termination", std::string(ToString(summary.termination)) + ": " + summary.message},
         {"curvature", curvature.classification}});
    csv.Row({"eigenvalue", std::to_string(n), "", Cell(solution.solution.cost()),
             Cell(curvature.eigenvalues[0])});
    if (parameters.step != base.step) continue;
    // At the study's own step: J* along the flat direction, and the row's record.
    Vector direction = curvature.eigenvectors.col(0);
    if (direction[0] < 0) direction = -direction;  // "lengthen phase 1"
    const Vector tau = solution.problem.durations();
    const Controls warm = solution.solution.trajectory.controls();
    double lowest = solution.solution.cost(), lowest_s = 0.0;
    for (int i = -6; i <= 6; ++i) {
      const double s = 0.05 * i;
      TemporalSolution probe;
      IlqrSummary inner;
      if (!optimizer.Evaluate(problem, tau + s * direction, &warm, &probe, &inner)) continue;
      csv.Row({"flat_direction", std::to_string(n), Cell(s), Cell(probe.solution.cost()), ""});
      if (probe.solution.cost() < lowest) lowest = probe.solution.cost(), lowest_s = s;
    }
    // The lowest J* of that scan (studies/table1_notes.py says where J* falls again).
    results->Set("table1.stationary_point.flat_direction_lowest", "rk4",
                 {{"s", lowest_s}, {"J", lowest}});
    const double u0 = solution.solution.trajectory.phases[0].u[0][0];
    results->Set("table1.stationary_point.T", "rk4", ToJson(solution.problem.switch_times()));
    results->Set("table1.stationary_point.J", "rk4", solution.solution.cost());
    results->Set("table1.stationary_point.termination", "rk4",
                 std::string(ToString(summary.termination)) + ": " + summary.message);
    results->Set("table1.stationary_point.hessian_eigenvalues", "rk4",
                 ToJson(curvature.eigenvalues));
    results->Set("table1.stationary_point.flat_direction", "rk4", ToJson(direction));
    results->Set("table1.stationary_point.gradient", "rk4", ToJson(solution.gradient.duration));
    // In continuous time a rest added at the start costs nothing to first order:
    // dJ*/dtau_1 = -R u*(0)^2 <= 0 (the system starts at rest, so only the control's cost moves).
    results->Set("table1.stationary_point.continuous_dJ_dtau1", "rk4",
                 -base.control_weight * u0 * u0);
  }
  csv.Commit();
  results->Set("table1.stationary_point.vs_steps", "rk4", scan);
  results->Set("table1.stationary_point.vs_steps", "data", "table1_stationary.csv");
  if (options.plots)
    results->Set("table1.stationary_point.vs_steps", "figure", "table1_stationary.png");
}

struct Table1Options {
  StudyOptions common;
  LinearSwitchingSolverSettings solver;  // the command line's defaults
};

// False after --help. Throws std::invalid_argument on bad values.
bool ParseTable1Options(int argc, char** argv, Table1Options* o) {
  namespace po = boost::program_options;
  TemporalOptions& descent = o->solver.descent;
  int& lbfgs_iterations = o->solver.lbfgs.max_iterations;
  po::options_description extra("Table I options");
  extra.add_options()(
      "learning-rate",
      po::value<double>(&descent.learning_rate)->default_value(descent.learning_rate),
      "eta of the paper's gradient descent on beta (28)")(
      "gd-function-tolerance",
      po::value<double>(&descent.function_tolerance)->default_value(descent.function_tolerance),
      "the paper's descent stops when an iteration lowers J by less than this times J")(
      "gd-iterations",
      po::value<int>(&descent.max_iterations)->default_value(descent.max_iterations),
      "iteration limit of the paper's descent")(
      "lbfgs-iterations", po::value<int>(&lbfgs_iterations)->default_value(lbfgs_iterations),
      "iteration limit of the Ceres L-BFGS refinement (on Euler it follows J* towards ever longer "
      "phases)");
  if (!ParseStudyOptions(argc, argv, kStudy, {"euler", "cvodes_bdf"}, &extra, &o->common))
    return false;
  RequirePositive("--learning-rate", descent.learning_rate);
  RequireNonNegative("--gd-function-tolerance", descent.function_tolerance);
  RequireAtLeastOne("--gd-iterations", descent.max_iterations);
  RequireAtLeastOne("--lbfgs-iterations", lbfgs_iterations);
  o->solver.ilqr = StudyIlqrOptions(o->common, o->solver.ilqr);
  return true;
}

// Rows (2) and (4) by one method of time optimization (ids with `suffix`), from a comparison
// that ran the individual and the complete timed ways with their curvatures. Returns the
// complete case's entry of the method comparison.
nlohmann::json SetTimedRows(const MethodComparison& c, const std::string& name,
                            TemporalMethod method, const std::string& suffix, ResultFile* results,
                            std::vector<Row>* rows) {
  const IndividualSolution& ind = c.individual_timed.solution;
  const std::string ind_id = "table1.ind_timeopt" + suffix;
  SetRow(results, rows, ind_id, name, ind.problem.switch_times(), ind.cost());
  nlohmann::json gradients = nlohmann::json::array(), curvatures = nlohmann::json::array(),
                 iterations = nlohmann::json::array();
  double ind_time = 0.0;
  for (size_t j = 0; j < c.individual_timed.phase_summaries.size(); ++j) {
    const TemporalSummary& s = c.individual_timed.phase_summaries[j];
    gradients.push_back(s.final_gradient_norm);
    iterations.push_back(s.iterations.size() - 1);
    ind_time += s.total_time;
    curvatures.push_back(c.individual_timed.phase_curvatures[j].classification);
  }
  results->Set(ind_id + ".gradient_norm", name, gradients);
  results->Set(ind_id + ".curvature", name, curvatures);
  results->Set(ind_id + ".outer_iterations", name, iterations);
  results->Set(ind_id + ".wall_time", name, ind_time);

  const TemporalSummary& summary = c.complete_timed.summary;
  const TemporalSolution& solution = c.complete_timed.solution;
  const CurvatureReport& curvature = *c.complete_timed.curvature;
  Progress(kStudy, "  " + summary.BriefReport());
  const std::string id = "table1.complete_timeopt" + suffix;
  SetRow(results, rows, id, name, solution.problem.switch_times(), solution.solution.cost());
  results->Set(id + ".gradient_norm", name, summary.final_gradient_norm);
  results->Set(id + ".curvature", name, curvature.classification);
  results->Set(id + ".hessian_eigenvalues", name, ToJson(curvature.eigenvalues));
  results->Set(id + ".outer_iterations", name, summary.iterations.size() - 1);
  results->Set(id + ".inner_iterations", name, summary.num_inner_iterations);
  results->Set(id + ".wall_time", name, summary.total_time);
  results->Set(id + ".termination", name,
               std::string(ToString(summary.termination)) + ": " + summary.message);
  return {{"integrator", name},
          {"method", ToString(method)},
          {"outer_iterations", summary.iterations.size() - 1},
          {"inner_solves", summary.num_inner_solves},
          {"inner_iterations", summary.num_inner_iterations},
          {"wall_time", summary.total_time},
          {"J", solution.solution.cost()},
          {"T", ToJson(solution.problem.switch_times())},
          {"gradient_norm", summary.final_gradient_norm},
          {"curvature", curvature.classification}};
}

// Euler's L-BFGS endpoint, evaluated on accurate integration at the same steps.
void EvaluateEulerEndpointAccurately(const HybridProblem& problem, const IlqrOptions& ilqr,
                                     ResultFile* results) {
  const nlohmann::json& written = results->json();
  if (!written.contains("table1.complete_timeopt_lbfgs.T") ||
      !written["table1.complete_timeopt_lbfgs.T"].contains("euler"))
    return;
  const std::vector<double> T = written["table1.complete_timeopt_lbfgs.T"]["euler"];
  const Vector tau = DurationsFromSwitchTimes(Eigen::Map<const Vector>(T.data(), T.size()));
  auto accurate = MakeIntegrator("cvodes_bdf");
  TemporalOptions o;
  o.inner = ilqr;
  TemporalOptimizer probe(*accurate, o);
  TemporalSolution at;
  IlqrSummary inner;
  if (!probe.Evaluate(problem, tau, nullptr, &at, &inner)) return;
  results->Set("table1.euler_endpoint_accurate.J", "cvodes_bdf", at.solution.cost());
  results->Set("table1.euler_endpoint_accurate.J", "euler",
               written["table1.complete_timeopt_lbfgs.J"]["euler"].get<double>());
}

void PrintTables(double step, const std::vector<Row>& rows, const nlohmann::json& comparison) {
  std::printf("\nTable I: linear switching system (step %g s)\n", step);
  std::printf("%-28s %-13s %-32s %10s %10s\n", "case", "integrator", "(T_1, T_2, T_f)", "J",
              "paper J");
  for (const Row& r : rows) {
    const nlohmann::json paper = PaperValue(r.id + ".J");
    char T[64];
    std::snprintf(T, sizeof T, "(%.3f, %.3f, %.3f)", r.T[0], r.T[1], r.T[2]);
    std::printf("%-28s %-13s %-32s %10.4f %10s\n", r.id.c_str(), r.integrator.c_str(), T, r.J,
                paper.is_null() ? "-" : paper.dump().c_str());
  }
  std::printf(
      "\nTime optimization of the complete movement: the paper's descent against Ceres L-BFGS\n");
  std::printf("%-13s %-17s %7s %7s %9s %11s %10s  %s\n", "integrator", "method", "outer", "inner",
              "wall [s]", "J", "|dJ/dtau|", "curvature");
  for (const auto& c : comparison) {
    std::printf("%-13s %-17s %7d %7d %9.3f %11.6f %10.3e  %s\n",
                c["integrator"].get<std::string>().c_str(), c["method"].get<std::string>().c_str(),
                c["outer_iterations"].get<int>(), c["inner_iterations"].get<int>(),
                c["wall_time"].get<double>(), c["J"].get<double>(),
                c["gradient_norm"].get<double>(), c["curvature"].get<std::string>().c_str());
  }
}

int Main(int argc, char** argv) {
  Table1Options t;
  if (!ParseTable1Options(argc, argv, &t)) return 0;
  const StudyOptions& options = t.common;
  LinearSwitchingParameters parameters;
  if (options.dt > 0) parameters.step = options.dt;
  if (options.quick) {
    parameters.step = 0.05;
    t.solver.descent.max_iterations = std::min(t.solver.descent.max_iterations, 40);
    t.solver.lbfgs.max_iterations = std::min(t.solver.lbfgs.max_iterations, 10);
  }
  const HybridProblem problem = MakeLinearSwitchingProblem(parameters);
  const Vector paper_T = (Vector(3) << 1.43, 2.65, 4.05).finished();  // Table I, row (4)
  ResultFile results(kStudy);
  std::vector<Row> rows;
  nlohmann::json comparison = nlohmann::json::array();

  for (const std::string& name : options.integrators) {
    auto integrator = MakeIntegrator(name, options.integrator_options);
    const IlqrOptions& ilqr = t.solver.ilqr;
    // Rows (1) and (3) at the fixed times (1, 2, 3); rows (2) and (4) by the paper's own
    // procedure, its gradient descent (28) stopped when an iteration no longer lowers J by
    // gd_tolerance * J: with no time cost J* keeps falling as the phases lengthen, so the table
    // is a property of that descent, not of a minimizer. The Ceres L-BFGS refinement, this
    // project's default, is run beside it for comparison (the fixed rows once). Every timed
    // solve starts from the nominal controls, as the paper's.
    MethodComparisonOptions ways;
    ways.complete_timed_start = ways.individual_timed_start = TimedStart::kNominal;
    ways.analyze_complete_curvature = ways.analyze_individual_curvature = true;
    for (const TemporalMethod method : {TemporalMethod::kGradientDescent, TemporalMethod::kLbfgs}) {
      TemporalOptions o = t.solver.TimeOptimization(method);
      o.log_to_stderr = options.verbose;
      Progress(kStudy, name + ": " + (ways.complete_fixed ? "fixed times (1, 2, 3) and " : "") +
                           "time optimization by " + ToString(method) + ", step " +
                           FormatNumber(parameters.step) + " s");
      const MethodComparison c = CompareMethods(problem, *integrator, ilqr, o, ways);
      if (!c.IsSolutionUsable()) throw std::runtime_error(name + ": " + c.message);
      if (c.complete_fixed.ran) {
        SetRow(&results, &rows, "table1.complete_fixed", name, problem.switch_times(),
               c.complete_fixed.solution.cost());
        results.Set("table1.complete_fixed.iterations", name,
                    c.complete_fixed.summary.iterations.size());
        const IndividualSolution& individual = c.individual_fixed.solution;
        SetRow(&results, &rows, "table1.ind_fixed", name, problem.switch_times(),
               individual.cost());
        results.Set("table1.ind_fixed.phase_costs", name, individual.phase_costs);
      }
      comparison.push_back(SetTimedRows(
          c, name, method, method == TemporalMethod::kLbfgs ? "_lbfgs" : "", &results, &rows));
      ways.complete_fixed = ways.individual_fixed = false;
    }

    // J* and its gradient at the paper's own switch times (Table I, row 4).
    TemporalOptions probe_options;
    probe_options.inner = ilqr;
    TemporalOptimizer probe(*integrator, probe_options);
    TemporalSolution at_paper;
    IlqrSummary inner;
    if (probe.Evaluate(problem, DurationsFromSwitchTimes(paper_T), nullptr, &at_paper, &inner)) {
      results.Set("table1.complete_timeopt.J_at_paper_T", name, at_paper.solution.cost());
      results.Set("table1.complete_timeopt.gradient_at_paper_T", name,
                  ToJson(at_paper.gradient.duration));
    }
  }
  EvaluateEulerEndpointAccurately(problem, t.solver.ilqr, &results);
  AnalyzeStationaryPoint(parameters, t.solver.ilqr, options, &results);
  results.Set("table1.method_comparison", "runs", comparison);
  results.Set("table1.step", "all", parameters.step);
  // The settings of the paper's descent, which the notes state (studies/table1_notes.py).
  results.Set("table1.paper_descent", "all",
              {{"learning_rate", t.solver.descent.learning_rate},
               {"function_tolerance", t.solver.descent.function_tolerance}});
  results.Write(options.out);

  PrintTables(parameters.step, rows, comparison);
  if (options.plots) {
    RunPlotScript("table1_stationary.py", {options.out_dir + "/table1_stationary.csv",
                                           options.out_dir + "/table1_stationary.png"});
  }
  std::printf("\nwritten: %s\n", options.out.c_str());
  return 0;
}

}  // namespace
}  // namespace studies
}  // namespace multiphase

int main(int argc, char** argv) {
  return multiphase::studies::RunStudy(multiphase::studies::Main, argc, argv);
}
