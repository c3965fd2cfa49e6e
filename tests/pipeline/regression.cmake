# Regression suites in CTest (docs/REGRESSION.md), included from tests/pipeline/CMakeLists.txt:
#  - test_pipeline's runner tests call the real ogmsim binary;
#  - the suite's model: the shipped assets/models/ours-motion.h5 (docs/MODELS.md), or in a
#    checkout without it fixture `regression_model` (scripts/regression-model trains a stand-in once
#    per ctest run);
#  - every case of scenarios/suites/default.yaml is one test, label `regression`;
#  - the planted-fault test (label `regression`): each fault on its case must fail it.
target_compile_definitions(test_pipeline PRIVATE OGMSIM_BIN="$<TARGET_FILE:ogmsim>")
add_dependencies(test_pipeline ogmsim)

set(OGM_SUITE ${PROJECT_SOURCE_DIR}/scenarios/suites/default.yaml)
set(OGM_REGRESSION_DIR ${PROJECT_BINARY_DIR}/regression)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${OGM_SUITE})

if(EXISTS ${PROJECT_SOURCE_DIR}/assets/models/ours-motion.h5)
  set(OGM_MODELS_DIR ${PROJECT_SOURCE_DIR}/assets/models)
else()
  set(OGM_MODELS_DIR ${OGM_REGRESSION_DIR}/models)
  add_test(NAME regression_model
           COMMAND ${PROJECT_SOURCE_DIR}/scripts/regression-model $<TARGET_FILE:ogmsim> ${OGM_MODELS_DIR})
  set_tests_properties(regression_model PROPERTIES FIXTURES_SETUP regression_model LABELS regression TIMEOUT 1200
                                                   ENVIRONMENT "OGM_JOBS=2")
endif()

# Case names: the `- name:` entries directly under `cases:` (4-space-indented keys).
file(STRINGS ${OGM_SUITE} suite_lines REGEX "^  - name: ")
foreach(line ${suite_lines})
  string(REGEX REPLACE "^  - name: *([A-Za-z0-9_-]+).*$" "\\1" case ${line})
  add_test(NAME regression.${case}
           COMMAND $<TARGET_FILE:ogmsim> regress ${OGM_SUITE} --case ${case} --out ${OGM_REGRESSION_DIR}/suite
                   --junit ${OGM_REGRESSION_DIR}/junit/${case}.xml)
  set_tests_properties(regression.${case} PROPERTIES LABELS regression TIMEOUT 600
                                                     ENVIRONMENT "OGM_REGRESSION_MODELS=${OGM_MODELS_DIR}")
  if(TEST regression_model)
    set_tests_properties(regression.${case} PROPERTIES FIXTURES_REQUIRED regression_model)
  endif()
endforeach()

add_test(NAME regression.planted_faults
         COMMAND ${PROJECT_SOURCE_DIR}/scripts/regression-power --check $<TARGET_FILE:ogmsim>
                 ${OGM_REGRESSION_DIR}/power)
set_tests_properties(regression.planted_faults PROPERTIES LABELS regression TIMEOUT 1500
                                                          ENVIRONMENT "OGM_REGRESSION_MODELS=${OGM_MODELS_DIR}")
if(TEST regression_model)
  set_tests_properties(regression.planted_faults PROPERTIES FIXTURES_REQUIRED regression_model)
endif()
