// What every study program shares: the common command line (Boost.Program_options), progress
// lines on stderr, and the result file of docs/design.md ("Result files"): one JSON object
// keyed by result id, each value {"paper": <reported value or null>, "<integrator>": value}.
#ifndef MULTIPHASE_STUDIES_STUDY_SUPPORT_H_
#define MULTIPHASE_STUDIES_STUDY_SUPPORT_H_

#include <boost/program_options.hpp>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

#include "hybrid/event_simulator.h"
#include "hybrid/ilqr.h"
#include "integrators/integrator.h"

namespace multiphase {
namespace studies {

struct StudyOptions {
  std::vector<std::string> integrators;         // --integrator, repeatable or comma-separated
  IntegratorOptions integrator_options;         // --rtol, --atol
  bool rtol_given = false, atol_given = false;  // set on the command line (else the defaults)
  double dt = 0.0;                              // --dt; 0: the study's default step
  int threads = 2;                              // --threads (linearization)
  bool quick = false;                           // --quick: small sizes, for the test suite
  bool verbose = false;                         // --verbose: a line per iLQR iteration
  bool plots = true;                            // --no-plots: skip the figures
  std::string out;                              // --out: the result file
  std::string out_dir;                          // directory of `out` (for CSV and figures)
  std::set<std::string> given;                  // options set on the command line (not defaulted)
};

// Parses the common options and those of `extra`. Returns false when --help was printed.
// Throws std::invalid_argument on bad values (unknown integrator, non-positive dt, ...).
bool ParseStudyOptions(int argc, char** argv, const std::string& study,
                       const std::vector<std::string>& default_integrators,
                       boost::program_options::options_description* extra, StudyOptions* options);

// Checks of a study's own options, before any work: each throws std::invalid_argument
// ("--learning-rate = 0: must be > 0 and finite") unless value > 0 and finite, >= 0 and
// finite, or >= 1.
void RequirePositive(const std::string& option, double value);
void RequireNonNegative(const std::string& option, double value);
void RequireAtLeastOne(const std::string& option, int value);

// Runs body, turning exceptions into a message on stderr and exit code 1 (2 for bad input).
int RunStudy(int (*body)(int, char**), int argc, char** argv);

// One progress line on stderr, prefixed with the study's name.
void Progress(const std::string& study, const std::string& message);

// A model's iLQR settings (the library's defaults if none) with the study's verbosity and
// threads.
IlqrOptions StudyIlqrOptions(const StudyOptions& options, IlqrOptions settings = {});

class ResultFile {
 public:
  // Loads the paper's values from paper/reference.json.
  explicit ResultFile(std::string study);
  void Set(const std::string& id, const std::string& key, const nlohmann::json& value);
  const nlohmann::json& json() const { return results_; }
  // Writes the results (WriteFileAtomically); every id gets "paper" from the reference (null
  // if not reported). Throws std::runtime_error if the file cannot be written.
  void Write(const std::string& path) const;

 private:
  std::string study_;
  nlohmann::json reference_;
  nlohmann::json results_ = nlohmann::json::object();
};

// The paper's reference values (paper/reference.json).
const nlohmann::json& PaperReference();
// reference[id]["value"], or null.
nlohmann::json PaperValue(const std::string& id);

nlohmann::json ToJson(const Eigen::VectorXd& v);

// Writes content to path so that the old file stays whole until the new one is: into a
// temporary file beside it, flushed and checked, then renamed over it (a path that exists and is
// not a regular file, e.g. /dev/full, is written in place). Throws std::runtime_error naming
// the path and the reason on any failure (a full disk, a missing directory).
void WriteFileAtomically(const std::string& path, const std::string& content);

// Runs studies/plots/<script> with the configured Python (one that imports matplotlib), from an
// argument vector (posix_spawnp, no shell). Throws std::runtime_error if it fails.
void RunPlotScript(const std::string& script, const std::vector<std::string>& arguments);

// A CSV file with a header; rows of numbers and strings. The rows are kept in memory and
// written by Commit() (WriteFileAtomically), so that a study that fails before it leaves the
// previous file untouched.
class CsvWriter {
 public:
  CsvWriter(const std::string& path, const std::vector<std::string>& columns);
  ~CsvWriter();
  void Row(const std::vector<std::string>& cells);
  // Writes the file; throws std::runtime_error on failure.
  void Commit();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};
std::string Cell(double value);

// Trajectory files: columns run, integrator, t, mode, then the states and the controls by name;
// one row per record.
std::vector<std::string> TrajectoryColumns(const std::vector<std::string>& states,
                                           const std::vector<std::string>& controls);
// Every sample of an event-based run, with the control held from it ("nan" where the run had
// none: its final state after an event).
void WriteSimulationSamples(CsvWriter* csv, const std::string& run, const std::string& integrator,
                            const SimulationResult& result, int controls);
// A time-based trajectory of `problem`, one row per state, with the control of the step it
// starts (a phase's last state: the phase's last control).
void WriteTrajectory(CsvWriter* csv, const std::string& run, const std::string& integrator,
                     const HybridProblem& problem, const Trajectory& trajectory);
// Event files: columns run, integrator, t, event, then before_<state> and after_<state>.
std::vector<std::string> EventColumns(const std::vector<std::string>& states);
// One row per event of a run, the event named by event_names[transition].
void WriteSimulationEvents(CsvWriter* csv, const std::string& run, const std::string& integrator,
                           const SimulationResult& result,
                           const std::vector<std::string>& event_names);

}  // namespace studies
}  // namespace multiphase

#endif  // MULTIPHASE_STUDIES_STUDY_SUPPORT_H_
