// Fig. 2 of the paper: x1 (via points and target marked), x2 and u of the linear switching
// system, for the complete optimization at the fixed times (1, 2, 3) and with time
// optimization. The time-optimized switch instants are read from table1_linear's result file
// when it exists (make studies runs it first); otherwise the paper's descent is rerun.
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "integrators/integrator_factory.h"
#include "integrators/validation.h"
#include "models/linear_switching.h"
#include "studies/study_support.h"
#include "temporal/temporal_optimizer.h"

namespace multiphase {
namespace studies {
namespace {

constexpr char kStudy[] = "fig2_linear";

void WriteTrajectory(CsvWriter* csv, const std::string& case_name, const std::string& integrator,
                     const HybridProblem& problem, const IlqrSolution& solution) {
  double t0 = problem.initial_time;
  for (int j = 0; j < problem.phase_count(); ++j) {
    const PhaseTrajectory& pt = solution.trajectory.phases[j];
    const double h = problem.phases[j].step_length();
    for (size_t k = 0; k < pt.x.size(); ++k) {
      const double u = pt.u[std::min(k, pt.u.size() - 1)][0];
      csv->Row({case_name, integrator, std::to_string(j), Cell(t0 + k * h), Cell(pt.x[k][0]),
                Cell(pt.x[k][1]), Cell(u)});
    }
    t0 += problem.phases[j].duration;
  }
}

int Main(int argc, char** argv) {
  namespace po = boost::program_options;
  std::string times_from;
  po::options_description extra("Fig. 2 options");
  extra.add_options()("times-from", po::value<std::string>(&times_from)->default_value(""),
                      "table1_linear result file to take the time-optimized switch instants from "
                      "(default: table1_linear.json beside --out)");
  StudyOptions options;
  if (!ParseStudyOptions(argc, argv, kStudy, {"cvodes_bdf"}, &extra, &options)) return 0;
  if (times_from.empty()) {
    times_from = options.out_dir + "/table1_linear.json";  // recomputed if absent
  } else if (!std::filesystem::is_regular_file(times_from)) {
    throw std::invalid_argument("--times-from '" + times_from + "': no such file");
  }

  LinearSwitchingParameters parameters;
  if (options.dt > 0) parameters.step = options.dt;
  if (options.quick) parameters.step = 0.05;
  const HybridProblem problem = MakeLinearSwitchingProblem(parameters);
  nlohmann::json table1;
  if (std::filesystem::exists(times_from))
    table1 = nlohmann::json::parse(std::ifstream(times_from));

  ResultFile results(kStudy);
  const std::string csv_path = options.out_dir + "/fig2_linear.csv";
  auto csv = std::make_unique<CsvWriter>(
      csv_path, std::vector<std::string>{"case", "integrator", "phase", "t", "x1", "x2", "u"});
  for (const std::string& name : options.integrators) {
    auto integrator = MakeIntegrator(name, options.integrator_options);
    HybridIlqr solver(*integrator, StudyIlqrOptions(options));
    IlqrSolution fixed;
    const IlqrSummary fixed_summary = solver.Solve(problem, nullptr, &fixed);
    if (!fixed_summary.IsSolutionUsable()) throw std::runtime_error(fixed_summary.BriefReport());
    WriteTrajectory(csv.get(), "complete_fixed", name, problem, fixed);

    TemporalOptions temporal;
    temporal.inner = StudyIlqrOptions(options);
    TemporalOptimizer optimizer(*integrator, temporal);
    TemporalSolution timed;
    const auto& entry = table1.is_object()
                            ? table1.value("table1.complete_timeopt.T", nlohmann::json())
                            : nlohmann::json();
    if (entry.is_object() && entry.contains(name) &&
        table1.value("table1.step", nlohmann::json()).value("all", 0.0) == parameters.step) {
      const std::vector<double> T = entry[name];
      Vector tau(3);
      tau << T[0], T[1] - T[0], T[2] - T[1];
      Progress(kStudy, name + ": complete solution at the switch times of " + times_from);
      IlqrSummary inner;
      if (!optimizer.Evaluate(problem, tau, nullptr, &timed, &inner))
        throw std::runtime_error(inner.BriefReport());
    } else {
      Progress(kStudy,
               name + ": rerunning the paper's descent (no table1_linear result at this step)");
      TemporalOptions descent = temporal;
      descent.method = TemporalMethod::kGradientDescent;
      descent.learning_rate = 3e-3;
      descent.function_tolerance = 1e-6;
      descent.max_iterations = options.quick ? 40 : 3000;
      TemporalOptimizer gd(*integrator, descent);
      const TemporalSummary summary = gd.Solve(problem, nullptr, &timed);
      if (!summary.IsSolutionUsable()) throw std::runtime_error(summary.BriefReport());
    }
    WriteTrajectory(csv.get(), "complete_timeopt", name, timed.problem, timed.solution);
    results.Set("fig2.linear", name,
                {{"J_fixed", fixed.cost()},
                 {"J_timeopt", timed.solution.cost()},
                 {"T_timeopt", ToJson(timed.problem.switch_times())}});
  }
  csv->Commit();  // written before the plot reads it
  results.Set("fig2.linear", "data", csv_path);
  if (options.plots) results.Set("fig2.linear", "figure", options.out_dir + "/fig2_linear.png");
  results.Write(options.out);
  if (options.plots) {
    RunPlotScript("fig2_linear.py", {csv_path, options.out_dir + "/fig2_linear.png"});
  }
  std::printf("written: %s, %s\n", options.out.c_str(), csv_path.c_str());
  return 0;
}

}  // namespace
}  // namespace studies
}  // namespace multiphase

int main(int argc, char** argv) {
  return multiphase::studies::RunStudy(multiphase::studies::Main, argc, argv);
}
