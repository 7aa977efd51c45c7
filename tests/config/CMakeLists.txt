starfix_add_test(config_sensor_yaml_test sensor_yaml_test.cpp LINKS starfix::config)
# starid only for its list of centroiders, which the scenario's must equal.
starfix_add_test(config_scenario_test scenario_test.cpp LINKS starfix::config starfix::starid)
