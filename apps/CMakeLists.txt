# apps: the `starfix` command, and nothing else: each subcommand parses its options, calls one library function,
# then prints and writes. starfix_apps holds the subcommands (the CLI tests link it); the executable is a one-line
# main. The only target that links CLI11, and the only one that knows where the default files live (paths.cpp).
starfix_add_library(apps
  SOURCES src/cli.cpp src/cli_checks.cpp src/paths.cpp src/io_util.cpp src/study_cli.cpp src/cmd_info.cpp src/cmd_demo.cpp
  src/cmd_catalog.cpp src/cmd_render.cpp src/cmd_detect.cpp src/cmd_tune.cpp src/cmd_process.cpp src/cmd_score.cpp
  src/cmd_calibrate.cpp src/cmd_calibrate_camera.cpp src/cmd_nav.cpp src/cmd_e2e.cpp src/job.cpp
  PUBLIC_LINKS starfix::sim starfix::pipeline starfix::config starfix::cluster CLI11::CLI11
  PRIVATE_LINKS opencv_imgproc opencv_imgcodecs
  NO_INSTALL NO_PCH)
starfix_precompile(starfix_apps HEADERS <CLI/CLI.hpp> <iomanip> <iostream>)
# Two unity sources of ten subcommands: each file spent ~9 s instantiating the same CLI11 and library templates (170 s
# of a clean build's 730 CPU-s); together they take ~50 s. One edited subcommand recompiles its ten.
set_target_properties(starfix_apps PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 10)

add_executable(starfix src/main.cpp)
target_link_libraries(starfix PRIVATE starfix::apps)
starfix_warnings(starfix)
install(TARGETS starfix RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
