ogm_library(ogm_grid PUBLIC ogm_core)
# sqrt without errno handling lets the per-point loops vectorise (no semantic change:
# every argument is a sum of squares).
target_compile_options(ogm_grid PRIVATE -fno-math-errno)
