# starid tests may use the renderer to make images: the rule is only that the starid library never links it.
starfix_add_test(starid_crlb_test crlb_test.cpp LINKS starfix::starid)
starfix_add_test(starid_attitude_test attitude_test.cpp LINKS starfix::starid)
starfix_add_test(starid_identify_test identify_test.cpp LINKS starfix::starid)
starfix_add_test(starid_background_test background_test.cpp LINKS starfix::starid)
target_include_directories(starid_background_test PRIVATE ${PROJECT_SOURCE_DIR}/starid/src)  # median9.hpp
starfix_add_test(starid_calibration_test calibration_test.cpp LINKS starfix::starid starfix::render)
starfix_add_test(starid_centroid_test centroid_test.cpp LINKS starfix::starid starfix::render)
starfix_add_test(starid_detect_test detect_test.cpp LINKS starfix::starid starfix::render opencv_imgcodecs)
starfix_add_bench(starid_bench starid_bench.cpp LINKS starfix::starid starfix::render)
starfix_add_bench(identify_bench identify_bench.cpp LINKS starfix::starid starfix::render)
starfix_add_test(starid_image_file_test image_file_test.cpp LINKS starfix::starid PkgConfig::TIFF opencv_imgcodecs opencv_imgproc)
