ogm_library(ogm_model PUBLIC ogm_core ogm_io PRIVATE ogm_torch)
