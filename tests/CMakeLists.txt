# One GoogleTest program per source folder (tests/<folder>/test_<class>.cpp), plus
# end-to-end tests of the ogmsim binary in tests/apps.
foreach(dir core io sim lidar grid model eval pipeline apps scripts)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
