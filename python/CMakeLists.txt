# The `multiphase` Python module (pybind11): one binding file per library folder (hybrid/: one
# per header group), the PythonDynamics adapter on its own. Built for MULTIPHASE_PYTHON (Debian's
# python3, which has numpy), not for whatever python3 comes first on PATH.
set(Python3_EXECUTABLE ${MULTIPHASE_PYTHON})
find_package(Python3 COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.6 CONFIG)
if(NOT Python3_Development.Module_FOUND OR NOT pybind11_FOUND)
  message(FATAL_ERROR "The Python module needs Python's headers for ${MULTIPHASE_PYTHON} and "
                      "pybind11: apt-get install python3-dev pybind11-dev python3-pybind11 (make "
                      "does it through scripts/install_deps.sh), or -DMULTIPHASE_BUILD_PYTHON=OFF.")
endif()

# The docstrings of the bound Options fields and enum values: their comments in the library's
# headers, extracted at build time (header_docs.py), which fails the build naming any field or
# value a binding documents that has no comment. Rewritten only when it changes.
file(GLOB _binding_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
file(GLOB _library_headers CONFIGURE_DEPENDS
     ${PROJECT_SOURCE_DIR}/core/*.h ${PROJECT_SOURCE_DIR}/integrators/*.h
     ${PROJECT_SOURCE_DIR}/hybrid/*.h ${PROJECT_SOURCE_DIR}/temporal/*.h
     ${PROJECT_SOURCE_DIR}/models/*.h)
set(_header_docs ${CMAKE_CURRENT_BINARY_DIR}/generated/python/header_docs.h)
add_custom_command(
  OUTPUT ${_header_docs}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_CURRENT_BINARY_DIR}/generated/python
  COMMAND ${MULTIPHASE_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/header_docs.py --output ${_header_docs}
          --bindings ${_binding_sources} --headers ${_library_headers}
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/header_docs.py ${_binding_sources} ${_library_headers}
  COMMENT "Docstrings of the bound fields and enum values, from the headers' comments"
  VERBATIM)

# NO_EXTRAS: no link-time optimization or stripping (the sanitizer tree builds this too).
pybind11_add_module(multiphase_python MODULE NO_EXTRAS
  ${_header_docs}
  module.cc
  binding_support.cc
  python_dynamics.cc
  python_parts.cc
  integrators.cc
  system.cc
  problem.cc
  policy.cc
  ilqr.cc
  simulator.cc
  cycles.cc
  temporal.cc
  models.cc
  saving.cc
  solvers.cc)
target_include_directories(multiphase_python PRIVATE ${PROJECT_SOURCE_DIR}
                           ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(multiphase_python PRIVATE Multiphase::temporal Multiphase::models)
# GCC 12 reports a false maybe-uninitialized in pybind11's Eigen caster for fixed-size vectors
# (eigen/matrix.h: value = Type(rows, cols), then moved), inlined into this target's code.
target_compile_options(multiphase_python PRIVATE
  $<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>)
# build/python/multiphase.<abi>.so: importable with PYTHONPATH=build/python.
set_target_properties(multiphase_python PROPERTIES OUTPUT_NAME multiphase
                      LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python)

# Installed where the interpreter looks for the prefix's packages (on Debian with the default
# prefix /usr/local: /usr/local/lib/python3.X/dist-packages, already on sys.path).
execute_process(
  COMMAND ${MULTIPHASE_PYTHON} -c
          "import sys; print('dist-packages' if any(p.endswith('dist-packages') for p in sys.path) else 'site-packages')"
  OUTPUT_VARIABLE _packages OUTPUT_STRIP_TRAILING_WHITESPACE)
set(MULTIPHASE_PYTHON_INSTALL_DIR
    "lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/${_packages}"
    CACHE STRING "Where cmake --install puts the multiphase module (relative to the prefix)")
install(TARGETS multiphase_python LIBRARY DESTINATION ${MULTIPHASE_PYTHON_INSTALL_DIR}
        COMPONENT python)

# The pytest suite and the example, by ctest. Not in the sanitizer tree: the module is built
# there (so its code is compiled with the sanitizers and -Werror), but importing an
# ASan-instrumented extension into an uninstrumented python needs libasan preloaded into the
# interpreter, which is fragile (and reports the interpreter's own leaks).
if(MULTIPHASE_BUILD_TESTS AND NOT MULTIPHASE_SANITIZE)
  set(_env PYTHONPATH=${PROJECT_BINARY_DIR}/python MPLBACKEND=Agg
           MULTIPHASE_BUILD_DIR=${PROJECT_BINARY_DIR} MULTIPHASE_CMAKE=${CMAKE_COMMAND})
  if(TARGET table1_linear)
    # The C++ study's quick result file, which test_table1.py compares with (its quick run).
    list(APPEND _env
         MULTIPHASE_TABLE1_RESULT=${PROJECT_BINARY_DIR}/quick-studies/table1_linear.json)
  endif()
  # One ctest test per pytest file (python_<file>), so that ctest runs them side by side.
  file(GLOB _python_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_*.py)
  foreach(test_file ${_python_tests})
    get_filename_component(_name ${test_file} NAME_WE)
    string(REGEX REPLACE "^test_" "python_" _name ${_name})
    add_test(NAME ${_name}
             COMMAND ${MULTIPHASE_PYTHON} -m pytest -q -p no:cacheprovider ${test_file})
    # The sweep tests start Dask clusters (worker processes): 8-13 s each on an idle machine,
    # above make test-fast's budget of about 10 s a test; python_sweep_matches_study runs the
    # hopper and brachiation studies' quick mode.
    if(_name MATCHES "^python_sweep")
      set(_label slow)
    else()
      set(_label fast)
    endif()
    set_tests_properties(${_name} PROPERTIES LABELS ${_label} ENVIRONMENT "${_env}" TIMEOUT 300)
  endforeach()
  if(TARGET table1_linear)
    set_tests_properties(python_table1 PROPERTIES FIXTURES_REQUIRED table1_linear)
  endif()

  add_test(NAME python_example_table1
           COMMAND ${MULTIPHASE_PYTHON} ${PROJECT_SOURCE_DIR}/examples/python/table1.py --quick
                   --figure ${PROJECT_BINARY_DIR}/python-example/table1.png)
  set_tests_properties(python_example_table1 PROPERTIES LABELS fast ENVIRONMENT "${_env}")

  # The tutorial notebook, executed as a user's Jupyter would run it (Debian's
  # jupyter-nbconvert and ipykernel, scripts/install_deps.sh); the executed copy, with its
  # outputs and figure, goes to the build tree (the committed notebook has no outputs).
  find_program(MULTIPHASE_NBCONVERT jupyter-nbconvert)
  set(_tutorial ${PROJECT_SOURCE_DIR}/examples/python/tutorial.ipynb)
  if(MULTIPHASE_NBCONVERT)
    add_test(NAME python_example_tutorial
             COMMAND ${MULTIPHASE_NBCONVERT} --to notebook --execute
                     --ExecutePreprocessor.timeout=300 --ExecutePreprocessor.kernel_name=python3
                     --output-dir ${PROJECT_BINARY_DIR}/python-example --output tutorial
                     ${_tutorial})
  else()
    add_test(NAME python_example_tutorial
             COMMAND ${MULTIPHASE_PYTHON} -c
                     "print('skipped: jupyter-nbconvert not found (apt-get install jupyter-nbconvert python3-ipykernel)'); raise SystemExit(77)")
    set_tests_properties(python_example_tutorial PROPERTIES SKIP_RETURN_CODE 77)
  endif()
  # Without MPLBACKEND=Agg: the kernel's inline backend (Agg inside, no display needed) puts
  # the figure into the executed copy. Slow: starting the kernel takes seconds (12 s in all on
  # the shared 2-core machine).
  set_tests_properties(python_example_tutorial PROPERTIES LABELS slow TIMEOUT 300
                       ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python")

  # A model written as a C++ functor, compiled into its own extension module against this build
  # tree (as examples/custom_problem is, tests/CMakeLists.txt) and handed to multiphase as a
  # Dynamics; cart_wall.py checks its solves against LinearDynamics, PythonDynamics and the
  # same problem solved by a C++ program. Slow: it compiles a pybind11 module.
  set(_cpp_model ${PROJECT_BINARY_DIR}/examples/python_cpp_model)
  add_test(NAME python_example_cpp_model
           COMMAND ${CMAKE_CTEST_COMMAND} --build-and-test
                   ${PROJECT_SOURCE_DIR}/examples/python_cpp_model ${_cpp_model}
                   --build-generator ${CMAKE_GENERATOR}
                   --build-options -DMultiphase_DIR=${PROJECT_BINARY_DIR} -DCMAKE_BUILD_TYPE=Release
                                   -DPython3_EXECUTABLE=${MULTIPHASE_PYTHON}
                   --test-command ${MULTIPHASE_PYTHON}
                                  ${PROJECT_SOURCE_DIR}/examples/python_cpp_model/cart_wall.py
                                  --cxx ${_cpp_model}/cart_wall_timing)
  set_tests_properties(python_example_cpp_model PROPERTIES LABELS slow TIMEOUT 900
                       ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python:${_cpp_model}")
endif()
