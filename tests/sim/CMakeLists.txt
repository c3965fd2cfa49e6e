file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
ogm_test(test_sim SOURCES ${srcs} LIBS ogm_sim ogm_io ogm_core LABELS unit)
