// A model written in C++ as a functor, compiled into a small extension module and handed to
// multiphase from Python as a Dynamics: exact Jacobians by automatic differentiation, the GIL
// released and the parallel linearization kept, as for the models multiphase binds itself.
//
// The one thing that makes it work across modules: the base class is multiphase's own. Importing
// multiphase first registers multiphase.Dynamics (held by std::shared_ptr) with pybind11; the
// class below derives from it with the same holder, so a CartOnSpringWall object is accepted
// wherever multiphase expects a Dynamics (both modules must be built with the same pybind11 and
// compiler, e.g. Debian's, so that they share pybind11's type registry).
#include <pybind11/pybind11.h>

#include <memory>

#include "cart_wall.h"

namespace py = pybind11;

PYBIND11_MODULE(cart_model, m) {
  m.doc() = "The cart on a spring wall as a C++ model for multiphase (examples/python_cpp_model).";
  py::module_::import("multiphase");  // registers multiphase.Dynamics before it is used below
  py::class_<CartOnSpringWallDynamics, multiphase::Dynamics,
             std::shared_ptr<CartOnSpringWallDynamics>>(
      m, "CartOnSpringWall",
      "x0' = x1, x1' = u - stiffness (x0 - wall): a unit mass, the wall a spring (0: no wall).")
      .def(py::init([](double stiffness, double wall) {
             return std::make_shared<CartOnSpringWallDynamics>(CartOnSpringWall{stiffness, wall});
           }),
           py::arg("stiffness") = 0.0, py::arg("wall") = 1.0)
      .def_property_readonly("stiffness",
                             [](const CartOnSpringWallDynamics& d) { return d.model().stiffness; })
      .def_property_readonly("wall",
                             [](const CartOnSpringWallDynamics& d) { return d.model().wall; });
}
