file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
# the dataset and HDF5-helper tests read files with io/h5_detail.hpp, so they see HDF5 themselves
ogm_test(test_io SOURCES ${srcs} LIBS ogm_io ogm_hdf5 LABELS unit)
# The dataset test reads files back with Debian's python3 + h5py (not a pyenv python).
target_compile_definitions(test_io PRIVATE SYSTEM_PYTHON3="${SYSTEM_PYTHON3}")
