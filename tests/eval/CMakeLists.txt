file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
ogm_test(test_eval SOURCES ${srcs} LIBS ogm_eval ogm_core LABELS unit)

# End to end: the real ogmsim binary (`evaluate`, `render`).
file(GLOB e2e_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/e2e/*.cpp)
ogm_test(test_eval_e2e SOURCES ${e2e_srcs} LIBS ogm_eval ogm_core LABELS e2e)
target_compile_definitions(test_eval_e2e PRIVATE OGMSIM_BIN="$<TARGET_FILE:ogmsim>")
add_dependencies(test_eval_e2e ogmsim)
