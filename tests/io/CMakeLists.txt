file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
ogm_test(test_io SOURCES ${srcs} LIBS ogm_io LABELS unit)
