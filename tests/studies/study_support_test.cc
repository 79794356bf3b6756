// What the study programs share and must not lose: atomic result files (a failed write is an
// error, a failed run leaves the previous files whole), plot scripts started without a shell,
// and the common command line (stray words are errors).
#include "studies/study_support.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "tests/test_support.h"

namespace multiphase {
namespace studies {
namespace {

namespace fs = std::filesystem;
using testing::Contains;

// A fresh directory under the system's temporary directory, removed afterwards.
class StudySupport : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("multiphase_study_support_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
  static std::string Read(const std::string& path) {
    std::ifstream in(path);
    std::stringstream text;
    text << in.rdbuf();
    return text.str();
  }
  static void WriteText(const std::string& path, const std::string& text) {
    std::ofstream(path) << text;
  }

  fs::path dir_;
};

TEST_F(StudySupport, WriteFileAtomicallyReplacesTheFileAndLeavesNoTemporary) {
  const std::string path = Path("results.json");
  WriteText(path, "old");
  WriteFileAtomically(path, "{\"new\": 1}\n");
  EXPECT_EQ(Read(path), "{\"new\": 1}\n");
  int files = 0;
  for (const auto& entry : fs::directory_iterator(dir_)) {
    ++files;
    EXPECT_EQ(entry.path().filename(), "results.json");
  }
  EXPECT_EQ(files, 1);
}

TEST_F(StudySupport, AFailedWriteThrowsAndKeepsTheOldFile) {
  // /dev/full: every write fails with ENOSPC (a full disk); it used to "succeed" silently.
  try {
    WriteFileAtomically("/dev/full", "{}\n");
    FAIL() << "expected std::runtime_error";
  } catch (const std::runtime_error& e) {
    EXPECT_TRUE(Contains(e.what(), "writing /dev/full failed: No space left on device"));
  }
  EXPECT_TRUE(fs::is_character_file("/dev/full"));  // written in place, never replaced
  EXPECT_THROW(WriteFileAtomically(Path("missing/dir/results.json"), "{}"), std::runtime_error);

  ResultFile results("test");
  results.Set("a.b", "euler", 1.0);
  EXPECT_THROW(results.Write("/dev/full"), std::runtime_error);
}

TEST_F(StudySupport, CsvIsWrittenOnlyOnCommit) {
  const std::string path = Path("data.csv");
  WriteText(path, "previous,run\n1,2\n");
  try {  // a study that fails after it started its CSV
    CsvWriter csv(path, {"a", "b"});
    csv.Row({"3", "4"});
    EXPECT_EQ(Read(path), "previous,run\n1,2\n");  // not truncated when the study starts
    throw std::runtime_error("the study failed");
  } catch (const std::runtime_error&) {
  }
  EXPECT_EQ(Read(path), "previous,run\n1,2\n");
  {
    CsvWriter csv(path, {"a", "b"});
    csv.Row({"3", "4"});
    csv.Commit();
  }
  EXPECT_EQ(Read(path), "a,b\n3,4\n");
  CsvWriter full("/dev/full", {"a"});
  EXPECT_THROW(full.Commit(), std::runtime_error);
}

// The trajectory and event files: one row per record, named columns, "nan" for a control the
// record does not have.
TEST_F(StudySupport, TrajectoryAndEventFilesHoldEveryRecord) {
  EXPECT_EQ(TrajectoryColumns({"y", "v"}, {"u"}),
            (std::vector<std::string>{"run", "integrator", "t", "mode", "y", "v", "u"}));
  EXPECT_EQ(EventColumns({"y", "v"}),
            (std::vector<std::string>{"run", "integrator", "t", "event", "before_y", "before_v",
                                      "after_y", "after_v"}));
  SimulationResult run;
  run.samples = {{0.0, 0, Eigen::Vector2d(1.0, 0.0), Vector::Constant(1, 2.0)},
                 {0.5, 1, Eigen::Vector2d(0.0, -1.0), Vector()}};
  SimulationEvent bounce;
  bounce.time = 0.5;
  bounce.transition = 0;
  bounce.state_before = Eigen::Vector2d(0.0, -1.0);
  bounce.state_after = Eigen::Vector2d(0.0, 0.5);
  run.events = {bounce};
  const std::string samples = Path("samples.csv"), events = Path("events.csv");
  {
    CsvWriter csv(samples, TrajectoryColumns({"y", "v"}, {"u"}));
    WriteSimulationSamples(&csv, "fall", "euler", run, 1);
    csv.Commit();
    CsvWriter event_csv(events, EventColumns({"y", "v"}));
    WriteSimulationEvents(&event_csv, "fall", "euler", run, {"bounce"});
    event_csv.Commit();
  }
  EXPECT_EQ(Read(samples), "run,integrator,t,mode,y,v,u\nfall,euler," + Cell(0.0) + ",0," +
                               Cell(1.0) + "," + Cell(0.0) + "," + Cell(2.0) + "\nfall,euler," +
                               Cell(0.5) + ",1," + Cell(0.0) + "," + Cell(-1.0) + ",nan\n");
  EXPECT_TRUE(Contains(Read(events), "fall,euler," + Cell(0.5) + ",bounce," + Cell(0.0) + "," +
                                         Cell(-1.0) + "," + Cell(0.0) + "," + Cell(0.5) + "\n"));
}

TEST_F(StudySupport, PlotScriptsRunWithoutAShell) {
  // Every shell metacharacter of --out reaches the script as text: nothing is run.
  const std::string marker = Path("INJECTED");
  const std::string hostile = Path("out$(touch " + marker + ")`touch " + marker + "`\"\\.csv");
  try {
    RunPlotScript("fig2_linear.py", {hostile, Path("figure.png")});
    ADD_FAILURE() << "the plot script should fail on a missing CSV";
  } catch (const std::runtime_error& e) {
    EXPECT_TRUE(Contains(e.what(), "plot script failed (exit code"));
  }
  EXPECT_FALSE(fs::exists(marker));
}

TEST_F(StudySupport, StrayWordsAndBadOptionsAreRejected) {
  auto parse = [this](std::vector<std::string> words) {
    words.insert(words.begin(), "study");
    words.push_back("--out");
    words.push_back(Path("study.json"));
    std::vector<char*> argv;
    for (auto& w : words) argv.push_back(w.data());
    StudyOptions options;
    ParseStudyOptions(static_cast<int>(argv.size()), argv.data(), "study", {"euler"}, nullptr,
                      &options);
    return options;
  };
  EXPECT_THROW(parse({"--quick", "extra"}), std::invalid_argument);
  try {
    parse({"--integrator", "cvodes_bdf", "--rtol", "1e-300"});
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_TRUE(Contains(e.what(), "rtol = 1e-300: must be in [1e-15, 1)"));
  }
  const StudyOptions o = parse({"--quick", "--rtol", "1e-6"});
  EXPECT_TRUE(o.quick);
  EXPECT_EQ(o.given.count("rtol"), 1u);
  EXPECT_EQ(o.given.count("atol"), 0u);
  EXPECT_THROW(RequirePositive("--learning-rate", 0.0), std::invalid_argument);
  EXPECT_THROW(RequireNonNegative("--tolerance", -1.0), std::invalid_argument);
  EXPECT_THROW(RequireAtLeastOne("--iterations", 0), std::invalid_argument);
  try {
    RequirePositive("--min-duration", -0.5);
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "--min-duration = -0.5: must be > 0 and finite");
  }
}

TEST_F(StudySupport, ThreadsAboveTheCoresWarnOnce) {
  const unsigned cores = std::thread::hardware_concurrency();
  if (cores == 0) GTEST_SKIP() << "hardware concurrency unknown";
  std::vector<std::string> words = {"study", "--threads", std::to_string(cores + 1), "--out",
                                    Path("study.json")};
  std::vector<char*> argv;
  for (auto& w : words) argv.push_back(w.data());
  StudyOptions options;
  ::testing::internal::CaptureStderr();
  ParseStudyOptions(static_cast<int>(argv.size()), argv.data(), "study", {"euler"}, nullptr,
                    &options);
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_TRUE(Contains(err, "warning: --threads = " + std::to_string(cores + 1)));
  EXPECT_EQ(err.find("warning"), err.rfind("warning"));  // once
}

}  // namespace
}  // namespace studies
}  // namespace multiphase
