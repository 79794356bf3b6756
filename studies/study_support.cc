#include "studies/study_support.h"

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <fstream>
#include <iostream>
#include <sstream>
#include <stdexcept>

#include "integrators/integrator_factory.h"
#include "integrators/validation.h"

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
  common.add_options()
      ("help", "print this help")
      ("integrator", po::value<std::string>(&integrators)->default_value(joined_defaults),
       "integrators to run, comma-separated (euler, rk4, cvodes_bdf, cvodes_adams)")
      ("dt", po::value<double>(&options->dt)->default_value(0.0),
       "nominal step length in seconds (0: the study's default)")
      ("rtol", po::value<double>(&options->integrator_options.rtol)->default_value(1e-8),
       "CVODES relative tolerance")
      ("atol", po::value<double>(&options->integrator_options.atol)->default_value(1e-10),
       "CVODES absolute tolerance")
      ("threads", po::value<int>(&options->threads)->default_value(2),
       "threads for the linearization")
      ("quick", po::bool_switch(&options->quick), "small sizes, for the test suite")
      ("verbose", po::bool_switch(&options->verbose), "a progress line per iLQR iteration")
      ("no-plots", po::bool_switch(&no_plots), "do not draw the figures")
      ("out", po::value<std::string>(&options->out)->default_value(
                  std::string(MULTIPHASE_SOURCE_DIR) + "/paper/generated/" + study + ".json"),
       "result file (JSON); CSV data and figures go beside it");
  po::options_description all(study + " options");
  all.add(common);
  if (extra) all.add(*extra);
  po::variables_map vm;
  try {
    po::store(po::parse_command_line(argc, argv, all), vm);
    po::notify(vm);
  } catch (const po::error& e) {
    throw std::invalid_argument(std::string(e.what()) + " (see --help)");
  }
  if (vm.count("help")) {
    std::cout << all << "\n";
    return false;
  }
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
    throw std::invalid_argument("--threads = " + std::to_string(options->threads) + ": must be >= 1");
  }
  const std::filesystem::path out(options->out);
  options->out_dir = out.has_parent_path() ? out.parent_path().string() : ".";
  std::filesystem::create_directories(options->out_dir);
  return true;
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

IlqrOptions StudyIlqrOptions(const StudyOptions& options) {
  IlqrOptions ilqr;
  ilqr.num_threads = options.threads;
  ilqr.log_to_stderr = options.verbose;
  return ilqr;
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

void ResultFile::RenamePrefix(const std::string& from, const std::string& to) {
  nlohmann::json renamed = nlohmann::json::object();
  for (auto& [id, entry] : results_.items()) {
    renamed[id.rfind(from, 0) == 0 ? to + id.substr(from.size()) : id] = entry;
  }
  results_ = std::move(renamed);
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
  std::ofstream file(path);
  if (!file) throw std::runtime_error("cannot write " + path);
  file << out.dump(2) << "\n";
}

nlohmann::json ToJson(const Eigen::VectorXd& v) {
  return std::vector<double>(v.data(), v.data() + v.size());
}

void RunPlotScript(const std::string& script, const std::vector<std::string>& arguments) {
  std::string command = std::string("\"") + MULTIPHASE_PYTHON + "\" \"" + MULTIPHASE_SOURCE_DIR +
                        "/studies/plots/" + script + "\"";
  for (const auto& a : arguments) command += " \"" + a + "\"";
  const int status = std::system(command.c_str());
  if (status != 0) {
    throw std::runtime_error("plot script failed (status " + std::to_string(status) + "): " + command);
  }
}

struct CsvWriter::Impl {
  std::ofstream file;
  size_t columns;
};

CsvWriter::CsvWriter(const std::string& path, const std::vector<std::string>& columns)
    : impl_(std::make_unique<Impl>()) {
  impl_->file.open(path);
  if (!impl_->file) throw std::runtime_error("cannot write " + path);
  impl_->columns = columns.size();
  Row(columns);
}

CsvWriter::~CsvWriter() = default;

void CsvWriter::Row(const std::vector<std::string>& cells) {
  if (cells.size() != impl_->columns) {
    throw std::logic_error("CSV row has " + std::to_string(cells.size()) + " cells: expected " +
                           std::to_string(impl_->columns));
  }
  for (size_t i = 0; i < cells.size(); ++i) impl_->file << (i ? "," : "") << cells[i];
  impl_->file << "\n";
}

std::string Cell(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.10g", value);
  return buffer;
}

}  // namespace studies
}  // namespace multiphase
