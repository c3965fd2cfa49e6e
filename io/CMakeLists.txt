# HDF5 stays inside io (io/h5_detail.hpp is internal): PRIVATE, so no consumer sees its headers
ogm_library(ogm_io PUBLIC ogm_core yaml-cpp nlohmann_json::nlohmann_json PRIVATE ogm_hdf5)
