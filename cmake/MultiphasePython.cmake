# The Python that draws the figures, writes the report, runs the pytest suites and hosts the
# multiphase module must import matplotlib, numpy, jsonschema and pytest: Debian's python3 with
# python3-matplotlib, python3-numpy, python3-jsonschema and python3-pytest. The python3 first on
# PATH may be another interpreter (e.g. pyenv), so /usr/bin/python3 is tried first.
set(MULTIPHASE_PYTHON "" CACHE FILEPATH "Python interpreter with matplotlib, numpy, jsonschema, pytest")
if(NOT MULTIPHASE_PYTHON)
  find_program(_debian_python python3 PATHS /usr/bin NO_DEFAULT_PATH)
  find_program(_path_python python3)
  foreach(candidate ${_debian_python} ${_path_python})
    execute_process(COMMAND ${candidate} -c "import matplotlib, numpy, jsonschema, pytest"
                    RESULT_VARIABLE _status OUTPUT_QUIET ERROR_QUIET)
    if(_status EQUAL 0)
      set(MULTIPHASE_PYTHON ${candidate} CACHE FILEPATH "" FORCE)
      break()
    endif()
  endforeach()
endif()
if(NOT MULTIPHASE_PYTHON)
  message(FATAL_ERROR "No python3 that imports matplotlib, numpy, jsonschema and pytest was found "
                      "(tried /usr/bin/python3 and the python3 on PATH). Install Debian's: apt-get "
                      "install python3-matplotlib python3-numpy python3-jsonschema python3-pytest, "
                      "or pass -DMULTIPHASE_PYTHON=/path/to/python3.")
endif()
message(STATUS "Python: ${MULTIPHASE_PYTHON}")
