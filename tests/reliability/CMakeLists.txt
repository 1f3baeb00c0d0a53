# SIGKILL at random moments while clients submit jobs and sweeps (crash_consistency.py):
# the short run of the test command; the 50-kill run is in docs/reliability.md. The drain
# wait only matters on a loaded machine (about 30 jobs at ~0.5 s each; at load 15 they took
# 5 s each and 90 s was too short).
if(TARGET shearcelld AND EXISTS /usr/bin/python3)
  add_test(NAME reliability_crash_consistency
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/crash_consistency.py --kills 8
            --seed 8 --max-round-s 0.8 --submit-gap-s 0.8 --daemon $<TARGET_FILE:shearcelld>
            --drain-timeout-s 240)
  set_tests_properties(reliability_crash_consistency PROPERTIES TIMEOUT 360 LABELS server)
endif()
