# Google Benchmark programs for the hot paths (docs/PERFORMANCE.md records their figures).
file(GLOB bench_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
foreach(src ${bench_srcs})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE ogm_pipeline benchmark::benchmark)
  target_compile_definitions(${name} PRIVATE OGM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  ogm_warnings(${name})
endforeach()
