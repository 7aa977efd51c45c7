# Warnings as errors on the project's own targets only (never on CMAKE_CXX_FLAGS, never on dependencies).
function(starfix_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion
    $<$<BOOL:${STARFIX_WERROR}>:-Werror>)
endfunction()

# Precompiled headers: the heavy third-party headers are parsed once per group of targets instead of once per source
# file (Eigen costs 2.5 s a file, CLI11 9 s, pybind11 7.5 s, GoogleTest 2 s: most of a clean build). The libraries
# share one PCH (starfix_core's), the tests another; the command and the Python module have their own.
# -DSTARFIX_PCH=OFF builds without them (and so checks that every file includes what it uses).
option(STARFIX_PCH "Precompile the heavy third-party headers" ON)
set(STARFIX_PCH_HEADERS <algorithm> <cmath> <cstdint> <map> <memory> <optional> <sstream> <string> <vector>
  <Eigen/Core> <Eigen/Geometry>)

# starfix_precompile(<target> [GROUP <name>] [HEADERS ...]): with GROUP, the first target of the group compiles the
# PCH (common headers plus HEADERS) and later ones reuse it (their compile options must be the same); without, the
# target has a PCH of its own.
function(starfix_precompile target)
  cmake_parse_arguments(ARG "NO_COMMON" "GROUP" "HEADERS" ${ARGN})
  if(NOT STARFIX_PCH)
    return()
  endif()
  if(ARG_GROUP)
    get_property(owner GLOBAL PROPERTY STARFIX_PCH_${ARG_GROUP})
    if(owner)
      target_precompile_headers(${target} REUSE_FROM ${owner})
      return()
    endif()
    set_property(GLOBAL PROPERTY STARFIX_PCH_${ARG_GROUP} ${target})
  endif()
  if(ARG_NO_COMMON)
    target_precompile_headers(${target} PRIVATE ${ARG_HEADERS})
  else()
    target_precompile_headers(${target} PRIVATE ${STARFIX_PCH_HEADERS} ${ARG_HEADERS})
  endif()
endfunction()

# starfix_add_library(<module> SOURCES ... PUBLIC_LINKS ... PRIVATE_LINKS ... [NO_INSTALL]): target starfix_<module>,
# alias starfix::<module> (the name it is exported under too), public headers in <module>/include/starfix/<module>/,
# installed with the headers into the starfix package unless NO_INSTALL; the libraries' shared PCH unless NO_PCH.
function(starfix_add_library module)
  cmake_parse_arguments(ARG "NO_INSTALL;NO_PCH" "" "SOURCES;PUBLIC_LINKS;PRIVATE_LINKS" ${ARGN})
  add_library(starfix_${module} STATIC ${ARG_SOURCES})
  add_library(starfix::${module} ALIAS starfix_${module})
  set_target_properties(starfix_${module} PROPERTIES EXPORT_NAME ${module} OUTPUT_NAME starfix_${module})
  target_include_directories(starfix_${module} PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                                      $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(starfix_${module} PUBLIC ${ARG_PUBLIC_LINKS} PRIVATE ${ARG_PRIVATE_LINKS})
  starfix_warnings(starfix_${module})
  if(NOT ARG_NO_PCH)
    starfix_precompile(starfix_${module} GROUP libraries)
  endif()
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
  # Precompiled, libstdc++'s inlined string copies lose their system-header exemption in GCC 12 and -O1 then reports
  # its known false positives there (GCC bugs 105329, 105651): those three warnings are off in the tests.
  target_compile_options(${name} PRIVATE -Wno-conversion -O1 -Wno-array-bounds -Wno-stringop-overflow
    -Wno-stringop-overread)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  starfix_precompile(${name} GROUP tests NO_COMMON HEADERS <gtest/gtest.h> <Eigen/Core> <Eigen/Geometry>)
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
