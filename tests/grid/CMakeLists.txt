file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
ogm_test(test_grid SOURCES ${srcs} LIBS ogm_grid ogm_core LABELS unit)
