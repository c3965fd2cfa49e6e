# Build provenance (version, git hash): the header is regenerated at build time, not only
# at configure time, so an incremental build after a commit records that commit.
set(OGM_BUILD_INFO ${PROJECT_BINARY_DIR}/generated/core/build_info.hpp)
set(OGM_BUILD_INFO_ARGS -DSRC=${PROJECT_SOURCE_DIR} -DIN=${CMAKE_CURRENT_SOURCE_DIR}/build_info.hpp.in
    -DOUT=${OGM_BUILD_INFO} -DPROJECT_VERSION=${PROJECT_VERSION} -P ${PROJECT_SOURCE_DIR}/cmake/OgmBuildInfo.cmake)
execute_process(COMMAND ${CMAKE_COMMAND} ${OGM_BUILD_INFO_ARGS})  # the header exists before the first build
add_custom_target(ogm_build_info COMMAND ${CMAKE_COMMAND} ${OGM_BUILD_INFO_ARGS} BYPRODUCTS ${OGM_BUILD_INFO}
                  COMMENT "Build provenance: git hash" VERBATIM)
ogm_library(ogm_core PUBLIC Eigen3::Eigen)
add_dependencies(ogm_core ogm_build_info)
