# Script mode (cmake -P), run by the ogm_build_info target before every build: writes the
# build-info header with the git hash of the commit being built ("-dirty" when tracked
# files have uncommitted changes). configure_file rewrites OUT only when its content
# changes, so a build without a new commit recompiles nothing.
# Inputs: SRC (source tree), IN (template), OUT (header), PROJECT_VERSION.
execute_process(COMMAND git rev-parse --short=12 HEAD WORKING_DIRECTORY ${SRC}
                OUTPUT_VARIABLE OGM_GIT_HASH OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
execute_process(COMMAND git status --porcelain --untracked-files=no WORKING_DIRECTORY ${SRC}
                OUTPUT_VARIABLE OGM_GIT_DIRTY OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT OGM_GIT_HASH)
  set(OGM_GIT_HASH "unknown")
elseif(OGM_GIT_DIRTY)
  set(OGM_GIT_HASH "${OGM_GIT_HASH}-dirty")
endif()
configure_file(${IN} ${OUT} @ONLY)
