# core: frames, rotations, time, Earth, camera model, atmosphere. Depends on nothing of the project's own.
starfix_add_library(core
  SOURCES src/rotation.cpp src/time.cpp src/earth.cpp src/sensor_config.cpp
  PUBLIC_LINKS Eigen3::Eigen
  PRIVATE_LINKS PkgConfig::ERFA)
