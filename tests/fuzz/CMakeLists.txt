# Fuzzing of every reader of user files (tests/fuzz/fuzz_readers.cpp). Two builds of the same targets:
# - here, with any compiler: fuzz_replay runs the seed corpus (corpus/<reader>/) and the regressions that `make fuzz`
#   found (regressions/<reader>/) once each, a ctest per reader;
# - with STARFIX_FUZZ (clang, `make fuzz`): one libFuzzer executable per reader, run for a fixed number of inputs.
set(fuzz_readers frame catalog calibration poses results sensor scenario png tiff)
set(fuzz_links starfix::core starfix::catalog starfix::config starfix::pipeline starfix::sim starfix::starid)

if(STARFIX_FUZZ)
  add_custom_target(fuzzers)
  foreach(reader IN LISTS fuzz_readers)
    add_executable(fuzz_${reader} fuzz_readers.cpp)
    target_compile_definitions(fuzz_${reader} PRIVATE STARFIX_FUZZ_READER="${reader}")
    target_link_libraries(fuzz_${reader} PRIVATE ${fuzz_links})
    target_link_options(fuzz_${reader} PRIVATE -fsanitize=fuzzer)
    set_target_properties(fuzz_${reader} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
    add_dependencies(fuzzers fuzz_${reader})
  endforeach()
  return()
endif()

add_executable(fuzz_replay fuzz_readers.cpp replay_main.cpp)
target_link_libraries(fuzz_replay PRIVATE ${fuzz_links})
starfix_warnings(fuzz_replay)
set_target_properties(fuzz_replay PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
foreach(reader IN LISTS fuzz_readers)
  add_test(NAME fuzz.replay_${reader}
    COMMAND fuzz_replay ${reader} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${reader} ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${reader})
endforeach()
