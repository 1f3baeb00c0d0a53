file(GLOB SRC CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
if(NOT SRC)
  return()  # nothing implemented yet
endif()
add_library(shearcell_analysis STATIC ${SRC})
target_include_directories(shearcell_analysis PUBLIC include PRIVATE src)
target_link_libraries(shearcell_analysis PUBLIC shearcell_core nlohmann_json::nlohmann_json PRIVATE shearcell_warnings)
