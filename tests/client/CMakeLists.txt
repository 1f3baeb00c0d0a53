# The Python client's suite runs against the real daemon built here. Debian's
# interpreter is called explicitly: the python3 first on PATH may be one that cannot
# import python3-h5py / python3-numpy / python3-matplotlib / python3-pytest.
if(TARGET shearcelld)
  add_test(NAME client_pytest
           COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR})
  set_tests_properties(client_pytest PROPERTIES
    ENVIRONMENT "SHEARCELL_DAEMON=$<TARGET_FILE:shearcelld>"
    TIMEOUT 600
    LABELS "client")
endif()
