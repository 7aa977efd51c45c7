starfix_add_test(pipeline_sequence_test sequence_test.cpp LINKS starfix::pipeline starfix::config)
