file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
ogm_test(test_eval SOURCES ${srcs} LIBS ogm_eval ogm_core LABELS unit)

# End to end: the real ogmsim binary (`evaluate`, `render`) on files written through io.
file(GLOB e2e_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/e2e/*.cpp)
ogm_test(test_eval_e2e SOURCES ${e2e_srcs} LIBS ogm_eval ogm_core LABELS e2e)
target_compile_definitions(test_eval_e2e PRIVATE OGMSIM_BIN="$<TARGET_FILE:ogmsim>")
add_dependencies(test_eval_e2e ogmsim)

# End to end on trained checkpoints: needs the `tiny_model` fixture of tests/model
# (tiny.yaml models trained once per ctest run).
add_executable(test_eval_models_e2e ${CMAKE_CURRENT_SOURCE_DIR}/e2e_models/test_evaluate_models_cli.cpp)
target_link_libraries(test_eval_models_e2e PRIVATE ogm_eval ogm_core GTest::gtest GTest::gtest_main)
target_compile_definitions(test_eval_models_e2e PRIVATE OGM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                           OGM_BINARY_DIR="${PROJECT_BINARY_DIR}" OGMSIM_BIN="$<TARGET_FILE:ogmsim>"
                           OGM_TINY_MODEL_DIR="${PROJECT_BINARY_DIR}/fixtures/tiny_model")
add_dependencies(test_eval_models_e2e ogmsim)
ogm_warnings(test_eval_models_e2e)
gtest_discover_tests(test_eval_models_e2e WORKING_DIRECTORY ${PROJECT_BINARY_DIR}
                     PROPERTIES LABELS e2e FIXTURES_REQUIRED tiny_model DISCOVERY_TIMEOUT 60)
