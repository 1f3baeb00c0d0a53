add_test(NAME install_and_find_package
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_install.sh ${CMAKE_BINARY_DIR} ${CMAKE_SOURCE_DIR})
set_tests_properties(install_and_find_package PROPERTIES TIMEOUT 300 LABELS install)
