file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
ogm_test(test_core SOURCES ${srcs} LIBS ogm_core LABELS unit)
