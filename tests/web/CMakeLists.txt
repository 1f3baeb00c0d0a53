# The dashboard in headless Chromium against the real daemon (tests/web/conftest.py);
# screenshots of each page land in <build>/web-test-artefacts.
if(TARGET shearcelld AND TARGET dashboard)
  add_test(NAME web_dashboard
           COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR})
  set_tests_properties(web_dashboard PROPERTIES
    ENVIRONMENT "SHEARCELL_DAEMON=$<TARGET_FILE:shearcelld>;SHEARCELL_WEB_ARTEFACTS=${CMAKE_BINARY_DIR}/web-test-artefacts"
    TIMEOUT 600
    LABELS "web")
endif()
