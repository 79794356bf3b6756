#include "integrators/sundials_support.h"

#include <cvodes/cvodes.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <vector>

namespace multiphase {

std::string CvodeFlagName(int flag) {
  char* name = CVodeGetReturnFlagName(flag);  // malloc'ed by CVODES
  std::string result = name ? name : "unknown flag " + std::to_string(flag);
  std::free(name);
  return result;
}

void CheckSundialsFlag(int flag, const char* call, const std::string& detail) {
  if (flag >= 0) return;
  std::string message = std::string(call) + " failed: " + CvodeFlagName(flag);
  if (!detail.empty()) message += " (" + detail + ")";
  throw SundialsError(flag, message);
}

void CheckSundialsCreated(const void* object, const char* call) {
  if (object == nullptr) throw SundialsError(-1, std::string(call) + " returned null");
}

SundialsContext::SundialsContext() {
  CheckSundialsFlag(SUNContext_Create(nullptr, &context_), "SUNContext_Create");
}

SundialsContext::~SundialsContext() { SUNContext_Free(&context_); }

void CvodeMemoryDeleter::operator()(void* mem) const { CVodeFree(&mem); }

NVectorArray::NVectorArray(int count, N_Vector like) : count_(count) {
  vectors_ = N_VCloneVectorArray(count, like);
  CheckSundialsCreated(vectors_, "N_VCloneVectorArray");
}

NVectorArray::~NVectorArray() { N_VDestroyVectorArray(vectors_, count_); }

NVectorPtr MakeSerialVector(int length, SUNContext context) {
  N_Vector v = N_VNew_Serial(length, context);
  CheckSundialsCreated(v, "N_VNew_Serial");
  return NVectorPtr(v);
}

namespace {

// Dense LU with partial pivoting, factored in place in the SUNDIALS dense matrix (column-major)
// as SUNLinSol_Dense does, but with tight loops: in a CVODES step with forward sensitivities
// nearly every linear solve is one small back-substitution (one per sensitivity per corrector
// iteration), and Debian's SUNDlsMat_denseGETRS took several times what these loops take
// (docs/performance.md).
struct SmallDenseLu {
  std::vector<sunindextype> pivots;
  sunindextype last_flag = 0;
};

SmallDenseLu* Content(SUNLinearSolver s) { return static_cast<SmallDenseLu*>(s->content); }

int SmallDenseLuSetup(SUNLinearSolver s, SUNMatrix a) {
  SmallDenseLu& lu = *Content(s);
  const sunindextype n = SUNDenseMatrix_Rows(a);
  realtype* m = SUNDenseMatrix_Data(a);
  lu.pivots.resize(n);
  for (sunindextype k = 0; k < n; ++k) {
    realtype* col = m + k * n;
    sunindextype p = k;
    for (sunindextype i = k + 1; i < n; ++i) {
      if (std::abs(col[i]) > std::abs(col[p])) p = i;
    }
    lu.pivots[k] = p;
    if (col[p] == 0.0) return lu.last_flag = k + 1;  // singular: recoverable for CVODES
    if (p != k) {
      for (sunindextype j = 0; j < n; ++j) std::swap(m[j * n + k], m[j * n + p]);
    }
    const realtype inverse = 1.0 / col[k];
    for (sunindextype i = k + 1; i < n; ++i) col[i] *= inverse;
    for (sunindextype j = k + 1; j < n; ++j) {
      realtype* cj = m + j * n;
      const realtype akj = cj[k];
      if (akj == 0.0) continue;
      for (sunindextype i = k + 1; i < n; ++i) cj[i] -= col[i] * akj;
    }
  }
  return lu.last_flag = SUNLS_SUCCESS;
}

int SmallDenseLuSolve(SUNLinearSolver s, SUNMatrix a, N_Vector x, N_Vector b, realtype) {
  const SmallDenseLu& lu = *Content(s);
  const sunindextype n = SUNDenseMatrix_Rows(a);
  const realtype* m = SUNDenseMatrix_Data(a);
  realtype* v = N_VGetArrayPointer(x);
  if (x != b) std::copy(N_VGetArrayPointer(b), N_VGetArrayPointer(b) + n, v);
  for (sunindextype k = 0; k < n; ++k) {  // P, then L (unit diagonal), column by column
    std::swap(v[k], v[lu.pivots[k]]);
    const realtype vk = v[k];
    const realtype* col = m + k * n;
    for (sunindextype i = k + 1; i < n; ++i) v[i] -= col[i] * vk;
  }
  for (sunindextype k = n - 1; k >= 0; --k) {  // U
    const realtype* col = m + k * n;
    v[k] /= col[k];
    const realtype vk = v[k];
    for (sunindextype i = 0; i < k; ++i) v[i] -= col[i] * vk;
  }
  return SUNLS_SUCCESS;
}

SUNLinearSolver_Type SmallDenseLuType(SUNLinearSolver) { return SUNLINEARSOLVER_DIRECT; }
SUNLinearSolver_ID SmallDenseLuId(SUNLinearSolver) { return SUNLINEARSOLVER_CUSTOM; }
sunindextype SmallDenseLuLastFlag(SUNLinearSolver s) { return Content(s)->last_flag; }
int SmallDenseLuFree(SUNLinearSolver s) {
  if (s == nullptr) return SUNLS_SUCCESS;
  delete Content(s);
  s->content = nullptr;
  SUNLinSolFreeEmpty(s);
  return SUNLS_SUCCESS;
}

SUNLinearSolver MakeSmallDenseLu(SUNContext context) {
  SUNLinearSolver s = SUNLinSolNewEmpty(context);
  CheckSundialsCreated(s, "SUNLinSolNewEmpty");
  s->content = new SmallDenseLu;
  s->ops->gettype = SmallDenseLuType;
  s->ops->getid = SmallDenseLuId;
  s->ops->setup = SmallDenseLuSetup;
  s->ops->solve = SmallDenseLuSolve;
  s->ops->lastflag = SmallDenseLuLastFlag;
  s->ops->free = SmallDenseLuFree;
  return s;
}

}  // namespace

void AttachCorrector(void* mem, bool newton, N_Vector like, SUNContext context,
                     CvodeCorrector* parts) {
  if (newton) {
    const auto n = N_VGetLength(like);
    parts->jacobian.reset(SUNDenseMatrix(n, n, context));
    CheckSundialsCreated(parts->jacobian.get(), "SUNDenseMatrix");
    parts->linear_solver.reset(MakeSmallDenseLu(context));
    CheckSundialsFlag(CVodeSetLinearSolver(mem, parts->linear_solver.get(), parts->jacobian.get()),
                      "CVodeSetLinearSolver");
  } else {
    parts->nonlinear_solver.reset(SUNNonlinSol_FixedPoint(like, 0, context));
    CheckSundialsCreated(parts->nonlinear_solver.get(), "SUNNonlinSol_FixedPoint");
    CheckSundialsFlag(CVodeSetNonlinearSolver(mem, parts->nonlinear_solver.get()),
                      "CVodeSetNonlinearSolver");
  }
}

}  // namespace multiphase
