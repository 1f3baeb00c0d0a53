# io tests: gtest suites, helper programs for the crash and layout checks, and h5py
# checks run by the system python (/usr/bin/python3 sees Debian's h5py; a venv may not).
file(GLOB IO_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
add_executable(io_tests ${IO_TEST_SOURCES})
target_include_directories(io_tests SYSTEM PRIVATE ${HDF5_INCLUDE_DIRS})
target_link_libraries(io_tests PRIVATE shearcell_io ${HDF5_C_LIBRARIES} GTest::gtest_main
  shearcell_warnings)

# Writes frames in a loop and reports each one on stdout: the kill test SIGKILLs it.
add_executable(io_frame_writer_helper frame_writer_helper.cpp)
target_include_directories(io_frame_writer_helper PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(io_frame_writer_helper SYSTEM PRIVATE ${HDF5_INCLUDE_DIRS})
target_link_libraries(io_frame_writer_helper PRIVATE shearcell_io shearcell_warnings)
add_dependencies(io_tests io_frame_writer_helper)
target_compile_definitions(io_tests PRIVATE
  SHEARCELL_FRAME_WRITER_HELPER="$<TARGET_FILE:io_frame_writer_helper>")

gtest_discover_tests(io_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 60)

# H5MD layout, checked from outside our code with h5py.
add_test(NAME io_h5md_layout
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_h5md_layout.py
          $<TARGET_FILE:io_frame_writer_helper> ${CMAKE_CURRENT_BINARY_DIR}/layout)
set_tests_properties(io_h5md_layout PROPERTIES TIMEOUT 60)

# The shearcell program end to end (exit codes, validation, restart bit-identity, SIGINT).
if(TARGET shearcell)
  foreach(case usage validate restart packing sigint)
    add_test(NAME io_cli_${case}
      COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_cli.py $<TARGET_FILE:shearcell>
              ${CMAKE_CURRENT_SOURCE_DIR}/scenes ${CMAKE_CURRENT_BINARY_DIR}/cli_${case} ${case})
    set_tests_properties(io_cli_${case} PROPERTIES TIMEOUT 120)
  endforeach()
endif()
