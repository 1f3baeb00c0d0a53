# shearcelld: owned by the server work; see server/README or the top-level README.
file(GLOB SRC CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
list(FILTER SRC EXCLUDE REGEX ".*/main\\.cpp$")
if(SRC)
  add_library(shearcell_server STATIC ${SRC})
  target_include_directories(shearcell_server PUBLIC include PRIVATE src)
  target_link_libraries(shearcell_server PUBLIC shearcell_core shearcell_json shearcell_run PkgConfig::HTTPLIB Threads::Threads PRIVATE shearcell_warnings)
  add_executable(shearcelld src/main.cpp)
  target_link_libraries(shearcelld PRIVATE shearcell_server shearcell_warnings)
  # What the Slurm executor runs on a compute node; built beside shearcelld, which finds it
  # there (--slurm-runner overrides).
  add_executable(shearcell-run-job node/run_job_main.cpp)
  target_link_libraries(shearcell-run-job PRIVATE shearcell_server shearcell_warnings)
endif()
