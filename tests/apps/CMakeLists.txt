file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
ogm_test(test_apps SOURCES ${srcs} LIBS ogm_core LABELS e2e)
target_compile_definitions(test_apps PRIVATE OGMSIM_BIN="$<TARGET_FILE:ogmsim>")
add_dependencies(test_apps ogmsim)
