ogm_library(ogm_grid PUBLIC ogm_core)
