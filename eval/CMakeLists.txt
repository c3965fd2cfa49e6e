ogm_library(ogm_eval PUBLIC ogm_core ogm_io PRIVATE ${OpenCV_LIBS} ogm_osmesa ogm_plplot)
target_include_directories(ogm_eval SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
