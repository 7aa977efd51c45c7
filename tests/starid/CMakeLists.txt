# starid tests may use the renderer to make images: the rule is only that the starid library never links it.
starfix_add_test(starid_crlb_test crlb_test.cpp LINKS starfix::starid)
starfix_add_test(starid_attitude_test attitude_test.cpp LINKS starfix::starid)
starfix_add_test(starid_identify_test identify_test.cpp LINKS starfix::starid)
starfix_add_test(starid_background_test background_test.cpp LINKS starfix::starid)
starfix_add_test(starid_centroid_test centroid_test.cpp LINKS starfix::starid starfix::render)
starfix_add_test(starid_detect_test detect_test.cpp LINKS starfix::starid starfix::render opencv_imgcodecs)
starfix_add_bench(starid_bench starid_bench.cpp LINKS starfix::starid starfix::render)
starfix_add_bench(identify_bench identify_bench.cpp LINKS starfix::starid starfix::render)
