#include "integrators/sundials_support.h"

#include <cvodes/cvodes.h>

namespace multiphase {

void CheckSundialsFlag(int flag, const char* call, const std::string& detail) {
  if (flag >= 0) return;
  std::string message = std::string(call) + " failed: " + CVodeGetReturnFlagName(flag);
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

}  // namespace multiphase
