# config: the YAML files users write (sensor, scenario) into the plain structs of core and nav. yaml-cpp stays
# private: no public header names it.
starfix_add_library(config
  SOURCES src/yaml_config.cpp src/sensor_yaml.cpp src/scenario.cpp
  PUBLIC_LINKS starfix::core starfix::nav
  PRIVATE_LINKS yaml-cpp)
