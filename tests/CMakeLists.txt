include(GoogleTest)
# One folder per layer; each owns its CMakeLists.
foreach(suite core json io run analysis server client install web slurm fuzz reliability)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${suite}/CMakeLists.txt)
    add_subdirectory(${suite})
  endif()
endforeach()
