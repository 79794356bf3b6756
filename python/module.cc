// The `multiphase` module: the library's C++ API with numpy arrays for vectors and matrices.
// One binding file per library folder; see python/README.md for the conventions.
#include "python/binding_support.h"

PYBIND11_MODULE(multiphase, m) {
  m.doc() =
      "Hybrid iLQR with spatio-temporal optimization of multi-phase movements (Nakanishi, "
      "Radulescu & Vijayakumar, IROS 2013): a thin layer over the C++ library.";
  namespace mp = multiphase::python;
  mp::BindIntegrators(m);
  mp::BindHybrid(m);
  mp::BindCycles(m);
  mp::BindTemporal(m);
  mp::BindModels(m);
  mp::BindSaving(m);
  mp::FreezeEnumDocs(m);
}
