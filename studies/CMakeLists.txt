# The Python that draws the figures must import matplotlib: Debian's python3 with
# python3-matplotlib. The python3 first on PATH may be another interpreter (e.g. pyenv), so
# /usr/bin/python3 is tried first.
set(MULTIPHASE_PYTHON "" CACHE FILEPATH "Python interpreter with matplotlib for the figures")
if(NOT MULTIPHASE_PYTHON)
  find_program(_debian_python python3 PATHS /usr/bin NO_DEFAULT_PATH)
  find_program(_path_python python3)
  foreach(candidate ${_debian_python} ${_path_python})
    execute_process(COMMAND ${candidate} -c "import matplotlib, numpy"
                    RESULT_VARIABLE _status OUTPUT_QUIET ERROR_QUIET)
    if(_status EQUAL 0)
      set(MULTIPHASE_PYTHON ${candidate} CACHE FILEPATH "" FORCE)
      break()
    endif()
  endforeach()
endif()
if(NOT MULTIPHASE_PYTHON)
  message(FATAL_ERROR "No python3 that imports matplotlib and numpy was found (tried /usr/bin/python3 "
                      "and the python3 on PATH). Install Debian's: apt-get install python3-matplotlib "
                      "python3-numpy, or pass -DMULTIPHASE_PYTHON=/path/to/python3.")
endif()
message(STATUS "Figures drawn with ${MULTIPHASE_PYTHON}")

add_library(multiphase_study_support STATIC study_support.cc)
target_include_directories(multiphase_study_support PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(multiphase_study_support PUBLIC Multiphase::hybrid Multiphase::models
                      Boost::program_options nlohmann_json::nlohmann_json)
if(TARGET multiphase_temporal)
  target_link_libraries(multiphase_study_support PUBLIC Multiphase::temporal)
endif()
target_compile_definitions(multiphase_study_support PUBLIC
  MULTIPHASE_SOURCE_DIR="${PROJECT_SOURCE_DIR}" MULTIPHASE_PYTHON="${MULTIPHASE_PYTHON}")

# One program per paper artifact; the list is also what `make studies` runs, in this order.
set(MULTIPHASE_STUDIES "")
foreach(study table1_linear fig2_linear brachiation hopper convergence)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${study}.cc)
    list(APPEND MULTIPHASE_STUDIES ${study})
  endif()
endforeach()
foreach(study ${MULTIPHASE_STUDIES})
  add_executable(${study} ${study}.cc)
  target_link_libraries(${study} PRIVATE multiphase_study_support)
endforeach()
set(MULTIPHASE_STUDIES ${MULTIPHASE_STUDIES} PARENT_SCOPE)

# `make test` runs every study in its quick mode (figures included) so that none can rot.
# Studies that read another's output (fig2_linear reads table1_linear) run after it.
if(MULTIPHASE_BUILD_TESTS)
  set(_quick_dir ${PROJECT_BINARY_DIR}/quick-studies)
  foreach(study ${MULTIPHASE_STUDIES})
    add_test(NAME study_${study}_quick
             COMMAND ${study} --quick --threads 1 --out ${_quick_dir}/${study}.json)
    set_tests_properties(study_${study}_quick PROPERTIES LABELS fast FIXTURES_SETUP ${study})
  endforeach()
  set_tests_properties(study_fig2_linear_quick PROPERTIES FIXTURES_REQUIRED table1_linear)
  add_test(NAME studies_report_quick
           COMMAND ${MULTIPHASE_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/report.py --results ${_quick_dir}
                   --reference ${PROJECT_SOURCE_DIR}/paper/reference.json --quick
                   --studies ${MULTIPHASE_STUDIES})
  set_tests_properties(studies_report_quick PROPERTIES LABELS fast FIXTURES_REQUIRED "${MULTIPHASE_STUDIES}")
endif()

add_custom_target(studies
  COMMAND ${MULTIPHASE_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/run_studies.py
          --bin ${CMAKE_CURRENT_BINARY_DIR} --out ${PROJECT_SOURCE_DIR}/paper/generated
          --reference ${PROJECT_SOURCE_DIR}/paper/reference.json --studies ${MULTIPHASE_STUDIES}
  DEPENDS ${MULTIPHASE_STUDIES}
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
  COMMENT "Rerunning every study of the paper into paper/generated/" USES_TERMINAL)
