file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
ogm_test(test_eval SOURCES ${srcs} LIBS ogm_eval ogm_core LABELS unit)
