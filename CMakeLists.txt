cmake_minimum_required(VERSION 3.18)
project(Multiphase VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Hybrid iLQR with spatio-temporal optimization of multi-phase movements")

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(MULTIPHASE_BUILD_TESTS "Build the GoogleTest suite" ON)
option(MULTIPHASE_BUILD_STUDIES "Build the studies that rerun the paper" ON)
option(MULTIPHASE_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(MULTIPHASE_BUILD_PYTHON "Build the multiphase Python module (pybind11)" ON)
option(MULTIPHASE_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(MULTIPHASE_WERROR "Treat compiler warnings as errors (CI's sanitizer build)" OFF)

# The same warnings on every target of the project (libraries, studies, tests, benchmarks);
# the dependencies' headers are system headers, so their warnings stay out.
add_compile_options(-Wall -Wextra -Wpedantic -Wshadow)
if(MULTIPHASE_WERROR)
  add_compile_options(-Werror)
endif()

if(MULTIPHASE_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
  # Eigen's assertions (sizes, indices) on: the sanitizer tree checks what Release trusts.
  foreach(config RELEASE RELWITHDEBINFO MINSIZEREL)
    string(REGEX REPLACE "(^| )-DNDEBUG( |$)" " " CMAKE_CXX_FLAGS_${config} "${CMAKE_CXX_FLAGS_${config}}")
  endforeach()
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(SUNDIALS 6 REQUIRED)
find_package(Ceres 2 REQUIRED)
find_package(Boost 1.71 REQUIRED COMPONENTS program_options)
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)

include(GNUInstallDirs)
set(MULTIPHASE_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/Multiphase)

# One library target per concept folder; each exported as Multiphase::<folder>.
function(multiphase_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC_LIBS" ${ARGN})
  add_library(multiphase_${name} ${ARG_SOURCES})
  add_library(Multiphase::${name} ALIAS multiphase_${name})
  set_target_properties(multiphase_${name} PROPERTIES EXPORT_NAME ${name})
  target_include_directories(multiphase_${name} PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/multiphase>)
  target_link_libraries(multiphase_${name} PUBLIC ${ARG_PUBLIC_LIBS})
  install(TARGETS multiphase_${name} EXPORT MultiphaseTargets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
          LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
  # From the project's root: a relative path would be read from the folder's own CMakeLists.txt
  # (core/core/, ...), which does not exist, and no header would be installed.
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/${name}/
          DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/multiphase/${name} FILES_MATCHING PATTERN "*.h")
endfunction()

if(MULTIPHASE_BUILD_TESTS)
  enable_testing()
endif()
if(MULTIPHASE_BUILD_STUDIES OR MULTIPHASE_BUILD_PYTHON)
  include(${PROJECT_SOURCE_DIR}/cmake/MultiphasePython.cmake)
endif()

add_subdirectory(core)
add_subdirectory(integrators)
add_subdirectory(hybrid)
add_subdirectory(temporal)
add_subdirectory(models)

if(MULTIPHASE_BUILD_STUDIES)
  add_subdirectory(studies)
endif()
if(MULTIPHASE_BUILD_PYTHON)
  add_subdirectory(python)
endif()
# make studies ends with the small uncertainty sweeps (studies/sweep.py), on the Python module.
if(TARGET studies AND TARGET multiphase_python)
  add_dependencies(studies multiphase_python)
endif()
if(MULTIPHASE_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(MULTIPHASE_BUILD_BENCH)
  add_subdirectory(bench)
endif()

# The CMake package, so that another project can find_package(Multiphase) and link Multiphase::hybrid.
include(CMakePackageConfigHelpers)
install(EXPORT MultiphaseTargets NAMESPACE Multiphase:: DESTINATION ${MULTIPHASE_INSTALL_CMAKEDIR})
export(EXPORT MultiphaseTargets NAMESPACE Multiphase::
       FILE ${PROJECT_BINARY_DIR}/MultiphaseTargets.cmake)
configure_package_config_file(cmake/MultiphaseConfig.cmake.in
  ${PROJECT_BINARY_DIR}/MultiphaseConfig.cmake INSTALL_DESTINATION ${MULTIPHASE_INSTALL_CMAKEDIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/MultiphaseConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/MultiphaseConfig.cmake ${PROJECT_BINARY_DIR}/MultiphaseConfigVersion.cmake
        DESTINATION ${MULTIPHASE_INSTALL_CMAKEDIR})
