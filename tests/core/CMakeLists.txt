starfix_add_test(core_rotation_test rotation_test.cpp LINKS starfix::core)
starfix_add_test(core_time_test time_test.cpp LINKS starfix::core PkgConfig::ERFA)
starfix_add_test(core_earth_test earth_test.cpp LINKS starfix::core PkgConfig::ERFA)
starfix_add_test(core_camera_test camera_test.cpp LINKS starfix::core)
