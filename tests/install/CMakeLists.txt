# Install into a temporary prefix, build examples/consumer against it, run it and the installed command.
add_test(NAME install.package_and_consumer
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install_test.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(install.package_and_consumer PROPERTIES COST 100 PASS_REGULAR_EXPRESSION "install_test: installed"
  TIMEOUT 600)
