find_package(GTest REQUIRED)
include(GoogleTest)

add_library(multiphase_test_support STATIC test_support.cc)
target_include_directories(multiphase_test_support PUBLIC ${PROJECT_SOURCE_DIR})
# Boost: Boost.Odeint's steppers, the explicit integrators' reference (odeint_reference.h).
target_link_libraries(multiphase_test_support PUBLIC Multiphase::integrators GTest::gtest Boost::boost)

# Tests that take more than about 10 s are labelled slow (`make test-fast` skips them); every
# other test is labelled fast. Whole executables:
set(MULTIPHASE_SLOW_TESTS "")
# Single slow tests of an otherwise fast executable, as <executable>=<gtest filter> (measured
# with ctest: the re-optimized central differences on CVODES take 25-40 s each).
set(MULTIPHASE_SLOW_TEST_FILTERS
    "duration_gradient_test=*/DurationGradientTest.*/cvodes_*_pendulum"
    "ilqr_stiff_test=*/StiffLqTest.*/cvodes_adams_alpha_h_100")

# tests/<folder>/<name>_test.cc mirrors <folder>/<name>.cc; one executable each.
file(GLOB TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*/*_test.cc)
if(NOT TARGET multiphase_study_support)  # tests/studies need the studies' support library
  list(FILTER TEST_SOURCES EXCLUDE REGEX "/studies/[^/]*_test\\.cc$")
endif()
foreach(source ${TEST_SOURCES})
  get_filename_component(name ${source} NAME_WE)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE multiphase_test_support GTest::gtest_main
                        Multiphase::models Multiphase::hybrid)
  if(TARGET multiphase_temporal)
    target_link_libraries(${name} PRIVATE Multiphase::temporal)
  endif()
  if(source MATCHES "/studies/")
    target_link_libraries(${name} PRIVATE multiphase_study_support)
  endif()
  set(label fast)
  if(name IN_LIST MULTIPHASE_SLOW_TESTS)
    set(label slow)
  endif()
  set(slow_filter "")
  foreach(entry ${MULTIPHASE_SLOW_TEST_FILTERS})
    if(entry MATCHES "^${name}=(.*)$")
      set(slow_filter "${CMAKE_MATCH_1}")
    endif()
  endforeach()
  if(slow_filter)
    gtest_discover_tests(${name} TEST_FILTER "-${slow_filter}" PROPERTIES LABELS ${label} DISCOVERY_TIMEOUT 60)
    gtest_discover_tests(${name} TEST_FILTER "${slow_filter}" PROPERTIES LABELS slow DISCOVERY_TIMEOUT 60)
  else()
    gtest_discover_tests(${name} PROPERTIES LABELS ${label} DISCOVERY_TIMEOUT 60)
  endif()
endforeach()

# The example project builds against this build tree through find_package(Multiphase) and runs.
add_test(NAME example_custom_problem
         COMMAND ${CMAKE_CTEST_COMMAND} --build-and-test
                 ${PROJECT_SOURCE_DIR}/examples/custom_problem ${PROJECT_BINARY_DIR}/examples/custom_problem
                 --build-generator ${CMAKE_GENERATOR}
                 --build-options -DMultiphase_DIR=${PROJECT_BINARY_DIR} -DCMAKE_BUILD_TYPE=Release
                 --test-command custom_problem)
set_tests_properties(example_custom_problem PROPERTIES LABELS slow TIMEOUT 600)

# The study programs' command lines on bad input (exit code 2 before any work, the result file
# untouched) and on an unwritable result file.
if(TARGET table1_linear AND TARGET fig2_linear AND TARGET brachiation AND TARGET convergence)
  add_test(NAME studies_cli_failures
           COMMAND ${MULTIPHASE_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/studies/cli_test.py
                   $<TARGET_FILE_DIR:table1_linear> ${PROJECT_BINARY_DIR}/cli-test)
  set_tests_properties(studies_cli_failures PROPERTIES LABELS fast TIMEOUT 300)
endif()
