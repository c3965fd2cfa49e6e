ogm_library(ogm_grid PUBLIC ogm_core)
# sqrt without errno handling lets the per-point loops vectorise (no semantic change:
# every argument is a sum of squares). -fno-trapping-math lets GCC if-convert (and so
# vectorise) loops whose selects guard arithmetic; it changes no value, only whether
# floating-point exception flags may be raised (none is ever unmasked or read here).
# -ffp-contract=off: no a * b + c fused into one rounding in the AVX-512 clones of the
# per-point kernels (sweep_geometry.hpp, OGM_GRID_SIMD_CLONES), so every clone and the
# baseline give the same bits.
target_compile_options(ogm_grid PRIVATE -fno-math-errno -fno-trapping-math -ffp-contract=off)
