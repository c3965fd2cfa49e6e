ogm_library(ogm_lidar PUBLIC ogm_core PRIVATE embree TBB::tbb)
# No fused multiply-adds: the AVX-512 kernels of lidar.cpp must round like the portable path.
target_compile_options(ogm_lidar PRIVATE -ffp-contract=off)
