# The engine: pure C++ and Eigen, no I/O, no threads that outlive a call.
file(GLOB SHEARCELL_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(shearcell_core STATIC ${SHEARCELL_CORE_SOURCES})
target_include_directories(shearcell_core
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>
  PRIVATE src)
target_link_libraries(shearcell_core PUBLIC Eigen3::Eigen Threads::Threads PRIVATE shearcell_warnings)

# The version string, generated at configure time into its own small library.
configure_file(version/version.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/version.cpp @ONLY)
add_library(shearcell_version STATIC ${CMAKE_CURRENT_BINARY_DIR}/generated/version.cpp)
target_include_directories(shearcell_version
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(shearcell_core PUBLIC shearcell_version)

add_subdirectory(json)      # scene codec (nlohmann-json)
add_subdirectory(analysis)  # critical state, distributions, fits
add_subdirectory(io)        # trajectories and checkpoints (HDF5): the file formats
add_subdirectory(run)       # make_simulation, the run recorder and the analysis feed
add_subdirectory(cli)       # the `shearcell` command line
