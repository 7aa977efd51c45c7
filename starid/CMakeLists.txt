# starid: detector calibration, background, detection, centroiding, CRLB, identification, attitude, refraction.
# Depends on core and catalog; never on render (simulation truth reaches it only through apps and tests).
starfix_add_library(starid
  SOURCES src/background.cpp src/detect.cpp src/centroid.cpp src/crlb.cpp src/extract.cpp src/attitude.cpp src/pattern_db.cpp src/identify.cpp src/refraction.cpp src/calibration.cpp src/image_file.cpp
  PUBLIC_LINKS starfix::core starfix::catalog opencv_core
  PRIVATE_LINKS opencv_imgproc opencv_imgcodecs PkgConfig::TIFF)
