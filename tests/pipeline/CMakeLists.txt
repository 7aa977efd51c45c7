starfix_add_test(pipeline_sequence_test sequence_test.cpp LINKS starfix::pipeline starfix::config)
starfix_add_test(pipeline_camera_fit_test camera_fit_test.cpp LINKS starfix::pipeline)
