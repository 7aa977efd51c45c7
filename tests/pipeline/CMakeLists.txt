starfix_add_test(pipeline_sequence_test sequence_test.cpp LINKS starfix::pipeline starfix::config)
starfix_add_test(pipeline_camera_fit_test camera_fit_test.cpp LINKS starfix::pipeline)
starfix_add_test(pipeline_unknown_scale_test unknown_scale_test.cpp LINKS starfix::pipeline starfix::config starfix::sim ONE_PROCESS)
starfix_add_test(pipeline_real_camera_test real_camera_test.cpp LINKS starfix::pipeline starfix::sim ONE_PROCESS)
