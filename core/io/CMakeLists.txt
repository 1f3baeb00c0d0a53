file(GLOB SRC CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
if(NOT SRC)
  return()  # nothing implemented yet
endif()
add_library(shearcell_io STATIC ${SRC})
target_include_directories(shearcell_io PUBLIC include PRIVATE src)
target_include_directories(shearcell_io SYSTEM PRIVATE ${HDF5_INCLUDE_DIRS})
# The file formats only: no analysis (the recorder that feeds one lives in core/run).
target_link_libraries(shearcell_io PUBLIC shearcell_core nlohmann_json::nlohmann_json
  PRIVATE ${HDF5_C_LIBRARIES} shearcell_warnings)
