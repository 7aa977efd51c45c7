# nav: the ballistic truth, IMU simulation, i-frame SINS, the 15-state error model and the information filter.
# Depends on core only: star-sensor results reach it through apps and tests as plain measurements.
starfix_add_library(nav
  SOURCES src/gravity.cpp src/trajectory.cpp src/imu.cpp src/sins.cpp src/error_model.cpp src/information_filter.cpp
  src/refraction_height.cpp src/measurements.cpp src/navigator.cpp src/simulated_sensor.cpp src/linear_twin.cpp
  PUBLIC_LINKS starfix::core)
