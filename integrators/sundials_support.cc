#include "integrators/sundials_support.h"

#include <cstdlib>

#include <cvodes/cvodes.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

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

void AttachCorrector(void* mem, bool newton, N_Vector like, SUNContext context,
                     CvodeCorrector* parts) {
  if (newton) {
    const auto n = N_VGetLength(like);
    parts->jacobian.reset(SUNDenseMatrix(n, n, context));
    CheckSundialsCreated(parts->jacobian.get(), "SUNDenseMatrix");
    parts->linear_solver.reset(SUNLinSol_Dense(like, parts->jacobian.get(), context));
    CheckSundialsCreated(parts->linear_solver.get(), "SUNLinSol_Dense");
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
