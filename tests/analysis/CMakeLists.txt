file(GLOB ANALYSIS_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
add_executable(analysis_tests ${ANALYSIS_TEST_SOURCES})
target_link_libraries(analysis_tests PRIVATE shearcell_analysis GTest::gtest_main shearcell_warnings)
gtest_discover_tests(analysis_tests)
