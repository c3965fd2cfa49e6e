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
