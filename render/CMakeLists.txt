# render: photometry, PSF, rasterisers (CPU reference and OSMesa), detector noise, frame rendering.
# Depends on core and catalog. OSMesa is linked alone: never libGL/libOpenGL (see src/osmesa_rasterizer.cpp).
starfix_add_library(render
  SOURCES src/psf.cpp src/cpu_rasterizer.cpp src/osmesa_rasterizer.cpp src/noise.cpp src/frame_renderer.cpp
  PUBLIC_LINKS starfix::core starfix::catalog
  PRIVATE_LINKS PkgConfig::OSMESA Threads::Threads)
