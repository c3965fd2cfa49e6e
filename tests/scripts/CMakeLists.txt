# Tests of the results scripts (Python 3 standard library; scripts/results-tables etc.).
find_package(Python3 COMPONENTS Interpreter)
if(NOT Python3_Interpreter_FOUND)
  message(STATUS "tests/scripts: no python3, results-script tests skipped")
  return()
endif()
# docs/RESULTS.md must be exactly what results/metrics.json + the template generate.
add_test(NAME results_tables_up_to_date
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_SOURCE_DIR}/scripts/results-tables --check
         WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
# The generators' and checkers' logic on fixtures.
add_test(NAME results_scripts_unit
         COMMAND ${Python3_EXECUTABLE} -m unittest -v test_results_scripts
         WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
# scripts/suite-spread (the seed spread behind the suite's bounds) on synthetic summaries.
add_test(NAME suite_spread_unit
         COMMAND ${Python3_EXECUTABLE} -m unittest -v test_suite_spread
         WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
# scripts/run-state (the run folder's durable subset, results/run-state/) on a fixture folder.
add_test(NAME run_state_unit
         COMMAND ${Python3_EXECUTABLE} -m unittest -v test_run_state
         WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
set_tests_properties(results_tables_up_to_date results_scripts_unit suite_spread_unit run_state_unit
                     PROPERTIES LABELS unit TIMEOUT 120)
# The shipped checkpoints (assets/models/) re-evaluated against the figures in docs/MODELS.md.
add_test(NAME shipped_models_verify COMMAND ${Python3_EXECUTABLE} ${CMAKE_SOURCE_DIR}/scripts/verify-models
         WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
# scripts/export-models on a run folder restored from those checkpoints keeps their rows.
add_test(NAME export_models_restored
         COMMAND ${Python3_EXECUTABLE} -m unittest -v test_export_models
         WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
set_tests_properties(shipped_models_verify export_models_restored PROPERTIES LABELS unit TIMEOUT 300
                     ENVIRONMENT "OGMSIM=$<TARGET_FILE:ogmsim>")
# scripts/reproduce's dataset helpers (scripts/reproduce-tools) on small HDF5 fixtures. They
# need h5py and numpy (Debian's python3-h5py, python3-numpy from scripts/setup): use the first
# interpreter that has them (a python3 earlier on PATH, e.g. pyenv's, may not).
set(OGM_PYTHON_H5 ${Python3_EXECUTABLE})
foreach(py ${Python3_EXECUTABLE} /usr/bin/python3)
  execute_process(COMMAND ${py} -c "import h5py, numpy" RESULT_VARIABLE rc OUTPUT_QUIET ERROR_QUIET)
  if(rc EQUAL 0)
    set(OGM_PYTHON_H5 ${py})
    break()
  endif()
endforeach()
add_test(NAME reproduce_tools_unit
         COMMAND ${OGM_PYTHON_H5} -m unittest -v test_reproduce_tools
         WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
set_tests_properties(reproduce_tools_unit PROPERTIES LABELS unit TIMEOUT 120)
