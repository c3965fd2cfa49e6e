# Build provenance (version, git hash) baked in at configure time.
execute_process(COMMAND git rev-parse --short=12 HEAD WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                OUTPUT_VARIABLE OGM_GIT_HASH OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
execute_process(COMMAND git status --porcelain --untracked-files=no WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                OUTPUT_VARIABLE OGM_GIT_DIRTY OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT OGM_GIT_HASH)
  set(OGM_GIT_HASH "unknown")
elseif(OGM_GIT_DIRTY)
  set(OGM_GIT_HASH "${OGM_GIT_HASH}-dirty")
endif()
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/build_info.hpp.in ${PROJECT_BINARY_DIR}/generated/core/build_info.hpp @ONLY)
ogm_library(ogm_core PUBLIC Eigen3::Eigen)
