file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
ogm_test(test_lidar SOURCES ${srcs} LIBS ogm_lidar ogm_core LABELS unit)
