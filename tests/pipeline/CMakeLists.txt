file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
ogm_test(test_pipeline SOURCES ${srcs} LIBS ogm_pipeline LABELS unit)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/regression.cmake)
  include(${CMAKE_CURRENT_SOURCE_DIR}/regression.cmake)  # regression suites (docs/REGRESSION.md)
endif()

# End to end: the real `ogmsim generate` / `merge` (SUMO -> LiDAR -> grids -> HDF5). The
# CTest fixture `generate_real` makes one small dataset once per ctest run:
#   fixtures/generate/real.h5 (+ real_kitti/, real_tracks/)  intersection.yaml, 3 sequences
#   (one per split), 20-frame runs, --jobs 2, both exports
set(OGM_GENERATE_DIR ${PROJECT_BINARY_DIR}/fixtures/generate)
add_test(NAME generate_real
         COMMAND sh -c "mkdir -p '${OGM_GENERATE_DIR}' && exec '$<TARGET_FILE:ogmsim>' --quiet generate \
'${PROJECT_SOURCE_DIR}/scenarios/intersection.yaml' --sequences 3 --run-frames 20 --jobs 2 --force \
--export-kitti --export-tracks --out '${OGM_GENERATE_DIR}/real.h5'")
set_tests_properties(generate_real PROPERTIES FIXTURES_SETUP generate_real LABELS e2e TIMEOUT 600)
add_executable(test_generate_e2e ${CMAKE_CURRENT_SOURCE_DIR}/e2e_generate/test_generate_cli.cpp)
target_link_libraries(test_generate_e2e PRIVATE ogm_io ogm_core GTest::gtest GTest::gtest_main)
target_compile_definitions(test_generate_e2e PRIVATE OGM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                           OGMSIM_BIN="$<TARGET_FILE:ogmsim>" OGM_GENERATE_DIR="${OGM_GENERATE_DIR}"
                           SYSTEM_PYTHON3="${SYSTEM_PYTHON3}")
add_dependencies(test_generate_e2e ogmsim)
ogm_warnings(test_generate_e2e)
gtest_discover_tests(test_generate_e2e WORKING_DIRECTORY ${PROJECT_BINARY_DIR}
                     PROPERTIES LABELS e2e FIXTURES_REQUIRED generate_real TIMEOUT 600 DISCOVERY_TIMEOUT 60)
