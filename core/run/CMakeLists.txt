# One run: a Simulation built from a scene and its packing, wired to its files (trajectory,
# checkpoints) and its analysis. The CLI and the service both run scenes through this.
file(GLOB SRC CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(shearcell_run STATIC ${SRC})
add_library(shearcell::run ALIAS shearcell_run)
target_include_directories(shearcell_run PUBLIC include PRIVATE src)
target_link_libraries(shearcell_run PUBLIC shearcell_core shearcell_io shearcell_analysis
  PRIVATE shearcell_warnings)
string(TOUPPER "${CMAKE_BUILD_TYPE}" _sc_bt)
set(SHEARCELL_BUILD_FLAGS "${CMAKE_BUILD_TYPE} ${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION} ${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${_sc_bt}}")
string(STRIP "${SHEARCELL_BUILD_FLAGS}" SHEARCELL_BUILD_FLAGS)
# Stored in each trajectory's /h5md/creator (the recorder writes the header).
target_compile_definitions(shearcell_run PRIVATE SHEARCELL_BUILD_FLAGS="${SHEARCELL_BUILD_FLAGS}")
