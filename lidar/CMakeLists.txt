ogm_library(ogm_lidar PUBLIC ogm_core PRIVATE embree TBB::tbb)
