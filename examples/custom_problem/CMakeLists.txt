# A hybrid problem defined in its own CMake project, using the library through find_package.
# Configure with -DMultiphase_DIR=<the library's build or install tree (lib/cmake/Multiphase)>.
cmake_minimum_required(VERSION 3.18)
project(CustomProblem LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(Multiphase REQUIRED)

add_executable(custom_problem custom_problem.cc)
target_link_libraries(custom_problem PRIVATE Multiphase::temporal Multiphase::hybrid
                      Multiphase::integrators)
