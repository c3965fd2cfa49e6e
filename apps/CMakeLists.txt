file(GLOB app_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(ogmsim ${app_srcs})
ogm_existing(app_libs ogm_pipeline ogm_model ogm_eval ogm_grid ogm_io ogm_core)
target_link_libraries(ogmsim PRIVATE ${app_libs}
                                     CLI11::CLI11 spdlog::spdlog)
ogm_warnings(ogmsim)
