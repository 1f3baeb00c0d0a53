cmake_minimum_required(VERSION 3.25)
# The one version number of the project: VERSION at the root (the Python client's
# __version__ is checked against it by a test).
file(STRINGS ${CMAKE_CURRENT_SOURCE_DIR}/VERSION SHEARCELL_VERSION LIMIT_COUNT 1)
project(shearcell VERSION ${SHEARCELL_VERSION} LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# Rebuilds in several checkouts share compiled objects when ccache is installed.
find_program(SHEARCELL_CCACHE ccache)
if(SHEARCELL_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${SHEARCELL_CCACHE})
endif()

option(SHEARCELL_WERROR "Treat warnings as errors" OFF)
option(SHEARCELL_WITH_SERVER "Build shearcelld and its tests" ON)
set(SHEARCELL_SANITIZE "" CACHE STRING "Sanitizers, e.g. address,undefined or thread")

# Our own targets get the strict warnings; third-party headers come in as SYSTEM includes.
add_library(shearcell_warnings INTERFACE)
target_compile_options(shearcell_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wsign-conversion
  $<$<BOOL:${SHEARCELL_WERROR}>:-Werror>)
if(SHEARCELL_SANITIZE)
  add_compile_options(-fsanitize=${SHEARCELL_SANITIZE} -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=${SHEARCELL_SANITIZE})
endif()
# libFuzzer targets (tests/fuzz): every library gets the fuzzer's coverage instrumentation.
option(SHEARCELL_FUZZ "Build the libFuzzer targets (clang only)" OFF)
if(SHEARCELL_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "SHEARCELL_FUZZ needs clang (CXX=clang++)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

find_package(Threads REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
find_package(GTest REQUIRED)

# Version string compiled into trajectories and /v1/service-info.
execute_process(COMMAND git describe --always --dirty --tags
  WORKING_DIRECTORY ${CMAKE_SOURCE_DIR} OUTPUT_VARIABLE SHEARCELL_GIT
  OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT SHEARCELL_GIT)
  set(SHEARCELL_GIT "unknown")
endif()
set(SHEARCELL_VERSION_STRING "${PROJECT_VERSION}+${SHEARCELL_GIT}")

add_subdirectory(core)
if(SHEARCELL_WITH_SERVER)
  add_subdirectory(server)
  add_subdirectory(web)
endif()
add_subdirectory(bench)

enable_testing()
add_subdirectory(tests)

# Install: the two programs, the engine library and its headers, and a CMake package so
# that another project can `find_package(shearcell)` and link `shearcell::core`.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
set_target_properties(shearcell_core PROPERTIES EXPORT_NAME core)
set_target_properties(shearcell_version PROPERTIES EXPORT_NAME version)
set_target_properties(shearcell_warnings PROPERTIES EXPORT_NAME warnings)
install(TARGETS shearcell_core shearcell_version shearcell_warnings EXPORT shearcellTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY core/include/shearcell DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
  FILES_MATCHING PATTERN "*.h")
install(TARGETS shearcell RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
if(TARGET shearcelld)
  # shearcell-run-job beside shearcelld: the Slurm executor submits the one beside itself.
  install(TARGETS shearcelld shearcell-run-job RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
set(SHEARCELL_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/shearcell)
install(EXPORT shearcellTargets NAMESPACE shearcell:: DESTINATION ${SHEARCELL_CMAKE_DIR})
configure_package_config_file(cmake/shearcellConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/shearcellConfig.cmake INSTALL_DESTINATION ${SHEARCELL_CMAKE_DIR})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/shearcellConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/shearcellConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/shearcellConfigVersion.cmake DESTINATION ${SHEARCELL_CMAKE_DIR})
