# The service's tests: in-process API tests (GoogleTest, httplib::Client against a Service
# on an ephemeral port), the end-to-end script against the real binary, and the OpenAPI
# conformance check.
file(GLOB SERVER_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
if(NOT TARGET shearcell_server OR NOT SERVER_TESTS)
  return()
endif()
add_executable(server_tests ${SERVER_TESTS})
target_link_libraries(server_tests PRIVATE shearcell_server GTest::gtest_main shearcell_warnings)
target_include_directories(server_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(server_tests PRIVATE
  SHEARCELL_TEST_SCENES="${CMAKE_CURRENT_SOURCE_DIR}/scenes"
  SHEARCELL_OPENAPI="${CMAKE_SOURCE_DIR}/api/openapi.yaml")
gtest_discover_tests(server_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 180 LABELS server)

find_program(BASH bash)
find_program(CURL curl)
if(BASH AND CURL)
  add_test(NAME server_end_to_end
    COMMAND ${BASH} ${CMAKE_CURRENT_SOURCE_DIR}/end_to_end.sh $<TARGET_FILE:shearcelld>
            ${CMAKE_CURRENT_SOURCE_DIR}/scenes)
  set_tests_properties(server_end_to_end PROPERTIES TIMEOUT 240 LABELS server)
endif()
if(EXISTS /usr/bin/python3)
  add_test(NAME server_openapi_conformance
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/openapi_conformance.py
            $<TARGET_FILE:shearcelld> ${CMAKE_SOURCE_DIR}/api/openapi.yaml
            ${CMAKE_CURRENT_SOURCE_DIR}/scenes/small.json)
  set_tests_properties(server_openapi_conformance PROPERTIES TIMEOUT 120 LABELS server)
endif()
