// The stiff work-precision map: which integrator reaches J* cheapest on a stiff problem, and at
// which accuracy. The problem is models/servo_joint.h (the project's own fast-actuator LQ
// problem, not from the paper) at alpha h in {0.1, 1, 10, 100, 1000}, h = 0.01: its exact
// zero-order-hold optimum J_ref is known (hybrid/lq_reference.h), so every integrator's error
// |J* - J_ref| / J_ref is measured against the true discrete answer, not against another
// integrator.
//
// For each alpha h and each integrator configuration (euler, rk4, radau5, implicit_euler with
// substeps 1, 2, 4, ..., the implicit ones also with sub-steps growing by kSubstepGrowth;
// cvodes_bdf and cvodes_adams over rtol), HybridIlqr solves from zero
// controls; the work is the solve's wall time, the fastest of a few repeats (the machine is
// shared). An explicit configuration past its stability bound is skipped on the integrator's own
// refusal (the rollout fails with "unstable step"), not by a formula of ours. A fixed-step
// family's sweep stops at the first configuration that reaches the finest accuracy level, at
// the mode's largest substeps (1024, euler and implicit_euler 64; --full: 4096), or after a
// solve slower than 5 s (--full: 20 s): the sizes are in MakeSizes.
//
// Then per alpha h and accuracy level the cheapest configuration reaching it, its cost against
// the cheapest rk4 and cvodes_bdf that do, the benchmark ratios (radau5 against rk4),
// and the time optimization with radau5 on the stiffest problem.
// The notes on the ids are written by the report (studies/stiff_notes.py).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <sstream>
#include <stdexcept>

#include "hybrid/ilqr.h"
#include "hybrid/individual.h"
#include "hybrid/lq_reference.h"
#include "hybrid/rollout.h"
#include "hybrid/step_profile.h"
#include "integrators/integrator_factory.h"
#include "integrators/validation.h"
#include "models/brachiation.h"
#include "models/servo_joint.h"
#include "studies/study_support.h"
#include "temporal/temporal_optimizer.h"

namespace multiphase {
namespace studies {
namespace {

constexpr char kStudy[] = "stiff_servo";
constexpr double kStep = 0.01;  // h of models/servo_joint.h's defaults (1 s in 100 steps)
// The accuracy levels of the map (relative error of J*).
const std::vector<double> kLevels = {1e-4, 1e-5, 1e-6, 1e-8};

struct Config {
  std::string integrator;
  int substeps = 1;     // fixed-step integrators
  double rtol = 0;      // adaptive ones (atol = rtol / 100)
  double growth = 1.0;  // IntegratorOptions::substep_growth
  std::string Label() const {
    if (rtol > 0) return integrator + " rtol " + FormatNumber(rtol);
    return integrator + " substeps " + std::to_string(substeps) +
           (growth != 1.0 ? " growth " + FormatNumber(growth) : "");
  }
  nlohmann::json Setting() const {
    if (rtol > 0) return {{"rtol", rtol}};
    nlohmann::json j = {{"substeps", substeps}};
    if (growth != 1.0) j["substep_growth"] = growth;
    return j;
  }
};

// The growing sub-steps' ratio for the implicit integrators (IntegratorOptions::substep_growth):
// each control jump at a step's start excites the servo, whose transient lasts about 1 / alpha;
// with ratio 2 the first of k sub-steps is h / (2^k - 1), so about log2(alpha h) of them reach
// alpha h_1 ~ 1 where equal ones need alpha h. Not tuned: the sweep runs k = 2, 4, 8, ...
constexpr double kSubstepGrowth = 2.0;
// Growing sub-steps resolve the transient, not the step's slow part (the last stays h / 2), so
// their error levels off; 32 of them put the first at h / 2^32, far below any 1 / alpha here.
constexpr int kMaxGrowingSubsteps = 32;

struct Point {
  Config config;
  double J = 0, error = 0;    // J* and |J* - J_ref| / J_ref
  double discrete_error = 0;  // fixed-step: |J* - J_disc| / J_disc, J_disc the map's own optimum
  double wall_time = 0;       // fastest of the repeats [s]
  int iterations = 0;
  std::string termination;
};

struct Sizes {
  std::vector<double> alpha_h;
  std::vector<int> substeps;  // candidates, ascending
  std::vector<double> tolerances;
  int repeats = 3;
  double max_repeat_seconds = 0.5;  // no further repeat once the repeats took this long
  // The first-order families (euler, implicit_euler) stop at this many substeps: their error
  // halves per doubling, 1e-8 is out of reach, and 1024 substeps take seconds.
  int first_order_max_substeps = std::numeric_limits<int>::max();
  double max_seconds = 5.0;  // a fixed-step family's sweep stops after a solve slower than this
  // cvodes_adams only up to this alpha h: a non-stiff method, its internal steps are bound by
  // stability there (alpha h 100: 2.4-6.8 s a solve, 1000: 10 s), outside make studies' time.
  double adams_max_alpha_h = std::numeric_limits<double>::infinity();
};

HybridProblem ServoProblem(double alpha_h) {
  ServoJointParameters p;
  p.servo_bandwidth = alpha_h / kStep;
  return MakeServoJointProblem(p);
}

std::unique_ptr<Integrator> MakeConfigured(const Config& c) {
  IntegratorOptions o;
  if (c.rtol > 0) {
    o.rtol = c.rtol;
    o.atol = c.rtol * 1e-2;
    // The first iterate is at rest (x = 0, u = 0): without the sensitivities in the error
    // test they come out of a few giant internal steps (integrators/integrator.h).
    o.sensitivity_error_control = true;
  } else {
    o.substeps = c.substeps;
    o.substep_growth = c.growth;
  }
  return MakeIntegrator(c.integrator, o);
}

// One configuration: the solve (repeated for its time), or false if the integrator refused it
// (unstable step) with *refusal set. Any other failure is a point with termination FAILURE, J
// NaN and *refusal its report.
bool Measure(const HybridProblem& problem, double J_ref, const Config& config,
             const IlqrOptions& ilqr_options, int repeats, double max_repeat_seconds, Point* point,
             std::string* refusal) {
  auto integrator = MakeConfigured(config);
  point->config = config;
  point->wall_time = std::numeric_limits<double>::infinity();
  double total = 0;
  for (int r = 0; r < repeats; ++r) {
    HybridIlqr ilqr(*integrator, ilqr_options);
    IlqrSolution solution;
    const auto start = std::chrono::steady_clock::now();
    const IlqrSummary s = ilqr.Solve(problem, nullptr, &solution);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (!s.IsSolutionUsable()) {
      if (s.message.find("unstable step") != std::string::npos) {
        *refusal = s.message;
        return false;
      }
      // Any other failure is a point of the map too (it reaches no accuracy level).
      point->J = point->error = std::numeric_limits<double>::quiet_NaN();
      point->wall_time = seconds;
      point->termination = ToString(s.termination);
      *refusal = s.BriefReport();
      return true;
    }
    point->wall_time = std::min(point->wall_time, seconds);
    point->J = s.final_cost;
    point->iterations = static_cast<int>(s.iterations.size());
    point->termination = ToString(s.termination);
    // A slow solve's time is far above the machine's noise: the repeats stop after
    // max_repeat_seconds of them. Fast ones (a few ms) repeat until 0.1 s of them, at most 20
    // times: their minimum needs more samples.
    total += seconds;
    if (total > max_repeat_seconds) break;
    if (r + 1 == repeats && total < 0.1 && repeats < 20) ++repeats;
  }
  point->error = std::abs(point->J - J_ref) / J_ref;
  if (!integrator->is_adaptive() && point->termination == "CONVERGENCE") {
    const double J_disc = SolveLqExactly(problem, integrator.get()).cost;
    point->discrete_error = std::abs(point->J - J_disc) / J_disc;
  }
  return true;
}

// "1e_6": an accuracy level in a result id (ids allow no '-' or '.').
std::string LevelTag(double level) {
  return "1e_" + std::to_string(static_cast<int>(std::lround(-std::log10(level))));
}

// "ah0p1", "ah100": an alpha h in a result id.
std::string AlphaTag(double alpha_h) {
  std::string s = FormatNumber(alpha_h);
  std::replace(s.begin(), s.end(), '.', 'p');
  return "ah" + s;
}

const Point* Cheapest(const std::vector<Point>& points, double level,
                      const std::string& integrator = "") {
  const Point* best = nullptr;
  for (const Point& p : points) {
    if (!integrator.empty() && p.config.integrator != integrator) continue;
    if (p.termination != "CONVERGENCE" || p.error > level) continue;
    if (!best || p.wall_time < best->wall_time) best = &p;
  }
  return best;
}

nlohmann::json PointJson(const Point* p) {
  if (!p) return nullptr;
  nlohmann::json j = p->config.Setting();
  j["integrator"] = p->config.integrator;
  j["relative_error"] = p->error;
  j["wall_time"] = p->wall_time;
  j["iterations"] = p->iterations;
  return j;
}

const std::vector<std::string> kFixedStep = {"euler", "rk4", "radau5", "implicit_euler"};
const std::vector<std::string> kAdaptive = {"cvodes_bdf", "cvodes_adams"};

// One alpha h: the reference, every family's sweep, and its records.
std::vector<Point> StudyStiffness(double alpha_h, const Sizes& sizes,
                                  const std::vector<std::string>& integrators,
                                  const IlqrOptions& ilqr, CsvWriter* csv, ResultFile* results) {
  const HybridProblem problem = ServoProblem(alpha_h);
  const double J_ref = SolveLqExactly(problem).cost;
  const std::string id = "stiff.servo_" + AlphaTag(alpha_h);
  Progress(kStudy,
           "alpha h " + FormatNumber(alpha_h) + ": exact ZOH optimum J_ref " + FormatNumber(J_ref));
  results->Set(id + ".reference", "exact_zoh",
               {{"J", J_ref}, {"alpha", alpha_h / kStep}, {"h", kStep}, {"alpha_h", alpha_h}});
  std::vector<Point> points;
  std::map<std::string, std::vector<int>> unstable;
  for (const std::string& name : integrators) {
    const bool adaptive = std::count(kAdaptive.begin(), kAdaptive.end(), name) > 0;
    if (name == "cvodes_adams" && alpha_h > sizes.adams_max_alpha_h) {
      Progress(kStudy, "alpha h " + FormatNumber(alpha_h) + " cvodes_adams: left out (--full)");
      continue;
    }
    // The families: each swept until it reaches the finest level (or its time runs out).
    std::vector<std::vector<Config>> families(1);
    if (adaptive) {
      for (double rtol : sizes.tolerances) families[0].push_back({name, 1, rtol});
    } else {
      const bool first_order = name == "euler" || name == "implicit_euler";
      const bool implicit = name == "radau5" || name == "implicit_euler";
      if (implicit) families.emplace_back();
      for (int s : sizes.substeps) {
        if (first_order && s > sizes.first_order_max_substeps) continue;
        families[0].push_back({name, s, 0});
        if (implicit && s > 1 && s <= kMaxGrowingSubsteps)
          families[1].push_back({name, s, 0, kSubstepGrowth});
      }
    }
    for (const std::vector<Config>& configs : families) {
      for (const Config& config : configs) {
        Point p;
        std::string refusal;
        if (!Measure(problem, J_ref, config, ilqr, sizes.repeats, sizes.max_repeat_seconds, &p,
                     &refusal)) {
          Progress(kStudy, "alpha h " + FormatNumber(alpha_h) + " " + config.Label() +
                               ": refused (unstable step)");
          unstable[name].push_back(config.substeps);
          continue;
        }
        Progress(kStudy, "alpha h " + FormatNumber(alpha_h) + " " + config.Label() +
                             ": rel. error " + FormatNumber(p.error) + ", " +
                             FormatNumber(p.wall_time) + " s, " + std::to_string(p.iterations) +
                             " it., " + p.termination +
                             (p.termination == "FAILURE" ? ": " + refusal : std::string()));
        csv->Row({Cell(alpha_h), name, std::to_string(config.substeps), Cell(config.growth),
                  Cell(config.rtol), Cell(p.J), Cell(p.error), Cell(p.discrete_error),
                  Cell(p.wall_time), std::to_string(p.iterations), p.termination});
        points.push_back(p);
        if (!adaptive && (p.error <= kLevels.back() || p.wall_time > sizes.max_seconds)) break;
      }
    }
  }
  // The sweeps, one list per integrator.
  std::map<std::string, nlohmann::json> sweeps;
  for (const Point& p : points) {
    nlohmann::json j = p.config.Setting();
    j["relative_error"] = p.error;
    j["wall_time"] = p.wall_time;
    j["iterations"] = p.iterations;
    j["termination"] = p.termination;
    if (p.config.rtol == 0) j["vs_own_discrete_optimum"] = p.discrete_error;
    sweeps[p.config.integrator].push_back(j);
  }
  for (const auto& [name, list] : sweeps) results->Set(id + ".sweep", name, list);
  for (const auto& [name, list] : unstable) results->Set(id + ".unstable_substeps", name, list);
  // The cheapest per level, overall and per integrator.
  for (double level : kLevels) {
    const std::string cid = id + ".cheapest_" + LevelTag(level);
    const Point* best = Cheapest(points, level);
    results->Set(cid, "best", PointJson(best));
    for (const std::string& name : integrators)
      results->Set(cid, name, PointJson(Cheapest(points, level, name)));
    for (const char* against : {"rk4", "cvodes_bdf"}) {
      const Point* other = Cheapest(points, level, against);
      results->Set(cid, std::string("best_vs_") + against,
                   best && other ? nlohmann::json(best->wall_time / other->wall_time)
                                 : nlohmann::json(nullptr));
    }
    Progress(kStudy, "alpha h " + FormatNumber(alpha_h) + " to " + FormatNumber(level) +
                         ": cheapest " + (best ? best->config.Label() : std::string("none")));
  }
  return points;
}

// The benchmark: the cheapest radau5 over the cheapest rk4 reaching `level`.
void RecordRatio(const std::map<double, std::vector<Point>>& map, double alpha_h, double level,
                 double target, ResultFile* results) {
  const auto it = map.find(alpha_h);
  if (it == map.end()) return;
  const Point* radau = Cheapest(it->second, level, "radau5");
  const Point* rk4 = Cheapest(it->second, level, "rk4");
  const std::string rid =
      "stiff.benchmark.radau5_vs_rk4_" + AlphaTag(alpha_h) + "_" + LevelTag(level);
  const nlohmann::json ratio =
      radau && rk4 ? nlohmann::json(radau->wall_time / rk4->wall_time) : nlohmann::json(nullptr);
  results->Set(rid, "radau5", ratio);
  results->Set(rid, "radau5_config", PointJson(radau));
  results->Set(rid, "rk4_config", PointJson(rk4));
  results->Set(rid, "target", target > 0 ? nlohmann::json(target) : nlohmann::json(nullptr));
  if (target > 0 && !ratio.is_null()) results->Set(rid, "met", ratio.get<double>() <= target);
  Progress(kStudy, rid + ": " + (ratio.is_null() ? "n/a" : FormatNumber(ratio.get<double>())));
  if (!radau || !rk4) return;
  // Where the ratio comes from: the ratio of sub-steps times that of one sub-step's cost (with
  // derivatives, along the exact optimum's trajectory), times that of the iterations.
  const HybridProblem problem = ServoProblem(alpha_h);
  const Controls controls = SolveLqExactly(problem).controls;
  nlohmann::json cost;
  for (const Point* p : {radau, rk4}) {
    auto integrator = MakeConfigured(p->config);
    Trajectory trajectory;
    std::string error;
    if (!TrajectoryEvaluator(*integrator, 1).Rollout(problem, controls, &trajectory, &error))
      throw std::runtime_error(rid + ": rollout failed: " + error);
    const StepProfile profile =
        ProfileSteps(problem, trajectory, *integrator, StepOutput::kDerivatives, 3);
    cost[p->config.integrator] = {
        {"substeps", p->config.substeps},
        {"seconds_per_substep", profile.seconds_per_step / p->config.substeps},
        {"iterations", p->iterations}};
  }
  cost["substep_cost_ratio"] = cost["radau5"]["seconds_per_substep"].get<double>() /
                               cost["rk4"]["seconds_per_substep"].get<double>();
  results->Set(rid, "where_the_time_goes", cost);
}

// The time optimization with radau5 on a stiff servo problem (its dJ/dtau is exact): a unit
// time cost per phase makes the durations a strict minimum (without it, longer phases always
// cost less effort).
void StudyTimeOptimization(double alpha_h, int substeps, const IlqrOptions& ilqr,
                           ResultFile* results) {
  HybridProblem problem = ServoProblem(alpha_h);
  for (Phase& phase : problem.phases) phase.time_cost_weight = 1.0;
  IntegratorOptions o;
  o.substeps = substeps;
  auto radau5 = MakeIntegrator("radau5", o);
  TemporalOptions temporal;
  temporal.inner = ilqr;
  TemporalOptimizer optimizer(*radau5, temporal);
  TemporalSolution solution;
  const TemporalSummary s = optimizer.Solve(problem, nullptr, &solution);
  const std::string rid = "stiff.timeopt_radau5.result";
  results->Set("stiff.timeopt_radau5.termination", "radau5", ToString(s.termination));
  results->Set(rid, "radau5",
               {{"termination", ToString(s.termination)},
                {"alpha_h", alpha_h},
                {"J", s.final_cost},
                {"durations", ToJson(s.final_durations)},
                {"gradient_norm", s.final_gradient_norm},
                {"outer_iterations", static_cast<int>(s.iterations.size())},
                {"inner_iterations", s.num_inner_iterations},
                {"substeps", substeps},
                {"wall_time", s.total_time}});
  Progress(kStudy, rid + ": " + s.BriefReport());
}

// The stiff variant of one of the paper's own models: brachiation (Sec. IV-B) with its servo
// bandwidth alpha (models/brachiation.h, the paper's 50 rad/s) raised to 500 and 5000 rad/s,
// on a 10 ms control grid (alpha h = 0.5, 5, 50), the individual problem at the paper's fixed
// times. Every solve at a bandwidth starts from the same controls: at 50 rad/s the optimum of
// the paper's model by rk4 x4 on this grid from the paper-style first guess
// (BrachiationGuessControls), at the faster ones radau5 x1's optimum from the last: from the
// first guess itself the configurations land in different local optima (50 rad/s: J* 7.27 on
// rk4 x1, 6.754 on rk4 x4), which would measure the path and not the integrator. The reference
// J_ref: radau5 with K equal sub-steps, K = 32 up to alpha h = 5 and 128 above (alpha h_sub
// <= 0.4), its own uncertainty |J(K/2) - J(K)| / J(K) recorded beside it. (Not growing sub-steps:
// their last one stays h / 2 however many there are, so they do not converge to the flow.) The work
// of a configuration is its time per iLQR iteration: from the shared start the iteration counts
// differ with the path (6 to 50 at 50 rad/s, where the start is rk4 x4's own optimum), which
// measures the optimizer, not the integrator; the whole solve's time is recorded beside it.
struct BrachiationPoint {
  Config config;
  double J = 0, error = 0, wall_time = 0;
  int iterations = 0;
  bool converged = false;  // every phase's solve ended CONVERGENCE
  std::string message;
};

HybridProblem BrachiationProblem(double alpha) {
  BrachiationParameters bp;
  bp.servo_bandwidth = Eigen::Vector2d(alpha, alpha);
  BrachiationTaskParameters task;
  task.step = 0.01;
  return MakeBrachiationProblem(bp, task);
}

// The model's settings (BrachiationSolverSettings), with stopping tests tight enough for J* to
// 1e-9: each solve starts near its optimum.
IlqrOptions BrachiationStiffIlqrOptions(int max_iterations) {
  IlqrOptions o = BrachiationSolverSettings().ilqr;
  o.function_tolerance = 1e-12;
  o.expected_reduction_tolerance = 1e-13;
  o.max_iterations = max_iterations;
  o.num_threads = 1;
  return o;
}

// Each phase from guess[phase] (null: the paper-style first guess).
BrachiationPoint SolveBrachiation(const HybridProblem& problem, const Config& config,
                                  const std::vector<Controls>* guess, int max_iterations,
                                  IndividualSolution* solution = nullptr) {
  auto integrator = MakeConfigured(config);
  BrachiationPoint point;
  point.config = config;
  HybridIlqr solver(*integrator, BrachiationStiffIlqrOptions(max_iterations));
  int phase = 0;
  point.converged = true;
  const auto start = std::chrono::steady_clock::now();
  try {
    IndividualSolution ind =
        SolveIndividually(problem, *integrator, [&](HybridProblem* sub, IlqrSolution* out) {
          const Controls first =
              guess ? (*guess)[phase]
                    : Controls{BrachiationGuessControls(sub->phases[0], phase, sub->initial_state)};
          ++phase;
          const IlqrSummary s = solver.Solve(*sub, &first, out);
          point.iterations += static_cast<int>(s.iterations.size());
          point.converged = point.converged && s.termination == IlqrTermination::kConvergence;
          return s;
        });
    point.wall_time =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (!ind.IsSolutionUsable()) {
      point.converged = false;
      point.J = std::numeric_limits<double>::quiet_NaN();
      point.message = ind.message;
    } else {
      point.J = ind.cost();
    }
    if (solution) *solution = std::move(ind);
  } catch (const std::runtime_error& e) {
    point.converged = false;
    point.J = std::numeric_limits<double>::quiet_NaN();
    point.message = e.what();
  }
  return point;
}

nlohmann::json BrachiationPointJson(const BrachiationPoint& p) {
  nlohmann::json j = p.config.Setting();
  j["integrator"] = p.config.integrator;
  j["relative_error"] = std::isfinite(p.error) ? nlohmann::json(p.error) : nullptr;
  j["wall_time"] = p.wall_time;
  j["iterations"] = p.iterations;
  j["time_per_iteration"] = p.wall_time / std::max(1, p.iterations);
  j["converged"] = p.converged;
  return j;
}

// alphas: the servo bandwidths; adaptive: also cvodes_bdf (slow: 120x rk4 a step).
// max_iterations: per phase and solve.
void StudyBrachiation(const std::vector<double>& alphas, bool adaptive, int max_iterations,
                      ResultFile* results) {
  Progress(kStudy, "brachiation: the shared start, rk4 at 50 rad/s from the first guess");
  IndividualSolution start;
  const BrachiationPoint first =
      SolveBrachiation(BrachiationProblem(50.0), {"rk4", 4, 0}, nullptr, max_iterations, &start);
  if (!(first.J > 0)) throw std::runtime_error("brachiation start failed: " + first.message);
  std::vector<Controls> warm;
  const auto keep = [&warm](const IndividualSolution& solution) {
    warm.clear();
    for (const IlqrSolution& phase : solution.phases) warm.push_back(phase.trajectory.controls());
  };
  keep(start);
  for (double alpha : alphas) {
    const std::string id = "stiff.brach_a" + FormatNumber(alpha);
    const HybridProblem problem = BrachiationProblem(alpha);
    if (alpha != 50.0) {
      // A faster servo moves the joints otherwise under the same commands: the start is
      // carried over by radau5 x1 (stable at any alpha h, the cheapest step) from the last one.
      IndividualSolution carried;
      const BrachiationPoint p =
          SolveBrachiation(problem, {"radau5", 1, 0}, &warm, max_iterations, &carried);
      if (!(p.J > 0)) throw std::runtime_error(id + ": the start failed: " + p.message);
      Progress(kStudy, id + ": start by radau5 x1 from the last, " + std::to_string(p.iterations) +
                           " it., " + FormatNumber(p.wall_time) + " s");
      keep(carried);
    }
    const int K = alpha * 0.01 <= 5 ? 32 : 128;
    Progress(kStudy, id + ": reference radau5, " + std::to_string(K / 2) + " and " +
                         std::to_string(K) + " equal sub-steps");
    const BrachiationPoint coarse =
        SolveBrachiation(problem, {"radau5", K / 2, 0}, &warm, max_iterations);
    const BrachiationPoint reference =
        SolveBrachiation(problem, {"radau5", K, 0}, &warm, max_iterations);
    if (!(reference.J > 0) || !reference.converged) {
      throw std::runtime_error(
          id + ": the reference did not converge (J " + FormatNumber(reference.J) + ", " +
          std::to_string(reference.iterations) + " iterations) " + reference.message);
    }
    Progress(kStudy, id + ": J_ref " + FormatNumber(reference.J) + ", uncertainty " +
                         FormatNumber(std::abs(coarse.J - reference.J) / reference.J) + ", " +
                         FormatNumber(reference.wall_time) + " s");
    const double uncertainty = std::abs(coarse.J - reference.J) / reference.J;
    results->Set(id + ".reference", "radau5",
                 {{"J", reference.J},
                  {"substeps", K},
                  {"uncertainty", uncertainty},
                  {"alpha_h", alpha * 0.01},
                  {"wall_time", reference.wall_time}});
    std::vector<std::vector<Config>> families = {{}, {}, {}};
    for (int k : {1, 2, 4, 8, 16, 32, 64, 128}) families[0].push_back({"rk4", k, 0});
    families[1].push_back({"radau5", 1, 0});
    for (int k : {2, 4, 8}) families[1].push_back({"radau5", k, 0, 2.0});
    if (adaptive)
      for (double rtol : {1e-6, 1e-8}) families[2].push_back({"cvodes_bdf", 1, rtol});
    std::vector<BrachiationPoint> points;
    for (const auto& family : families) {
      for (const Config& config : family) {
        BrachiationPoint p = SolveBrachiation(problem, config, &warm, max_iterations);
        if (p.message.find("unstable step") != std::string::npos) {
          Progress(kStudy, id + " " + config.Label() + ": refused (unstable step)");
          continue;
        }
        p.error = std::abs(p.J - reference.J) / reference.J;
        Progress(kStudy, id + " " + config.Label() + ": rel. error " + FormatNumber(p.error) +
                             ", " + FormatNumber(p.wall_time) + " s, " +
                             std::to_string(p.iterations) + " it." +
                             (p.converged ? "" : ", not converged " + p.message));
        points.push_back(p);
        // Down to the reference's own uncertainty, no further.
        if (p.config.rtol == 0 && p.error <= std::max(1e-8, 10 * uncertainty)) break;
      }
    }
    std::map<std::string, nlohmann::json> sweeps;
    for (const BrachiationPoint& p : points)
      sweeps[p.config.integrator].push_back(BrachiationPointJson(p));
    for (const auto& [name, list] : sweeps) results->Set(id + ".sweep", name, list);
    // The cheapest radau5 and rk4 reaching 1e-6 by time per iteration, one solve each.
    const auto per_iteration = [](const BrachiationPoint& p) {
      return p.wall_time / std::max(1, p.iterations);
    };
    const auto cheapest = [&](const std::string& name) -> const BrachiationPoint* {
      const BrachiationPoint* best = nullptr;
      for (const BrachiationPoint& p : points) {
        if (p.config.integrator != name || !p.converged || !(p.error <= 1e-6)) continue;
        if (!best || per_iteration(p) < per_iteration(*best)) best = &p;
      }
      return best;
    };
    const BrachiationPoint* radau = cheapest("radau5");
    const BrachiationPoint* rk4 = cheapest("rk4");
    results->Set(id + ".cheapest_1e_6", "radau5",
                 radau ? BrachiationPointJson(*radau) : nlohmann::json(nullptr));
    results->Set(id + ".cheapest_1e_6", "rk4",
                 rk4 ? BrachiationPointJson(*rk4) : nlohmann::json(nullptr));
    const bool both = radau && rk4;
    results->Set(id + ".cheapest_1e_6", "radau5_vs_rk4",
                 both ? nlohmann::json(per_iteration(*radau) / per_iteration(*rk4))
                      : nlohmann::json(nullptr));
    results->Set(
        id + ".cheapest_1e_6", "radau5_vs_rk4_solve",
        both ? nlohmann::json(radau->wall_time / rk4->wall_time) : nlohmann::json(nullptr));
    Progress(kStudy, id + ": radau5 over rk4 at 1e-6, per iteration: " +
                         (both ? FormatNumber(per_iteration(*radau) / per_iteration(*rk4))
                               : std::string("-")));
  }
}

Sizes MakeSizes(bool quick, bool full) {
  Sizes s;
  if (quick) {
    s.alpha_h = {1, 10};
    s.substeps = {1, 2, 4, 8};
    s.tolerances = {1e-4, 1e-6};
    s.repeats = 1;
    return s;
  }
  s.alpha_h = {0.1, 1, 10, 100, 1000};
  // make studies' default keeps to about 40 s here: every other tolerance, and cvodes_adams
  // only where it is not stiff.
  if (full) {
    s.tolerances = {1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10};
  } else {
    s.tolerances = {1e-4, 1e-6, 1e-8};
    s.adams_max_alpha_h = 10;
  }
  // --full: the powers of 2 and the midpoints between them (1.5 times), up to 4096.
  const int max_substeps = full ? 4096 : 1024;
  for (int k = 1; k <= max_substeps; k *= 2) {
    s.substeps.push_back(k);
    if (full && k >= 2 && k * 3 / 2 <= max_substeps) s.substeps.push_back(k * 3 / 2);
  }
  s.repeats = full ? 5 : 3;
  s.max_repeat_seconds = full ? 5.0 : 0.5;
  s.max_seconds = full ? 20.0 : 5.0;
  if (!full) s.first_order_max_substeps = 64;
  return s;
}

int Main(int argc, char** argv) {
  namespace po = boost::program_options;
  po::options_description extra("Stiff servo options");
  bool full = false, brachiation = false;
  double only_alpha_h = 0;
  extra.add_options()("full", po::bool_switch(&full),
                      "every size: substeps 1, 2, 3, 4, 6, 8, ... up to 4096, rtol 1e-4 to 1e-10 "
                      "by decades, cvodes_adams at every alpha h, 5 repeats")(
      "alpha-h", po::value<double>(&only_alpha_h)->default_value(0),
      "only this alpha h of the mode's list (0: all; for profiling one of them)")(
      "brachiation", po::bool_switch(&brachiation),
      "brachiation with servo bandwidths 50, 500, 5000 rad/s and cvodes_bdf (make studies: 50 "
      "rad/s, rk4 and radau5; on with --full)");
  StudyOptions options;
  if (!ParseStudyOptions(argc, argv, kStudy,
                         {"euler", "rk4", "radau5", "implicit_euler", "cvodes_bdf", "cvodes_adams"},
                         &extra, &options))
    return 0;
  if (full && options.quick) throw std::invalid_argument("--full and --quick exclude each other");
  Sizes sizes = MakeSizes(options.quick, full);
  RequireNonNegative("--alpha-h", only_alpha_h);
  if (only_alpha_h > 0) {
    if (std::count(sizes.alpha_h.begin(), sizes.alpha_h.end(), only_alpha_h) == 0)
      throw std::invalid_argument("--alpha-h " + FormatNumber(only_alpha_h) +
                                  ": not one of this mode's alpha h");
    sizes.alpha_h = {only_alpha_h};
  }
  IlqrOptions ilqr = StudyIlqrOptions(options);

  ResultFile results(kStudy);
  const std::string csv_path = options.out_dir + "/stiff_servo_data.csv";
  auto csv = std::make_unique<CsvWriter>(
      csv_path, std::vector<std::string>{"alpha_h", "integrator", "substeps", "substep_growth",
                                         "rtol", "J", "relative_error", "vs_own_discrete_optimum",
                                         "wall_time", "iterations", "termination"});
  std::map<double, std::vector<Point>> map;
  for (double alpha_h : sizes.alpha_h)
    map[alpha_h] = StudyStiffness(alpha_h, sizes, options.integrators, ilqr, csv.get(), &results);
  csv->Commit();
  results.Set("stiff.data", "csv", "stiff_servo_data.csv");
  // How each solve was timed, which the sweeps' notes state (studies/stiff_notes.py).
  results.Set("stiff.solve_timing", "all",
              {{"repeats", sizes.repeats}, {"max_repeat_seconds", sizes.max_repeat_seconds}});
  // Whether every solve an integrator accepted (not refused as unstable) ended CONVERGENCE.
  for (const std::string& name : options.integrators) {
    bool all = true, any = false;
    for (const auto& [alpha_h, points] : map) {
      for (const Point& p : points) {
        if (p.config.integrator != name) continue;
        any = true;
        all = all && p.termination == "CONVERGENCE";
      }
    }
    if (any) results.Set("stiff.all_converged", name, all);
  }
  RecordRatio(map, 1000, 1e-6, 1.0 / 30, &results);
  RecordRatio(map, 100, 1e-5, 1.0 / 3, &results);
  RecordRatio(map, 10, 1e-6, 0, &results);
  StudyTimeOptimization(options.quick ? 10 : 1000, 1, ilqr, &results);
  // make studies: the paper's 50 rad/s alone (radau5 against rk4 where it is not stiff); the
  // faster servos take the iLQR hundreds of iterations a phase (5000 rad/s: 612 from the
  // 50 rad/s optimum with radau5 x1, and its x32 reference stopped unconverged at 300 a phase),
  // so they run behind --brachiation and --full, with up to 3000.
  if (!options.quick) {
    if (brachiation || full)
      StudyBrachiation({50, 500, 5000}, true, 3000, &results);
    else
      StudyBrachiation({50}, false, 300, &results);
  }
  results.Write(options.out);
  if (options.plots) {
    for (double alpha_h : sizes.alpha_h) {
      RunPlotScript("stiff_servo.py",
                    {csv_path, Cell(alpha_h),
                     options.out_dir + "/stiff_servo_" + AlphaTag(alpha_h) + ".png"});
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
