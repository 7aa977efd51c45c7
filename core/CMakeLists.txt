# core: frames, rotations, time, Earth, camera model, sensor configuration and the frame file format.
# Depends on nothing of the project's own. cfitsio is public: core/fits.hpp, the FITS adapters' shared helpers,
# includes <fitsio.h>.
starfix_add_library(core
  SOURCES src/rotation.cpp src/time.cpp src/earth.cpp src/sensor_config.cpp src/camera.cpp src/frame_file.cpp src/fits_structure.cpp src/psf.cpp src/atmosphere.cpp src/limb.cpp src/text_file.cpp src/file_kind.cpp src/parallel.cpp src/work_queue.cpp src/csv.cpp src/sky_direction.cpp src/linalg.cpp src/earth_radiance.cpp
  PUBLIC_LINKS Eigen3::Eigen PkgConfig::CFITSIO Threads::Threads
  PRIVATE_LINKS PkgConfig::ERFA)
