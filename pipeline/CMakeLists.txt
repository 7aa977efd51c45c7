# pipeline: one image in (calibration, extraction, identification, attitude, refraction stars out), the sensor's
# options for starid, image lists and the calibration file. Depends on core, catalog and starid; never on render
# (real cameras have no renderer) nor nav.
starfix_add_library(pipeline
  SOURCES src/attitude_pipeline.cpp src/sensor_options.cpp src/image_list.cpp src/calibration_file.cpp src/sequence.cpp src/camera_fit.cpp src/process_rows.cpp
  PUBLIC_LINKS starfix::core starfix::catalog starfix::starid opencv_core
  PRIVATE_LINKS PkgConfig::CFITSIO)
