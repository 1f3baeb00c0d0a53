# run tests: make_simulation from each packing source, the recorder, the observable table.
file(GLOB RUN_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
add_executable(run_tests ${RUN_TEST_SOURCES})
target_include_directories(run_tests PRIVATE ${CMAKE_SOURCE_DIR}/tests/io)
target_include_directories(run_tests SYSTEM PRIVATE ${HDF5_INCLUDE_DIRS})
target_link_libraries(run_tests PRIVATE shearcell_run ${HDF5_C_LIBRARIES} GTest::gtest_main
  shearcell_warnings)
gtest_discover_tests(run_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120)
