# libOSMesa is opened at run time (eval/render.cpp), so only its header is needed here:
# a machine without it still runs metrics and reports, and `render` says what is missing.
ogm_library(ogm_eval PUBLIC ogm_core ogm_io PRIVATE ${OpenCV_LIBS} ogm_plplot ${CMAKE_DL_LIBS})
target_include_directories(ogm_eval SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS} ${OSMESA_INCLUDE_DIR})
