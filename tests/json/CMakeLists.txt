file(GLOB JSON_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(json_tests ${JSON_TEST_SOURCES})
target_link_libraries(json_tests PRIVATE shearcell_json GTest::gtest_main shearcell_warnings)
# The schema and the example scenes are tested where they live.
target_compile_definitions(json_tests PRIVATE SHEARCELL_API_DIR="${PROJECT_SOURCE_DIR}/api")
gtest_discover_tests(json_tests)
