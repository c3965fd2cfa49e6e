ogm_library(ogm_pipeline PUBLIC ogm_core ogm_io ogm_sim ogm_lidar ogm_grid ogm_model ogm_eval
            PRIVATE spdlog::spdlog TBB::tbb)
