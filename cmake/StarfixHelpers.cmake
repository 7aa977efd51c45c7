# Warnings as errors on the project's own targets only (never on CMAKE_CXX_FLAGS, never on dependencies).
function(starfix_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion -Werror)
endfunction()

# starfix_add_library(<module> SOURCES ... PUBLIC_LINKS ... PRIVATE_LINKS ... [NO_INSTALL]): target starfix_<module>,
# alias starfix::<module> (the name it is exported under too), public headers in <module>/include/starfix/<module>/,
# installed with the headers into the starfix package unless NO_INSTALL.
function(starfix_add_library module)
  cmake_parse_arguments(ARG "NO_INSTALL" "" "SOURCES;PUBLIC_LINKS;PRIVATE_LINKS" ${ARGN})
  add_library(starfix_${module} STATIC ${ARG_SOURCES})
  add_library(starfix::${module} ALIAS starfix_${module})
  set_target_properties(starfix_${module} PROPERTIES EXPORT_NAME ${module} OUTPUT_NAME starfix_${module})
  target_include_directories(starfix_${module} PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                                      $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(starfix_${module} PUBLIC ${ARG_PUBLIC_LINKS} PRIVATE ${ARG_PRIVATE_LINKS})
  starfix_warnings(starfix_${module})
  if(NOT ARG_NO_INSTALL)
    install(TARGETS starfix_${module} EXPORT starfixTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
    install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
    set_property(GLOBAL APPEND PROPERTY STARFIX_LIBRARIES starfix_${module})
  endif()
endfunction()
# starfix_add_test(<name> <source> LINKS ... [ONE_PROCESS]): one GoogleTest executable, registered with ctest test by
# test; ONE_PROCESS registers it as a single ctest instead, for suites whose tests share an expensive fixture (built
# once per process: test by test, every test would build it again).
function(starfix_add_test name source)
  cmake_parse_arguments(ARG "ONE_PROCESS" "" "LINKS;LABELS" ${ARGN})
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE ${ARG_LINKS} GTest::gtest GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_compile_definitions(${name} PRIVATE
    STARFIX_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    STARFIX_DATA_DIR="${STARFIX_DATA_DIR}"
    STARFIX_KSTARS_DAT="${STARFIX_KSTARS_DAT}")
  starfix_warnings(${name})
  # Tests mix counts and statistics freely: implicit integer-to-double conversions are intended there. -O1: the
  # test sources only drive the libraries (built -O3); it compiles them a third faster, for the same results.
  target_compile_options(${name} PRIVATE -Wno-conversion -O1)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  if(ARG_ONE_PROCESS)
    add_test(NAME ${name} COMMAND ${name})
    set_tests_properties(${name} PROPERTIES LABELS "${ARG_LABELS}")
  else()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "${ARG_LABELS}")
  endif()
endfunction()

# starfix_add_bench(<name> <source> LINKS ...): a Google Benchmark executable (run by `make bench`, not ctest).
# Not part of the default build (`make test` does not need them): the `benches` target builds them all.
if(NOT TARGET benches)
  add_custom_target(benches)
endif()
function(starfix_add_bench name source)
  cmake_parse_arguments(ARG "" "" "LINKS" ${ARGN})
  add_executable(${name} EXCLUDE_FROM_ALL ${source})
  add_dependencies(benches ${name})
  target_link_libraries(${name} PRIVATE ${ARG_LINKS} benchmark::benchmark)
  target_compile_definitions(${name} PRIVATE STARFIX_SOURCE_DIR="${PROJECT_SOURCE_DIR}" STARFIX_DATA_DIR="${STARFIX_DATA_DIR}")
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  starfix_warnings(${name})
  target_compile_options(${name} PRIVATE -Wno-conversion)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)
endfunction()

# starfix_add_cli_test(<name> RC <code> REGEX <regex> ARGS ...): runs `starfix ARGS` and checks the exit code and
# that the output matches the regex (usage errors exit 2, runtime errors 1, both with a message naming the fault).
# SETUP / REQUIRES name ctest fixtures (a test that renders frames for another to read; REQUIRES "a;b" for two).
function(starfix_add_cli_test name)
  cmake_parse_arguments(ARG "" "RC;REGEX;SETUP" "REQUIRES;ARGS" ${ARGN})  # REQUIRES: a list (ARGN splits "a;b")
  add_test(NAME cli.${name}
    COMMAND ${PROJECT_SOURCE_DIR}/tests/apps/expect_cli.sh ${ARG_RC} ${ARG_REGEX} -- $<TARGET_FILE:starfix> ${ARG_ARGS})
  if(ARG_SETUP)
    set_tests_properties(cli.${name} PROPERTIES FIXTURES_SETUP ${ARG_SETUP})
  endif()
  if(ARG_REQUIRES)
    set_tests_properties(cli.${name} PROPERTIES FIXTURES_REQUIRED "${ARG_REQUIRES}")
  endif()
endfunction()
