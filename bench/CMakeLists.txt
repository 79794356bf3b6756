find_package(benchmark REQUIRED)

add_executable(integrator_bench integrator_bench.cc)
target_link_libraries(integrator_bench PRIVATE Multiphase::integrators Multiphase::models
                      Boost::boost benchmark::benchmark benchmark::benchmark_main)  # Odeint

add_executable(ilqr_bench ilqr_bench.cc)
target_link_libraries(ilqr_bench PRIVATE Multiphase::hybrid Multiphase::models
                      benchmark::benchmark benchmark::benchmark_main)

add_executable(ilqr_core_bench ilqr_core_bench.cc)
target_link_libraries(ilqr_core_bench PRIVATE Multiphase::hybrid Multiphase::models
                      benchmark::benchmark benchmark::benchmark_main)

add_executable(linearize_bench linearize_bench.cc)
target_link_libraries(linearize_bench PRIVATE Multiphase::hybrid Multiphase::models
                      benchmark::benchmark benchmark::benchmark_main)

add_executable(hopper_bench hopper_bench.cc)
target_link_libraries(hopper_bench PRIVATE Multiphase::hybrid Multiphase::models
                      benchmark::benchmark benchmark::benchmark_main)

add_executable(work_precision_bench work_precision_bench.cc)
target_link_libraries(work_precision_bench PRIVATE Multiphase::hybrid Multiphase::models
                      benchmark::benchmark benchmark::benchmark_main)

add_executable(cvodes_step_bench cvodes_step_bench.cc)
target_link_libraries(cvodes_step_bench PRIVATE Multiphase::hybrid Multiphase::models
                      benchmark::benchmark benchmark::benchmark_main)

add_executable(stiff_bench stiff_bench.cc)
target_link_libraries(stiff_bench PRIVATE Multiphase::hybrid Multiphase::models
                      benchmark::benchmark benchmark::benchmark_main)

add_executable(table1_bench table1_bench.cc)
target_link_libraries(table1_bench PRIVATE Multiphase::temporal Multiphase::models
                      benchmark::benchmark benchmark::benchmark_main)

# Table I from Python against table1_bench, and a model written in Python against the C++ one.
set(_python_bench "")
set(_python_bench_depends "")
if(TARGET multiphase_python)
  set(_python_bench COMMAND ${CMAKE_COMMAND} -E env PYTHONPATH=${PROJECT_BINARY_DIR}/python
      ${MULTIPHASE_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/python_bench.py
      --cxx-bench $<TARGET_FILE:table1_bench>)
  set(_python_bench_depends multiphase_python)
endif()

add_custom_target(bench
  COMMAND integrator_bench --benchmark_min_time=0.2
  COMMAND ilqr_bench
  COMMAND ilqr_core_bench
  COMMAND linearize_bench
  COMMAND hopper_bench
  COMMAND work_precision_bench
  COMMAND cvodes_step_bench
  COMMAND stiff_bench
  COMMAND table1_bench
  ${_python_bench}
  DEPENDS integrator_bench ilqr_bench ilqr_core_bench linearize_bench hopper_bench
          work_precision_bench cvodes_step_bench stiff_bench table1_bench ${_python_bench_depends}
  WORKING_DIRECTORY ${PROJECT_BINARY_DIR}
  COMMENT "Benchmarks (Google Benchmark)" USES_TERMINAL)

# Not a benchmark: the hopper study's time optimizations alone, with their counts and CPU time.
add_executable(hopper_timeopt_probe hopper_timeopt_probe.cc)
target_link_libraries(hopper_timeopt_probe PRIVATE Multiphase::temporal Multiphase::models)
