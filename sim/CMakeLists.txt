ogm_library(ogm_sim PUBLIC ogm_core ogm_io PRIVATE ogm_libsumo)
target_compile_definitions(ogm_sim PRIVATE OGM_NETGENERATE="${NETGENERATE_EXECUTABLE}"
                                          OGM_NETCONVERT="${NETCONVERT_EXECUTABLE}")
