// SUNDIALS plumbing shared by the CVODES step integrator and the event-based simulator: the one
// checker every SUNDIALS return flag goes through, and RAII owners of SUNDIALS objects.
#ifndef MULTIPHASE_INTEGRATORS_SUNDIALS_SUPPORT_H_
#define MULTIPHASE_INTEGRATORS_SUNDIALS_SUPPORT_H_

#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sundials/sundials_linearsolver.h>
#include <sundials/sundials_matrix.h>
#include <sundials/sundials_nonlinearsolver.h>

#include <memory>
#include <stdexcept>
#include <string>

namespace multiphase {

// A SUNDIALS call returned a negative flag.
class SundialsError : public std::runtime_error {
 public:
  SundialsError(int flag, const std::string& message) : std::runtime_error(message), flag_(flag) {}
  int flag() const { return flag_; }

 private:
  int flag_;
};

// The name of a CVODES return flag (CVodeGetReturnFlagName, whose buffer this frees).
std::string CvodeFlagName(int flag);
// Throws SundialsError("<call> failed: <CvodeFlagName(flag)> <detail>") if flag < 0.
void CheckSundialsFlag(int flag, const char* call, const std::string& detail = "");
// Throws SundialsError if a SUNDIALS constructor returned null.
void CheckSundialsCreated(const void* object, const char* call);

// Owns a SUNContext.
class SundialsContext {
 public:
  SundialsContext();
  ~SundialsContext();
  SundialsContext(const SundialsContext&) = delete;
  SundialsContext& operator=(const SundialsContext&) = delete;
  SUNContext get() const { return context_; }

 private:
  SUNContext context_ = nullptr;
};

struct NVectorDeleter {
  void operator()(N_Vector v) const { N_VDestroy(v); }
};
struct SunMatrixDeleter {
  void operator()(SUNMatrix a) const { SUNMatDestroy(a); }
};
struct SunLinearSolverDeleter {
  void operator()(SUNLinearSolver s) const { SUNLinSolFree(s); }
};
struct SunNonlinearSolverDeleter {
  void operator()(SUNNonlinearSolver s) const { SUNNonlinSolFree(s); }
};
struct CvodeMemoryDeleter {
  void operator()(void* mem) const;
};

using NVectorPtr = std::unique_ptr<std::remove_pointer_t<N_Vector>, NVectorDeleter>;
using SunMatrixPtr = std::unique_ptr<std::remove_pointer_t<SUNMatrix>, SunMatrixDeleter>;
using SunLinearSolverPtr =
    std::unique_ptr<std::remove_pointer_t<SUNLinearSolver>, SunLinearSolverDeleter>;
using SunNonlinearSolverPtr =
    std::unique_ptr<std::remove_pointer_t<SUNNonlinearSolver>, SunNonlinearSolverDeleter>;
using CvodeMemoryPtr = std::unique_ptr<void, CvodeMemoryDeleter>;

// Owns an array of N_Vectors cloned from a template.
class NVectorArray {
 public:
  NVectorArray(int count, N_Vector like);
  ~NVectorArray();
  NVectorArray(const NVectorArray&) = delete;
  NVectorArray& operator=(const NVectorArray&) = delete;
  N_Vector* get() const { return vectors_; }
  N_Vector operator[](int i) const { return vectors_[i]; }
  int size() const { return count_; }

 private:
  N_Vector* vectors_ = nullptr;
  int count_ = 0;
};

NVectorPtr MakeSerialVector(int length, SUNContext context);

// The corrector of a CVODES memory created for `newton ? CV_BDF-style Newton : fixed point`:
// Newton iteration with a dense direct linear solver on n x n (the caller may add a Jacobian
// function), or fixed-point (functional) iteration. The objects are owned by `parts`, which
// must outlive the memory's use.
struct CvodeCorrector {
  SunMatrixPtr jacobian;
  SunLinearSolverPtr linear_solver;
  SunNonlinearSolverPtr nonlinear_solver;
};
void AttachCorrector(void* cvode_memory, bool newton, N_Vector like, SUNContext context,
                     CvodeCorrector* parts);

}  // namespace multiphase

#endif  // MULTIPHASE_INTEGRATORS_SUNDIALS_SUPPORT_H_
