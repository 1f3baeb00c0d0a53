# The Slurm executor against a real single-node Slurm that the test starts and stops
# (run_tests.sh); skipped (exit 77) where Slurm is not installed or not root.
if(TARGET shearcelld AND EXISTS /usr/bin/python3)
  add_test(NAME slurm_executor
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_tests.sh $<TARGET_FILE:shearcelld>)
  set_tests_properties(slurm_executor PROPERTIES
    SKIP_RETURN_CODE 77
    TIMEOUT 400
    LABELS "slurm")
endif()
