find_package(GTest REQUIRED)
include(GoogleTest)

add_library(multiphase_test_support STATIC test_support.cc)
target_include_directories(multiphase_test_support PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(multiphase_test_support PUBLIC Multiphase::integrators GTest::gtest)

# Tests that take more than a few seconds; every other test is labelled fast.
set(MULTIPHASE_SLOW_TESTS "")

# tests/<folder>/<name>_test.cc mirrors <folder>/<name>.cc; one executable each.
file(GLOB TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*/*_test.cc)
foreach(source ${TEST_SOURCES})
  get_filename_component(name ${source} NAME_WE)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE multiphase_test_support GTest::gtest_main
                        Multiphase::models Multiphase::hybrid)
  if(TARGET multiphase_temporal)
    target_link_libraries(${name} PRIVATE Multiphase::temporal)
  endif()
  set(label fast)
  if(name IN_LIST MULTIPHASE_SLOW_TESTS)
    set(label slow)
  endif()
  gtest_discover_tests(${name} PROPERTIES LABELS ${label} DISCOVERY_TIMEOUT 60)
endforeach()
