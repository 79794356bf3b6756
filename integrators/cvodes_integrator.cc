#include "integrators/cvodes_integrator.h"

#include <cvodes/cvodes.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include <cmath>
#include <stdexcept>

#include "core/validation.h"
#include "integrators/step_equations.h"
#include "integrators/sundials_support.h"

namespace multiphase {
namespace {

// What the CVODES callbacks see. Exceptions must not cross the C library: callbacks catch them,
// keep the message and return -1 (unrecoverable); a non-finite right-hand side returns 1 so
// that CVODES retries with a smaller step.
struct CallbackData {
  const StepEquations* equations = nullptr;
  // The step's model, control and length, for the sensitivity right-hand sides.
  const Dynamics* dynamics = nullptr;
  const RunningCost* running_cost = nullptr;
  const Vector* u = nullptr;
  double h = 0;
  int n = 0;  // states of the model; the CVODES state may carry the cost after them
  int m = 0;
  bool cost_in_state = false;  // see CvodesIntegrator::Workspace
  std::string error;
  // The callbacks read the state through views of CVODES's vectors (no copy); the
  // sensitivities are loaded into S, which the products need as one matrix.
  Matrix S, dS;
  Eigen::RowVectorXd dqS;
  // f, fx, fu at model_x and lx, lu at cost_x. The staggered corrector calls the sensitivity
  // right-hand side 2-3 times per internal step at one converged state: those calls reuse one
  // evaluation.
  bool model_valid = false, cost_valid = false;
  Vector model_x, f, cost_x, lx, lu;
  Matrix fx, fu;
  double l = 0;

  void Invalidate() { model_valid = cost_valid = false; }
  // model_x and cost_x are the keys of that reuse: the one copy of a state a callback makes,
  // and only when it evaluates.
  void ModelDerivatives(const ConstVectorRef& at) {
    if (model_valid && at == model_x) return;
    dynamics->Evaluate(at, *u, &f, &fx, &fu);
    CheckDynamicsOutput(*dynamics, &f, &fx, &fu);
    model_x = at;
    model_valid = true;
  }
  void CostDerivatives(const ConstVectorRef& at) {
    if (cost_valid && at == cost_x) return;
    running_cost->Evaluate(at, *u, &l, &lx, &lu, nullptr, nullptr, nullptr);
    CheckRunningCostOutput(*running_cost, &lx, &lu, nullptr, nullptr, nullptr);
    cost_x = at;
    cost_valid = true;
  }
  // The model's outputs, preallocated once per size (the callbacks allocate nothing).
  void SizeOutputs() {
    SizeDynamicsOutput(n, m, &f, &fx, &fu);
    SizeRunningCostOutput(n, m, &lx, &lu, nullptr, nullptr, nullptr);
  }
  // dS/ds = h fx S + [0 | h fu | f] for the parameters (x_k, u_k, h).
  void SensitivityRhs(const ConstVectorRef& at, const Matrix& s, Matrix* ds) {
    ModelDerivatives(at);
    ds->noalias() = h * fx * s;
    ds->middleCols(n, m) += h * fu;
    ds->col(n + m) += f;
  }
  // dqS/ds = h lx' S + [0 | h lu' | l].
  void CostSensitivityRhs(const ConstVectorRef& at, const Matrix& s, Eigen::RowVectorXd* dq) {
    if (running_cost == nullptr) {
      dq->setZero(s.cols());
      return;
    }
    CostDerivatives(at);
    dq->noalias() = h * lx.transpose() * s;
    dq->segment(n, m) += h * lu.transpose();
    (*dq)(n + m) += l;
  }
};

Eigen::Map<Vector> View(N_Vector v) {
  return Eigen::Map<Vector>(N_VGetArrayPointer(v), N_VGetLength(v));
}
// Its first `size` entries (the model's states when the cost rides after them).
Eigen::Map<Vector> View(N_Vector v, int size) {
  return Eigen::Map<Vector>(N_VGetArrayPointer(v), size);
}

template <class Body>
int Guarded(void* user_data, Body body) {
  auto* data = static_cast<CallbackData*>(user_data);
  try {
    return body(*data);
  } catch (const std::exception& e) {
    data->error = e.what();
    return -1;
  }
}

// The model-state rows of the sensitivities (the CVODES state may also carry the cost).
void LoadSensitivities(N_Vector* yS, int count, int n, Matrix* S) {
  for (int i = 0; i < count; ++i) S->col(i) = View(yS[i]).head(n);
}

int StateRhs(realtype, N_Vector y, N_Vector ydot, void* user_data) {
  return Guarded(user_data, [&](CallbackData& d) {
    const auto x = View(y, d.n);
    auto out = View(ydot);
    d.equations->StateRhs(x, out.head(d.n));
    if (d.cost_in_state) out[d.n] = d.equations->CostRhs(x);
    return out.allFinite() ? 0 : 1;
  });
}

int CostRhs(realtype, N_Vector y, N_Vector qdot, void* user_data) {
  return Guarded(user_data, [&](CallbackData& d) {
    const double dq = d.equations->CostRhs(View(y));
    N_VGetArrayPointer(qdot)[0] = dq;
    return std::isfinite(dq) ? 0 : 1;
  });
}

int SensitivityRhs(int count, realtype, N_Vector y, N_Vector, N_Vector* yS, N_Vector* ySdot,
                   void* user_data, N_Vector, N_Vector) {
  return Guarded(user_data, [&](CallbackData& d) {
    const auto x = View(y, d.n);
    LoadSensitivities(yS, count, d.n, &d.S);
    d.SensitivityRhs(x, d.S, &d.dS);
    for (int i = 0; i < count; ++i) View(ySdot[i]).head(d.n) = d.dS.col(i);
    if (d.cost_in_state) {
      d.CostSensitivityRhs(x, d.S, &d.dqS);
      for (int i = 0; i < count; ++i) View(ySdot[i])[d.n] = d.dqS[i];
      if (!d.dqS.allFinite()) return 1;
    }
    return d.dS.allFinite() ? 0 : 1;
  });
}

int CostSensitivityRhs(int count, realtype, N_Vector y, N_Vector* yS, N_Vector, N_Vector* yQSdot,
                       void* user_data, N_Vector, N_Vector) {
  return Guarded(user_data, [&](CallbackData& d) {
    LoadSensitivities(yS, count, d.n, &d.S);
    d.CostSensitivityRhs(View(y, d.n), d.S, &d.dqS);
    for (int i = 0; i < count; ++i) N_VGetArrayPointer(yQSdot[i])[0] = d.dqS[i];
    return d.dqS.allFinite() ? 0 : 1;
  });
}

int RhsJacobian(realtype, N_Vector y, N_Vector, SUNMatrix J, void* user_data, N_Vector, N_Vector,
                N_Vector) {
  return Guarded(user_data, [&](CallbackData& d) {
    // Written into CVODES's dense matrix (column-major, as Eigen's).
    Eigen::Map<Matrix> jacobian(SUNDenseMatrix_Data(J), SUNDenseMatrix_Rows(J),
                                SUNDenseMatrix_Columns(J));
    d.equations->RhsJacobian(View(y), jacobian);
    return jacobian.allFinite() ? 0 : 1;
  });
}

// Keeps CVODES's own error messages for the StepResult instead of printing them.
void KeepErrorMessage(int, const char* module, const char* function, char* message,
                      void* user_data) {
  static_cast<std::string*>(user_data)->assign(std::string(module) + "/" + function + ": " +
                                               message);
}

// Reads CVODES's counters; call it after the step's failure message is kept, since a getter
// that fails reports through the error handler too. linear_solver: false for Adams, whose
// fixed-point corrector has none (CVodeGetNumJacEvals would fail, and format a message, on
// every step).
void RecordStats(void* mem, bool sensitivities, bool linear_solver,
                 CvodesIntegrator::Stats* stats) {
  *stats = CvodesIntegrator::Stats();
  CVodeGetNumSteps(mem, &stats->steps);
  CVodeGetNumRhsEvals(mem, &stats->rhs_evals);
  if (sensitivities) {
    CVodeGetSensNumRhsEvals(mem, &stats->sensitivity_rhs_evals);
    CVodeGetSensNumNonlinSolvIters(mem, &stats->sensitivity_nonlinear_iterations);
  }
  if (linear_solver) {
    CVodeGetNumLinSolvSetups(mem, &stats->linear_setups);
    CVodeGetNumJacEvals(mem, &stats->jacobian_evals);
  }
  CVodeGetNumNonlinSolvIters(mem, &stats->nonlinear_iterations);
  CVodeGetNumErrTestFails(mem, &stats->error_test_failures);
  CVodeGetLastOrder(mem, &stats->last_order);
  CVodeGetActualInitStep(mem, &stats->first_step);
  CVodeGetLastStep(mem, &stats->last_step);
}

}  // namespace

// SUNDIALS objects for one (n, m); members are destroyed in reverse order, context last.
//
// cvodes_bdf integrates the running cost as a CVODES quadrature with quadrature
// sensitivities. cvodes_adams carries it instead as one more state after the model's (its
// gradient then comes from the state sensitivities): with Adams, CVODES 6.4.1 reads
// uninitialized quadrature-sensitivity history when it raises the order (valgrind and
// AddressSanitizer builds showed it, and wrong cost gradients with it), so that path is avoided.
struct CvodesIntegrator::Workspace {
  Workspace(Method method, const IntegratorOptions& options, int state_size, int control_size)
      : n(state_size),
        m(control_size),
        parameters(state_size + control_size + 1),
        cost_in_state(method == Method::kAdams) {
    const int size = n + (cost_in_state ? 1 : 0);
    state = MakeSerialVector(size, context.get());
    // Fused vector operations run the many small sensitivity-vector updates in single loops.
    CheckSundialsFlag(N_VEnableFusedOps_Serial(state.get(), SUNTRUE), "N_VEnableFusedOps_Serial");
    N_VConst(0.0, state.get());
    state_sensitivities = std::make_unique<NVectorArray>(parameters, state.get());
    for (int i = 0; i < parameters; ++i) N_VConst(0.0, (*state_sensitivities)[i]);

    memory.reset(CVodeCreate(method == Method::kBdf ? CV_BDF : CV_ADAMS, context.get()));
    CheckSundialsCreated(memory.get(), "CVodeCreate");
    void* mem = memory.get();
    CheckSundialsFlag(CVodeSetErrHandlerFn(mem, KeepErrorMessage, &solver_message),
                      "CVodeSetErrHandlerFn");
    CheckSundialsFlag(CVodeInit(mem, StateRhs, 0.0, state.get()), "CVodeInit");
    CheckSundialsFlag(CVodeSetUserData(mem, &data), "CVodeSetUserData");
    CheckSundialsFlag(CVodeSStolerances(mem, options.rtol, options.atol), "CVodeSStolerances");
    CheckSundialsFlag(CVodeSetMaxNumSteps(mem, options.max_internal_steps), "CVodeSetMaxNumSteps");
    AttachCorrector(mem, method == Method::kBdf, state.get(), context.get(), &corrector);
    if (method == Method::kBdf) CheckSundialsFlag(CVodeSetJacFn(mem, RhsJacobian), "CVodeSetJacFn");

    // The staggered corrector (the sensitivities corrected after the state has converged,
    // with the state's Newton matrix): CV_SIMULTANEOUS costs more, its iterations running
    // until the state converged. CVODES's defaults for the linear-solver setup are kept (what
    // was measured against both: docs/performance.md).
    CheckSundialsFlag(
        CVodeSensInit(mem, parameters, CV_STAGGERED, SensitivityRhs, state_sensitivities->get()),
        "CVodeSensInit");
    CheckSundialsFlag(CVodeSensEEtolerances(mem), "CVodeSensEEtolerances");
    const booleantype errcon = options.sensitivity_error_control ? SUNTRUE : SUNFALSE;
    CheckSundialsFlag(CVodeSetSensErrCon(mem, errcon), "CVodeSetSensErrCon");
    if (method == Method::kAdams) {
      sensitivity_solver.reset(
          SUNNonlinSol_FixedPointSens(parameters, state.get(), 0, context.get()));
      CheckSundialsCreated(sensitivity_solver.get(), "SUNNonlinSol_FixedPointSens");
      CheckSundialsFlag(CVodeSetNonlinearSolverSensStg(mem, sensitivity_solver.get()),
                        "CVodeSetNonlinearSolverSensStg");
    }
    if (!cost_in_state) {
      cost = MakeSerialVector(1, context.get());
      CheckSundialsFlag(N_VEnableFusedOps_Serial(cost.get(), SUNTRUE), "N_VEnableFusedOps_Serial");
      N_VConst(0.0, cost.get());
      cost_sensitivities = std::make_unique<NVectorArray>(parameters, cost.get());
      for (int i = 0; i < parameters; ++i) N_VConst(0.0, (*cost_sensitivities)[i]);
      CheckSundialsFlag(CVodeQuadInit(mem, CostRhs, cost.get()), "CVodeQuadInit");
      CheckSundialsFlag(CVodeQuadSStolerances(mem, options.rtol, options.atol),
                        "CVodeQuadSStolerances");
      CheckSundialsFlag(CVodeSetQuadErrCon(mem, SUNTRUE), "CVodeSetQuadErrCon");
      CheckSundialsFlag(CVodeQuadSensInit(mem, CostSensitivityRhs, cost_sensitivities->get()),
                        "CVodeQuadSensInit");
      CheckSundialsFlag(CVodeQuadSensEEtolerances(mem), "CVodeQuadSensEEtolerances");
      CheckSundialsFlag(CVodeSetQuadSensErrCon(mem, errcon), "CVodeSetQuadSensErrCon");
    }
    data.n = n;
    data.m = m;
    data.cost_in_state = cost_in_state;
    data.SizeOutputs();
    data.S.resize(n, parameters);
    data.dS.resize(n, parameters);
    final_sensitivities.resize(n, parameters);
    final_cost_sensitivities.resize(parameters);
    dense_state = MakeSerialVector(size, context.get());
    dense_sensitivities = std::make_unique<NVectorArray>(parameters, state.get());
    dense_S.resize(n, parameters);
    SizeRunningCostOutput(n, m, &lx, &lu, &lxx, &lux, &luu);
    cost_hessian.resize(n + m, n + m);
  }

  SundialsContext context;
  const int n, m, parameters;
  const bool cost_in_state;
  NVectorPtr state, cost;
  std::unique_ptr<NVectorArray> state_sensitivities, cost_sensitivities;
  CvodeCorrector corrector;
  SunNonlinearSolverPtr sensitivity_solver;
  CvodeMemoryPtr memory;
  CallbackData data;
  std::string solver_message;
  Matrix final_sensitivities;  // S(1) and qS(1), read out after the solve
  Eigen::RowVectorXd final_cost_sensitivities;
  // The step-cost Hessian's quadrature (see DoStep): CVODES's dense output at the Gauss nodes
  // of each internal step, l's Hessian blocks there and the (n + m) x (n + m) sum.
  NVectorPtr dense_state;
  std::unique_ptr<NVectorArray> dense_sensitivities;
  Matrix dense_S, lxx, lux, luu, lxx_S, lux_S, cost_hessian;
  Vector lx, lu;
};

CvodesIntegrator::CvodesIntegrator(Method method, const IntegratorOptions& options)
    : method_(method), options_(options) {
  std::string error;
  if (!options_.IsValid(&error)) {
    throw std::invalid_argument("integrator options for " + name() + ": " + error);
  }
  if (options_.substeps != 1) {
    throw std::invalid_argument("integrator options for " + name() +
                                ": substeps = " + std::to_string(options_.substeps) +
                                ": must be 1 (an adaptive integrator chooses its own internal "
                                "steps; substeps are the fixed-step integrators')");
  }
  if (options_.substep_growth != 1.0) {
    throw std::invalid_argument("integrator options for " + name() +
                                ": substep_growth = " + FormatNumber(options_.substep_growth) +
                                ": must be 1 (an adaptive integrator has no sub-steps)");
  }
}

CvodesIntegrator::~CvodesIntegrator() = default;

std::string CvodesIntegrator::name() const {
  return method_ == Method::kBdf ? "cvodes_bdf" : "cvodes_adams";
}

std::unique_ptr<Integrator> CvodesIntegrator::Clone() const {
  return std::make_unique<CvodesIntegrator>(method_, options_);
}

CvodesIntegrator::Workspace& CvodesIntegrator::WorkspaceFor(int n, int m) {
  if (!workspace_ || workspace_->n != n || workspace_->m != m) {
    workspace_.reset();
    workspace_ = std::make_unique<Workspace>(method_, options_, n, m);
  }
  return *workspace_;
}

bool CvodesIntegrator::DoStep(const Dynamics& dynamics, const RunningCost* running_cost,
                              const Vector& x, const Vector& u, double h, StepOutput output,
                              StepResult* result) {
  const int n = dynamics.state_size(), m = dynamics.control_size();
  Workspace& ws = WorkspaceFor(n, m);
  void* mem = ws.memory.get();
  const StepEquations equations(dynamics, running_cost, u, h);
  ws.data.equations = &equations;
  ws.data.dynamics = &dynamics;
  ws.data.running_cost = running_cost;
  ws.data.u = &u;
  ws.data.h = h;
  ws.data.Invalidate();
  ws.data.error.clear();
  ws.solver_message.clear();
  const bool derivatives = output == StepOutput::kDerivatives;

  auto state = View(ws.state.get());
  state.head(n) = x;
  if (ws.cost_in_state) state[n] = 0.0;
  CheckSundialsFlag(CVodeReInit(mem, 0.0, ws.state.get()), "CVodeReInit");
  if (!ws.cost_in_state) {
    N_VConst(0.0, ws.cost.get());
    CheckSundialsFlag(CVodeQuadReInit(mem, ws.cost.get()), "CVodeQuadReInit");
  }
  if (derivatives) {
    for (int i = 0; i < ws.parameters; ++i) {  // S(0) = [I | 0 | 0]
      auto column = View((*ws.state_sensitivities)[i]);
      column.setZero();
      if (i < n) column[i] = 1.0;
    }
    CheckSundialsFlag(CVodeSensReInit(mem, CV_STAGGERED, ws.state_sensitivities->get()),
                      "CVodeSensReInit");
    if (!ws.cost_in_state) {
      for (int i = 0; i < ws.parameters; ++i) N_VConst(0.0, (*ws.cost_sensitivities)[i]);
      CheckSundialsFlag(CVodeQuadSensReInit(mem, ws.cost_sensitivities->get()),
                        "CVodeQuadSensReInit");
    }
  } else {
    CheckSundialsFlag(CVodeSensToggleOff(mem), "CVodeSensToggleOff");
  }
  // The stop time keeps CVODES from stepping past s = 1, where u changes.
  CheckSundialsFlag(CVodeSetStopTime(mem, 1.0), "CVodeSetStopTime");
  // Every step restarts, value steps too: one integration continued across the step
  // boundaries would carry the BDF history across the jump of f where u changes, which costs
  // far more accuracy than the restarts cost steps. CVODES must be reinitialized where the
  // right-hand side jumps (docs/performance.md).
  //
  // No CVodeSetInitStep: CVODES's own first step is tiny (bound by the cost quadrature that
  // starts at 0), but it may grow fast, and the order ramp after each restart (order 1, then
  // one order up at most every q + 1 steps) is what costs the steps, not the first step (a
  // first step estimated from x'' changed nothing: docs/performance.md).

  realtype s = 0.0;
  int flag = 0;
  const bool cost_hessian = derivatives && running_cost != nullptr;
  if (!cost_hessian) {
    flag = CVode(mem, 1.0, ws.state.get(), &s, CV_NORMAL);
  } else {
    // The step-cost Hessian for the backward pass, exact up to the tolerance: c is the integral
    // of h l(x(s), u) over [0, 1], so its Gauss-Newton Hessian in (x_k, u_k) is the integral of
    // h D(s)' H(s) D(s), D = [S_x S_u; 0 I] and H the Hessian blocks of l along the flow. The
    // internal steps one at a time (the same steps CV_NORMAL takes to the stop time), each
    // followed by a two-point Gauss-Legendre rule on CVODES's interpolating polynomials of the
    // state and the sensitivities (CVodeGetDky, CVodeGetSensDky).
    ws.cost_hessian.setZero();
    realtype previous = 0.0;
    while (s < 1.0) {
      flag = CVode(mem, 1.0, ws.state.get(), &s, CV_ONE_STEP);
      if (flag < 0) break;
      AccumulateCostHessian(ws, *running_cost, u, h, previous, s);
      previous = s;
    }
  }
  ws.data.equations = nullptr;
  if (flag < 0) {  // CVODES's message first: any later call may overwrite it
    result->message = name() + ": CVode failed: " + CvodeFlagName(flag);
    if (!ws.data.error.empty()) result->message += " (" + ws.data.error + ")";
    if (!ws.solver_message.empty()) result->message += " (" + ws.solver_message + ")";
  }
  RecordStats(mem, derivatives, method_ == Method::kBdf, &last_stats_);
  if (flag < 0) return false;
  result->x_next = state.head(n);
  if (ws.cost_in_state) {
    result->cost = state[n];
  } else {
    CheckSundialsFlag(CVodeGetQuad(mem, &s, ws.cost.get()), "CVodeGetQuad");
    result->cost = N_VGetArrayPointer(ws.cost.get())[0];
  }
  if (!derivatives) return true;

  CheckSundialsFlag(CVodeGetSens(mem, &s, ws.state_sensitivities->get()), "CVodeGetSens");
  Matrix& S = ws.final_sensitivities;
  LoadSensitivities(ws.state_sensitivities->get(), ws.parameters, n, &S);
  Eigen::RowVectorXd& qS = ws.final_cost_sensitivities;
  if (ws.cost_in_state) {
    for (int i = 0; i < ws.parameters; ++i) qS[i] = View((*ws.state_sensitivities)[i])[n];
  } else {
    CheckSundialsFlag(CVodeGetQuadSens(mem, &s, ws.cost_sensitivities->get()), "CVodeGetQuadSens");
    for (int i = 0; i < ws.parameters; ++i) {
      qS[i] = N_VGetArrayPointer((*ws.cost_sensitivities)[i])[0];
    }
  }
  result->A = S.leftCols(n);
  result->B = S.middleCols(n, m);
  result->cost_x = qS.head(n).transpose();
  result->cost_u = qS.segment(n, m).transpose();
  // F_h and dc/dh are sensitivities too, although the model is autonomous and the exact flow
  // gives dF/dh = f(x_next, u), dc/dh = l(x_next, u) without one. Those are the derivatives of
  // the exact flow; the sensitivity, on CVODES's own steps, is the derivative of the map it
  // computed, and the outer loop needs the gradient of the J it sees (with f(x_next) it took
  // twice the iterations: docs/performance.md).
  result->F_h = S.col(n + m);
  result->cost_h = qS[n + m];
  if (cost_hessian) {
    result->cost_xx = ws.cost_hessian.topLeftCorner(n, n);
    result->cost_ux = ws.cost_hessian.bottomLeftCorner(m, n);
    result->cost_uu = ws.cost_hessian.bottomRightCorner(m, m);
  }
  return true;
}

void CvodesIntegrator::AccumulateCostHessian(Workspace& ws, const RunningCost& running_cost,
                                             const Vector& u, double h, double from, double to) {
  // Two-point Gauss-Legendre nodes on [0, 1] (exact for cubics; the internal steps are short
  // enough for the state's tolerance, and the stiff LQ family's first step meets its expected
  // reduction to 1e-5 with them): each node costs a dense output of every sensitivity and a
  // Hessian of l, a quarter of a cvodes_bdf derivative step on the 8 x 2 model with three.
  static const double kNodes[2] = {0.5 - 0.5 / std::sqrt(3.0), 0.5 + 0.5 / std::sqrt(3.0)};
  static constexpr double kWeights[2] = {0.5, 0.5};
  void* mem = ws.memory.get();
  const int n = ws.n, m = ws.m;
  const ConstVectorRef uv(u);
  for (int g = 0; g < 2; ++g) {
    const double s = from + kNodes[g] * (to - from);
    CheckSundialsFlag(CVodeGetDky(mem, s, 0, ws.dense_state.get()), "CVodeGetDky");
    CheckSundialsFlag(CVodeGetSensDky(mem, s, 0, ws.dense_sensitivities->get()), "CVodeGetSensDky");
    LoadSensitivities(ws.dense_sensitivities->get(), ws.parameters, n, &ws.dense_S);
    double l = 0.0;
    running_cost.Evaluate(ConstVectorRef(View(ws.dense_state.get(), n)), uv, &l, &ws.lx, &ws.lu,
                          &ws.lxx, &ws.lux, &ws.luu);
    CheckRunningCostOutput(running_cost, &ws.lx, &ws.lu, &ws.lxx, &ws.lux, &ws.luu);
    const auto Sz = ws.dense_S.leftCols(n + m);  // d x(s) / d(x_k, u_k)
    ws.lxx_S.noalias() = ws.lxx * Sz;
    ws.lux_S.noalias() = ws.lux * Sz;
    const double w = kWeights[g] * (to - from) * h;
    ws.cost_hessian.noalias() += w * (Sz.transpose() * ws.lxx_S);
    ws.cost_hessian.bottomRows(m) += w * ws.lux_S;
    ws.cost_hessian.rightCols(m) += w * ws.lux_S.transpose();
    ws.cost_hessian.bottomRightCorner(m, m) += w * ws.luu;
  }
}

}  // namespace multiphase
