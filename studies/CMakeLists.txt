# MULTIPHASE_PYTHON (the interpreter for the figures and the report): cmake/MultiphasePython.cmake.

add_library(multiphase_study_support STATIC study_support.cc)
target_include_directories(multiphase_study_support PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(multiphase_study_support PUBLIC Multiphase::hybrid Multiphase::models
                      Boost::program_options nlohmann_json::nlohmann_json)
if(TARGET multiphase_temporal)
  target_link_libraries(multiphase_study_support PUBLIC Multiphase::temporal)
endif()
target_compile_definitions(multiphase_study_support PUBLIC
  MULTIPHASE_SOURCE_DIR="${PROJECT_SOURCE_DIR}" MULTIPHASE_PYTHON="${MULTIPHASE_PYTHON}")

# The studies, their order, outputs and ids live in one place, studies/manifest.json, read here
# through studies/manifest.py (which also validates it).
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
             ${CMAKE_CURRENT_SOURCE_DIR}/manifest.json ${CMAKE_CURRENT_SOURCE_DIR}/manifest.py)
function(multiphase_manifest out)
  execute_process(COMMAND ${MULTIPHASE_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/manifest.py ${ARGN}
                  OUTPUT_VARIABLE _value RESULT_VARIABLE _status ERROR_VARIABLE _error)
  if(NOT _status EQUAL 0)
    message(FATAL_ERROR "studies/manifest.py ${ARGN} failed:\n${_error}")
  endif()
  set(${out} "${_value}" PARENT_SCOPE)
endfunction()

# One program per study of the manifest.
multiphase_manifest(MULTIPHASE_STUDIES programs)
foreach(study ${MULTIPHASE_STUDIES})
  add_executable(${study} ${study}.cc)
  target_link_libraries(${study} PRIVATE multiphase_study_support)
endforeach()
set(MULTIPHASE_STUDIES ${MULTIPHASE_STUDIES} PARENT_SCOPE)

# `make test` runs every quick run of the manifest in --quick mode (figures included) so that
# none can rot; a run that reads another's output runs after it; then the report checks them all.
# A quick run's label comes from the manifest (quick_label: slow above about 10 s). The quick
# report needs them all as fixtures, so it is slow too (a fast test requiring them would pull
# them into `make test-fast`); the report's own rules and the repository's contract files are
# checked by the fast studies_report_rules.
if(MULTIPHASE_BUILD_TESTS)
  set(_quick_dir ${PROJECT_BINARY_DIR}/quick-studies)
  multiphase_manifest(_quick_runs quick-runs)
  foreach(run ${_quick_runs})
    multiphase_manifest(_program program ${run})
    multiphase_manifest(_args args ${run})
    multiphase_manifest(_out out ${run})
    multiphase_manifest(_needs needs ${run})
    multiphase_manifest(_label quick-label ${run})
    add_test(NAME study_${run}_quick
             COMMAND ${_program} ${_args} --quick --threads 1 --out ${_quick_dir}/${_out})
    set_tests_properties(study_${run}_quick PROPERTIES LABELS ${_label} FIXTURES_SETUP ${run})
    if(_needs)
      set_tests_properties(study_${run}_quick PROPERTIES FIXTURES_REQUIRED "${_needs}")
    endif()
  endforeach()
  add_test(NAME studies_report_quick
           COMMAND ${MULTIPHASE_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/report.py --results ${_quick_dir}
                   --quick --runs ${_quick_runs})
  set_tests_properties(studies_report_quick PROPERTIES LABELS slow FIXTURES_REQUIRED "${_quick_runs}")
  # The report's check rules and the contract's validators, on their own (pytest).
  add_test(NAME studies_report_rules
           COMMAND ${MULTIPHASE_PYTHON} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  set_tests_properties(studies_report_rules PROPERTIES LABELS fast)
endif()

add_custom_target(studies
  COMMAND ${MULTIPHASE_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/run_studies.py
          --bin ${CMAKE_CURRENT_BINARY_DIR} --out ${PROJECT_SOURCE_DIR}/paper/generated
  DEPENDS ${MULTIPHASE_STUDIES}
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
  COMMENT "Rerunning every study of the paper into paper/generated/" USES_TERMINAL)
# The same with the runs the manifest marks full_only (the hopper's sensitivity to an ASSUMED
# weight), which would take make studies past its 5 minutes.
add_custom_target(studies-full
  COMMAND ${MULTIPHASE_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/run_studies.py --full
          --bin ${CMAKE_CURRENT_BINARY_DIR} --out ${PROJECT_SOURCE_DIR}/paper/generated
  DEPENDS ${MULTIPHASE_STUDIES}
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
  COMMENT "Rerunning every study, the full_only ones included, into paper/generated/" USES_TERMINAL)
