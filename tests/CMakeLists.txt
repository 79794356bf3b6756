find_package(GTest REQUIRED)
include(GoogleTest)

add_library(multiphase_test_support STATIC test_support.cc)
target_include_directories(multiphase_test_support PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(multiphase_test_support PUBLIC Multiphase::integrators GTest::gtest)

# multiphase_test(<folder>/<name> LABEL fast|slow LIBS ...): tests/<folder>/<name>.cc mirrors
# <folder>/<source>; one executable each.
function(multiphase_test path)
  cmake_parse_arguments(ARG "" "LABEL" "LIBS" ${ARGN})
  if(NOT ARG_LABEL)
    set(ARG_LABEL fast)
  endif()
  get_filename_component(name ${path} NAME)
  add_executable(${name} ${path}.cc)
  target_link_libraries(${name} PRIVATE multiphase_test_support GTest::gtest_main ${ARG_LIBS})
  gtest_discover_tests(${name} PROPERTIES LABELS ${ARG_LABEL} DISCOVERY_TIMEOUT 60)
endfunction()

multiphase_test(integrators/integrator_test LIBS Multiphase::models)
multiphase_test(integrators/explicit_integrators_test LIBS Multiphase::models)
multiphase_test(integrators/cvodes_integrator_test LIBS Multiphase::models)
multiphase_test(integrators/integrator_factory_test LIBS Multiphase::models)
