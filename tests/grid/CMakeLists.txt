file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
ogm_test(test_grid SOURCES ${srcs} LIBS ogm_grid ogm_core LABELS unit)
# The same floating-point contract as ogm_grid: test_sweep_geometry compares the library's
# SIMD clone with the scalar formula bit for bit, which a fused multiply-add in the test
# itself (a -march with FMA) would break.
target_compile_options(test_grid PRIVATE -ffp-contract=off)
