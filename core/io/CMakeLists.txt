file(GLOB SRC CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
if(NOT SRC)
  return()  # nothing implemented yet
endif()
add_library(shearcell_io STATIC ${SRC})
target_include_directories(shearcell_io PUBLIC include PRIVATE src)
target_include_directories(shearcell_io SYSTEM PRIVATE ${HDF5_INCLUDE_DIRS})
# The analysis target appears once its sources exist; until then the trajectory and
# checkpoint code builds and links on its own (the recorder needs it at link time).
if(TARGET shearcell_analysis)
  target_link_libraries(shearcell_io PUBLIC shearcell_analysis)
else()
  target_include_directories(shearcell_io PUBLIC ${CMAKE_SOURCE_DIR}/core/analysis/include)
endif()
target_link_libraries(shearcell_io PUBLIC shearcell_core nlohmann_json::nlohmann_json
  PRIVATE ${HDF5_C_LIBRARIES} shearcell_warnings)
string(TOUPPER "${CMAKE_BUILD_TYPE}" _sc_bt)
set(SHEARCELL_BUILD_FLAGS "${CMAKE_BUILD_TYPE} ${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION} ${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${_sc_bt}}")
string(STRIP "${SHEARCELL_BUILD_FLAGS}" SHEARCELL_BUILD_FLAGS)
target_compile_definitions(shearcell_io PRIVATE SHEARCELL_BUILD_FLAGS="${SHEARCELL_BUILD_FLAGS}")
