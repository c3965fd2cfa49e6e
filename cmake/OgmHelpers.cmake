# ogm_existing(OUT libs...): drop project libraries (ogm_*) that have no code yet.
function(ogm_existing out)
  set(res)
  foreach(l ${ARGN})
    if(l MATCHES "^ogm_" AND NOT TARGET ${l})
      continue()
    endif()
    list(APPEND res ${l})
  endforeach()
  set(${out} ${res} PARENT_SCOPE)
endfunction()

# Warnings for project code only; third-party headers come in as SYSTEM includes.
function(ogm_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Werror)
endfunction()

# ogm_library(NAME DEPS...): one static library per folder, sources globbed from the
# folder (headers live beside sources; includes are rooted at the repository).
function(ogm_library name)
  cmake_parse_arguments(ARG "" "" "PUBLIC;PRIVATE" ${ARGN})
  file(GLOB_RECURSE srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
  if(NOT srcs)
    return()  # a library is created when its first code arrives
  endif()
  add_library(${name} STATIC ${srcs})
  target_include_directories(${name} PUBLIC ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/generated)
  ogm_existing(pub ${ARG_PUBLIC})
  ogm_existing(priv ${ARG_PRIVATE})
  target_link_libraries(${name} PUBLIC ${pub} PRIVATE ${priv})
  ogm_warnings(${name})
endfunction()

# ogm_test(NAME SOURCES... LIBS ...): one GoogleTest program per tests/ folder.
function(ogm_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  ogm_existing(libs ${ARG_LIBS})
  target_link_libraries(${name} PRIVATE ${libs} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE OGM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                             OGM_BINARY_DIR="${PROJECT_BINARY_DIR}")
  ogm_warnings(${name})
  include(GoogleTest)
  gtest_discover_tests(${name} WORKING_DIRECTORY ${PROJECT_BINARY_DIR}
                       PROPERTIES LABELS "${ARG_LABELS}" DISCOVERY_TIMEOUT 60)
endfunction()
