# The dashboard shearcelld serves at GET / (docs/dashboard.md): web/src and uPlot's built
# files (from npm, pinned by package-lock.json) copied flat into
# <build>/share/shearcell/web: the daemon's default --web-dir is <bin>/../share/shearcell/web,
# the same in the build tree and once installed. Without npm the rest of the build goes
# on and GET / says why.
set(SHEARCELL_WEB_DIR ${CMAKE_BINARY_DIR}/share/shearcell/web)
find_program(SHEARCELL_NPM npm)
if(NOT SHEARCELL_NPM)
  message(STATUS "npm not found: the web dashboard will not be built (GET / will say so)")
endif()
add_custom_target(dashboard ALL
  COMMAND ${CMAKE_COMMAND} -DNPM=${SHEARCELL_NPM} -DSRC=${CMAKE_CURRENT_SOURCE_DIR}
          -DEXAMPLES=${CMAKE_SOURCE_DIR}/api/examples -DNPM_DIR=${CMAKE_CURRENT_BINARY_DIR}/npm
          -DOUT=${SHEARCELL_WEB_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/build_dashboard.cmake
  COMMENT "Dashboard assets -> ${SHEARCELL_WEB_DIR}"
  VERBATIM)
install(DIRECTORY ${SHEARCELL_WEB_DIR} DESTINATION share/shearcell OPTIONAL)
