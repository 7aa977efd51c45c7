# The dependency direction, read from the targets' link properties (not from the source text): at generate time
# each library's LINK_LIBRARIES is written out, and check_links.cmake follows them transitively.
get_property(libraries GLOBAL PROPERTY STARFIX_LIBRARIES)
set(modules "")  # loadable modules built over the libraries: held to the library rules too
if(TARGET starfix_python)
  list(APPEND modules starfix_python)
endif()
set(lines "")
foreach(lib IN LISTS libraries modules starfix_apps)
  string(APPEND lines "set(links_${lib} \"$<TARGET_PROPERTY:${lib},LINK_LIBRARIES>\")\n")
endforeach()
string(APPEND lines "set(libraries \"${libraries}\")\nset(modules \"${modules}\")\n")
file(GENERATE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/links.cmake CONTENT "${lines}")
add_test(NAME architecture.link_direction
  COMMAND ${CMAKE_COMMAND} -DLINKS=${CMAKE_CURRENT_BINARY_DIR}/links.cmake -P ${CMAKE_CURRENT_SOURCE_DIR}/check_links.cmake)
set_tests_properties(architecture.link_direction PROPERTIES PASS_REGULAR_EXPRESSION "link direction holds")
