starfix_add_test(config_sensor_yaml_test sensor_yaml_test.cpp LINKS starfix::config)
starfix_add_test(config_scenario_test scenario_test.cpp LINKS starfix::config)
