ogm_library(ogm_io PUBLIC ogm_core yaml-cpp nlohmann_json::nlohmann_json ogm_hdf5)
