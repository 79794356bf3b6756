# A model written as a C++ functor, compiled into a Python extension module (cart_model) that
# hands it to multiphase as a Dynamics, and the same problem solved by a C++ program
# (cart_wall_timing), the reference of cart_wall.py's timings.
#
#   cmake -S examples/python_cpp_model -B build-cart -DMultiphase_DIR=$PWD/build
#   cmake --build build-cart
#   PYTHONPATH=$PWD/build/python:$PWD/build-cart python3 examples/python_cpp_model/cart_wall.py
#
# Build it for the interpreter multiphase was built for (-DPython3_EXECUTABLE=..., the
# MULTIPHASE_PYTHON of its CMakeCache.txt) and with the same pybind11 (Debian's pybind11-dev).
cmake_minimum_required(VERSION 3.18)
project(PythonCppModel LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)  # a model's speed is the point
endif()

find_package(Multiphase REQUIRED)
find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.6 CONFIG REQUIRED)

# The extension module: importable as cart_model from this build directory.
pybind11_add_module(cart_model MODULE NO_EXTRAS cart_model.cc)
target_link_libraries(cart_model PRIVATE Multiphase::hybrid Multiphase::integrators)
# GCC 12's false maybe-uninitialized in pybind11's Eigen caster (as in multiphase's python/).
target_compile_options(cart_model PRIVATE $<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>)

add_executable(cart_wall_timing cart_wall_timing.cc)
target_link_libraries(cart_wall_timing PRIVATE Multiphase::temporal Multiphase::hybrid
                      Multiphase::integrators)
