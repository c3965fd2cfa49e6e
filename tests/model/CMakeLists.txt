# test_model: PredNet and modules, checkpoints, trainer, predict (unit, small tensors).
file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
add_library(ogm_test_synthetic STATIC ${CMAKE_CURRENT_SOURCE_DIR}/synthetic.cpp)
target_link_libraries(ogm_test_synthetic PUBLIC ogm_model ogm_io ogm_core)
target_include_directories(ogm_test_synthetic PUBLIC ${PROJECT_SOURCE_DIR})
ogm_warnings(ogm_test_synthetic)
ogm_test(test_model SOURCES ${srcs} LIBS ogm_test_synthetic ogm_model ogm_io ogm_core LABELS unit)

# The synthetic dataset writer behind the `tiny_model` fixture (tests/apps).
add_executable(make_tiny_dataset ${CMAKE_CURRENT_SOURCE_DIR}/make_tiny_dataset.cpp)
target_link_libraries(make_tiny_dataset PRIVATE ogm_test_synthetic)
ogm_warnings(make_tiny_dataset)

# CTest fixture `tiny_model`: one synthetic dataset and tiny.yaml models trained once
# per ctest run, shared by later tests (predict/train e2e here, `evaluate` e2e in
# tests/eval). Files, under the build folder:
#   fixtures/tiny_model/data.h5           32 x 32 synthetic dataset (train 24, val 6, test 6)
#   fixtures/tiny_model/ours.h5           ours (+ ours.semantic.h5, its semantic module)
#   fixtures/tiny_model/prednet.h5        PredNet baseline
#   fixtures/tiny_model/double-prong.h5   Double-Prong baseline
#   fixtures/tiny_model/ours-motion.h5    the motion-aware model (tiny.yaml motion section)
set(OGM_TINY_MODEL_DIR ${PROJECT_BINARY_DIR}/fixtures/tiny_model)
add_test(NAME tiny_model_data COMMAND make_tiny_dataset ${OGM_TINY_MODEL_DIR}/data.h5 32 24 6 6)
set_tests_properties(tiny_model_data PROPERTIES FIXTURES_SETUP tiny_model_data LABELS e2e)
foreach(m ours prednet double-prong ours-motion)
  add_test(NAME tiny_model_train_${m}
           COMMAND ogmsim --quiet train --data ${OGM_TINY_MODEL_DIR}/data.h5 --model ${m}
                   --config ${PROJECT_SOURCE_DIR}/predictor/configs/tiny.yaml --out ${OGM_TINY_MODEL_DIR}/${m}.h5
                   --threads 1)
  set_tests_properties(tiny_model_train_${m} PROPERTIES FIXTURES_REQUIRED tiny_model_data FIXTURES_SETUP tiny_model
                                                        LABELS e2e TIMEOUT 300)
endforeach()

# End to end: the real ogmsim binary on the fixture (train/predict, bad input).
add_executable(test_model_e2e ${CMAKE_CURRENT_SOURCE_DIR}/e2e/test_train_predict_cli.cpp)
target_link_libraries(test_model_e2e PRIVATE ogm_test_synthetic GTest::gtest GTest::gtest_main)
target_compile_definitions(test_model_e2e PRIVATE OGM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                           OGM_BINARY_DIR="${PROJECT_BINARY_DIR}" OGMSIM_BIN="$<TARGET_FILE:ogmsim>"
                           OGM_TINY_MODEL_DIR="${OGM_TINY_MODEL_DIR}")
add_dependencies(test_model_e2e ogmsim make_tiny_dataset)
ogm_warnings(test_model_e2e)
gtest_discover_tests(test_model_e2e WORKING_DIRECTORY ${PROJECT_BINARY_DIR}
                     PROPERTIES LABELS e2e FIXTURES_REQUIRED tiny_model DISCOVERY_TIMEOUT 60)
