# apps: the `starfix` command. starfix_apps holds the subcommands (linked by tests/apps); the executable is a
# one-line main. apps is the only folder that links every module.
starfix_add_library(apps
  SOURCES src/cli.cpp src/config.cpp src/yaml_config.cpp src/cmd_info.cpp src/cmd_demo.cpp src/cmd_catalog.cpp src/cmd_render.cpp src/paths.cpp src/pose_csv.cpp src/io_util.cpp src/sensor_bridge.cpp src/image_list.cpp src/cmd_detect.cpp
  src/centroid_tune.cpp src/cmd_tune.cpp src/pipeline.cpp src/cmd_process.cpp
  src/scenario.cpp src/nav_run.cpp src/cmd_nav.cpp src/e2e.cpp src/cmd_e2e.cpp src/calibration.cpp src/cmd_calibrate.cpp
  PUBLIC_LINKS starfix::core starfix::catalog starfix::render starfix::starid starfix::nav yaml-cpp CLI11::CLI11 opencv_core opencv_imgproc opencv_imgcodecs)
target_compile_definitions(starfix_apps PRIVATE STARFIX_ASSETS_DIR="${PROJECT_SOURCE_DIR}/assets"
  STARFIX_SCRIPTS_DIR="${PROJECT_SOURCE_DIR}/scripts"
  STARFIX_DATA_DIR="${STARFIX_DATA_DIR}" STARFIX_KSTARS_DAT="${STARFIX_KSTARS_DAT}")

add_executable(starfix src/main.cpp)
target_link_libraries(starfix PRIVATE starfix::apps)
starfix_warnings(starfix)
