file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
ogm_test(test_pipeline SOURCES ${srcs} LIBS ogm_pipeline LABELS unit)
