file(GLOB BENCHES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
foreach(b ${BENCHES})
  get_filename_component(name ${b} NAME_WE)
  add_executable(${name} ${b})
  target_link_libraries(${name} PRIVATE shearcell_core shearcell_json shearcell_run shearcell_warnings)
  target_compile_definitions(${name} PRIVATE SHEARCELL_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
endforeach()

# The service's load generator needs only the HTTP client and JSON, not the engine.
if(TARGET shearcelld)
  add_executable(status_latency ${CMAKE_CURRENT_SOURCE_DIR}/service/status_latency.cpp)
  target_link_libraries(status_latency PRIVATE PkgConfig::HTTPLIB nlohmann_json::nlohmann_json Threads::Threads shearcell_warnings)
endif()
