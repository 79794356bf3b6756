#include "studies/study_support.h"

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "integrators/integrator_factory.h"
#include "integrators/validation.h"

extern char** environ;  // the environment the plot scripts inherit

#ifndef MULTIPHASE_SOURCE_DIR
#error "MULTIPHASE_SOURCE_DIR must be defined by the build"
#endif

namespace multiphase {
namespace studies {

namespace po = boost::program_options;

bool ParseStudyOptions(int argc, char** argv, const std::string& study,
                       const std::vector<std::string>& default_integrators,
                       po::options_description* extra, StudyOptions* options) {
  std::string integrators;
  bool no_plots = false;
  std::string joined_defaults;
  for (const auto& name : default_integrators)
    joined_defaults += (joined_defaults.empty() ? "" : ",") + name;
  po::options_description common("Common study options");
  common.add_options()("help", "print this help")(
      "integrator", po::value<std::string>(&integrators)->default_value(joined_defaults),
      "integrators to run, comma-separated (euler, rk4, cvodes_bdf, cvodes_adams)")(
      "dt", po::value<double>(&options->dt)->default_value(0.0),
      "nominal step length in seconds (0: the study's default)")(
      "rtol", po::value<double>(&options->integrator_options.rtol)->default_value(1e-8),
      "CVODES relative tolerance")(
      "atol", po::value<double>(&options->integrator_options.atol)->default_value(1e-10),
      "CVODES absolute tolerance")("threads", po::value<int>(&options->threads)->default_value(2),
                                   "threads for the linearization")(
      "quick", po::bool_switch(&options->quick), "small sizes, for the test suite")(
      "verbose", po::bool_switch(&options->verbose), "a progress line per iLQR iteration")(
      "no-plots", po::bool_switch(&no_plots), "do not draw the figures")(
      "out",
      po::value<std::string>(&options->out)
          ->default_value(std::string(MULTIPHASE_SOURCE_DIR) + "/paper/generated/" + study +
                          ".json"),
      "result file (JSON); CSV data and figures go beside it");
  po::options_description all(study + " options");
  all.add(common);
  if (extra) all.add(*extra);
  po::variables_map vm;
  try {
    // No positional options: a stray word ("--quick extra") is an error, not ignored.
    const po::positional_options_description no_positionals;
    po::store(po::command_line_parser(argc, argv).options(all).positional(no_positionals).run(),
              vm);
    po::notify(vm);
  } catch (const po::error& e) {
    throw std::invalid_argument(std::string(e.what()) + " (see --help)");
  }
  if (vm.count("help")) {
    std::cout << all << "\n";
    return false;
  }
  options->given.clear();
  for (const auto& [name, value] : vm)
    if (!value.defaulted()) options->given.insert(name);
  options->plots = !no_plots;
  options->rtol_given = !vm["rtol"].defaulted();
  options->atol_given = !vm["atol"].defaulted();
  options->integrators.clear();
  std::stringstream list(integrators);
  for (std::string name; std::getline(list, name, ',');) {
    if (name.empty()) continue;
    MakeIntegrator(name, options->integrator_options);  // throws on unknown names / tolerances
    options->integrators.push_back(name);
  }
  if (options->integrators.empty()) {
    throw std::invalid_argument("--integrator '" + integrators + "': expected at least one name");
  }
  if (options->dt < 0.0 || !std::isfinite(options->dt)) {
    throw std::invalid_argument("--dt = " + FormatNumber(options->dt) + ": must be >= 0");
  }
  if (options->threads < 1) {
    throw std::invalid_argument("--threads = " + std::to_string(options->threads) +
                                ": must be >= 1");
  }
  // More threads than cores only adds switching; allowed (results do not depend on it), said once.
  const unsigned cores = std::thread::hardware_concurrency();
  if (cores > 0 && static_cast<unsigned>(options->threads) > cores) {
    std::cerr << study << ": warning: --threads = " << options->threads << " is above the " << cores
              << " hardware threads of this machine\n";
  }
  const std::filesystem::path out(options->out);
  options->out_dir = out.has_parent_path() ? out.parent_path().string() : ".";
  std::filesystem::create_directories(options->out_dir);
  return true;
}

void RequirePositive(const std::string& option, double value) {
  if (!(value > 0.0) || !std::isfinite(value)) {
    throw std::invalid_argument(option + " = " + FormatNumber(value) + ": must be > 0 and finite");
  }
}

void RequireNonNegative(const std::string& option, double value) {
  if (!(value >= 0.0) || !std::isfinite(value)) {
    throw std::invalid_argument(option + " = " + FormatNumber(value) + ": must be >= 0 and finite");
  }
}

void RequireAtLeastOne(const std::string& option, int value) {
  if (value < 1)
    throw std::invalid_argument(option + " = " + std::to_string(value) + ": must be >= 1");
}

int RunStudy(int (*body)(int, char**), int argc, char** argv) {
  try {
    return body(argc, argv);
  } catch (const std::invalid_argument& e) {
    std::cerr << argv[0] << ": " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << argv[0] << ": error: " << e.what() << "\n";
    return 1;
  }
}

void Progress(const std::string& study, const std::string& message) {
  std::cerr << "[" << study << "] " << message << std::endl;
}

IlqrOptions StudyIlqrOptions(const StudyOptions& options, IlqrOptions settings) {
  settings.num_threads = options.threads;
  settings.log_to_stderr = options.verbose;
  return settings;
}

const nlohmann::json& PaperReference() {
  static const nlohmann::json reference = [] {
    const std::string path = std::string(MULTIPHASE_SOURCE_DIR) + "/paper/reference.json";
    std::ifstream in(path);
    if (!in) throw std::runtime_error("cannot read the paper's reference values: " + path);
    return nlohmann::json::parse(in);
  }();
  return reference;
}

nlohmann::json PaperValue(const std::string& id) {
  const auto& reference = PaperReference();
  auto it = reference.find(id);
  if (it == reference.end() || !it->contains("value")) return nullptr;
  return (*it)["value"];
}

ResultFile::ResultFile(std::string study) : study_(std::move(study)) {}

void ResultFile::Set(const std::string& id, const std::string& key, const nlohmann::json& value) {
  if (value.is_number_float() && !std::isfinite(value.get<double>())) {
    throw std::runtime_error("result " + id + " [" + key + "] is not finite");
  }
  results_[id][key] = value;
}

void ResultFile::Write(const std::string& path) const {
  nlohmann::json out = results_;
  for (auto& [id, entry] : out.items()) entry["paper"] = PaperValue(id);
  // Paths under the result file's directory are written relative to it (no machine paths).
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  const std::string dir = (parent.empty() ? std::string(".") : parent.string()) + "/";
  std::function<void(nlohmann::json&)> relative = [&](nlohmann::json& v) {
    if (v.is_structured()) {
      for (auto& child : v) relative(child);
    } else if (v.is_string() && v.get<std::string>().rfind(dir, 0) == 0) {
      v = v.get<std::string>().substr(dir.size());
    }
  };
  relative(out);
  WriteFileAtomically(path, out.dump(2) + "\n");
}

void WriteFileAtomically(const std::string& path, const std::string& content) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  // A device or pipe (/dev/stdout, /dev/full) cannot be replaced by a rename: write it in place.
  const bool in_place = fs::exists(status) && !fs::is_regular_file(status);
  const std::string target = in_place ? path : path + ".tmp." + std::to_string(::getpid());
  {
    std::ofstream file(target, std::ios::binary | std::ios::trunc);
    if (!file) {
      throw std::runtime_error("cannot write " + target + ": " + std::strerror(errno));
    }
    file << content;
    file.flush();
    if (!file) {
      const std::string reason = std::strerror(errno);
      file.close();
      if (!in_place) fs::remove(target, ec);
      throw std::runtime_error("writing " + path + " failed: " + reason);
    }
    file.close();
    if (file.fail()) {
      if (!in_place) fs::remove(target, ec);
      throw std::runtime_error("closing " + path + " failed");
    }
  }
  if (in_place) return;
  fs::rename(target, path, ec);
  if (ec) {
    fs::remove(target, ec);
    throw std::runtime_error("cannot replace " + path + ": " + ec.message());
  }
}

nlohmann::json ToJson(const Eigen::VectorXd& v) {
  return std::vector<double>(v.data(), v.data() + v.size());
}

void RunPlotScript(const std::string& script, const std::vector<std::string>& arguments) {
  // An argument vector, no shell: paths may hold $, `, " or \ (e.g. from --out).
  std::vector<std::string> words = {
      MULTIPHASE_PYTHON, std::string(MULTIPHASE_SOURCE_DIR) + "/studies/plots/" + script};
  words.insert(words.end(), arguments.begin(), arguments.end());
  std::vector<char*> argv;
  for (auto& w : words) argv.push_back(w.data());
  argv.push_back(nullptr);
  std::string command;
  for (const auto& w : words) command += (command.empty() ? "" : " ") + w;
  std::fflush(nullptr);  // the child shares stdout and stderr
  pid_t pid = 0;
  const int spawned = ::posix_spawnp(&pid, argv[0], nullptr, nullptr, argv.data(), environ);
  if (spawned != 0) {
    throw std::runtime_error("cannot start the plot script (" +
                             std::string(std::strerror(spawned)) + "): " + command);
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) {
      throw std::runtime_error("waiting for the plot script failed (" +
                               std::string(std::strerror(errno)) + "): " + command);
    }
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    const std::string how = WIFEXITED(status) ? "exit code " + std::to_string(WEXITSTATUS(status))
                                              : "signal " + std::to_string(WTERMSIG(status));
    throw std::runtime_error("plot script failed (" + how + "): " + command);
  }
}

struct CsvWriter::Impl {
  std::string path;
  std::ostringstream text;
  size_t columns;
  bool committed = false;
};

CsvWriter::CsvWriter(const std::string& path, const std::vector<std::string>& columns)
    : impl_(std::make_unique<Impl>()) {
  impl_->path = path;
  impl_->columns = columns.size();
  Row(columns);
}

CsvWriter::~CsvWriter() {
  // Uncommitted rows are dropped: a run that fails leaves the previous file in place.
  if (!impl_->committed && std::uncaught_exceptions() == 0) {
    std::cerr << "warning: " << impl_->path << " was not written (CsvWriter::Commit not called)\n";
  }
}

void CsvWriter::Row(const std::vector<std::string>& cells) {
  if (cells.size() != impl_->columns) {
    throw std::logic_error("CSV row has " + std::to_string(cells.size()) + " cells: expected " +
                           std::to_string(impl_->columns));
  }
  for (size_t i = 0; i < cells.size(); ++i) impl_->text << (i ? "," : "") << cells[i];
  impl_->text << "\n";
}

void CsvWriter::Commit() {
  WriteFileAtomically(impl_->path, impl_->text.str());
  impl_->committed = true;
}

std::string Cell(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.10g", value);
  return buffer;
}

std::vector<std::string> TrajectoryColumns(const std::vector<std::string>& states,
                                           const std::vector<std::string>& controls) {
  std::vector<std::string> columns = {"run", "integrator", "t", "mode"};
  columns.insert(columns.end(), states.begin(), states.end());
  columns.insert(columns.end(), controls.begin(), controls.end());
  return columns;
}

namespace {

void TrajectoryRow(CsvWriter* csv, const std::string& run, const std::string& integrator, double t,
                   int mode, const Vector& x, const Vector& u, int controls) {
  std::vector<std::string> row = {run, integrator, Cell(t), std::to_string(mode)};
  for (int i = 0; i < x.size(); ++i) row.push_back(Cell(x[i]));
  for (int i = 0; i < controls; ++i) row.push_back(u.size() ? Cell(u[i]) : "nan");
  csv->Row(row);
}

}  // namespace

void WriteSimulationSamples(CsvWriter* csv, const std::string& run, const std::string& integrator,
                            const SimulationResult& result, int controls) {
  for (const SimulationSample& s : result.samples)
    TrajectoryRow(csv, run, integrator, s.time, s.mode, s.x, s.u, controls);
}

void WriteTrajectory(CsvWriter* csv, const std::string& run, const std::string& integrator,
                     const HybridProblem& problem, const Trajectory& trajectory) {
  double t0 = problem.initial_time;
  for (int j = 0; j < problem.phase_count(); ++j) {
    const PhaseTrajectory& pt = trajectory.phases.at(j);
    const double h = problem.phases[j].step_length();
    for (std::size_t k = 0; k < pt.x.size(); ++k) {
      const Vector& u = pt.u[std::min(k, pt.u.size() - 1)];
      TrajectoryRow(csv, run, integrator, t0 + k * h, j, pt.x[k], u, static_cast<int>(u.size()));
    }
    t0 += problem.phases[j].duration;
  }
}

std::vector<std::string> EventColumns(const std::vector<std::string>& states) {
  std::vector<std::string> columns = {"run", "integrator", "t", "event"};
  for (const char* when : {"before_", "after_"})
    for (const std::string& name : states) columns.push_back(when + name);
  return columns;
}

void WriteSimulationEvents(CsvWriter* csv, const std::string& run, const std::string& integrator,
                           const SimulationResult& result,
                           const std::vector<std::string>& event_names) {
  for (const SimulationEvent& e : result.events) {
    std::vector<std::string> row = {run, integrator, Cell(e.time), event_names.at(e.transition)};
    for (int i = 0; i < e.state_before.size(); ++i) row.push_back(Cell(e.state_before[i]));
    for (int i = 0; i < e.state_after.size(); ++i) row.push_back(Cell(e.state_after[i]));
    csv->Row(row);
  }
}

}  // namespace studies
}  // namespace multiphase
