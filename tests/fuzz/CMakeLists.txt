# Fuzz targets (libFuzzer, with -DSHEARCELL_FUZZ=ON and clang: tests/fuzz/run_fuzzers.sh)
# and, in every build with the server, the test that replays their kept findings.
if(NOT TARGET shearcell_server)
  return()
endif()
set(FUZZ_TARGET_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/scene_codec_target.cpp
                        ${CMAKE_CURRENT_SOURCE_DIR}/http_request_target.cpp)

add_executable(fuzz_regression_test fuzz_regression_test.cpp ${FUZZ_TARGET_SOURCES})
target_link_libraries(fuzz_regression_test PRIVATE shearcell_server GTest::gtest_main
                                                   shearcell_warnings)
target_compile_definitions(fuzz_regression_test PRIVATE
  SHEARCELL_FUZZ_DIR="${CMAKE_CURRENT_SOURCE_DIR}" SHEARCELL_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
gtest_discover_tests(fuzz_regression_test DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120
                     LABELS fuzz)

if(SHEARCELL_FUZZ)
  foreach(target scene_codec http_request)
    add_executable(fuzz_${target} ${CMAKE_CURRENT_SOURCE_DIR}/${target}_target.cpp)
    target_compile_definitions(fuzz_${target} PRIVATE SHEARCELL_FUZZ_ENTRY)
    target_compile_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
    target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
    target_link_libraries(fuzz_${target} PRIVATE shearcell_server)
  endforeach()
endif()
