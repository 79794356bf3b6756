// The `multiphase` module: the library's C++ API with numpy arrays for vectors and matrices.
// One binding file per library folder, for hybrid/ one per header group; see python/README.md
// for the conventions.
#include "python/binding_support.h"

PYBIND11_MODULE(multiphase, m) {
  m.doc() =
      "Hybrid iLQR with spatio-temporal optimization of multi-phase movements (Nakanishi, "
      "Radulescu & Vijayakumar, IROS 2013): a thin layer over the C++ library.";
  namespace mp = multiphase::python;
  mp::BindIntegrators(m);
  mp::BindSystem(m);
  mp::BindProblem(m);
  mp::BindPolicy(m);
  mp::BindIlqr(m);
  mp::BindSimulator(m);
  mp::BindCycles(m);
  mp::BindTemporal(m);
  mp::BindModels(m);
  mp::BindSaving(m);
  mp::FreezeEnumDocs(m);
}
