# catalog: star catalogue readers, the FITS catalogue format, apparent places and the sky index. Depends on core.
starfix_add_library(catalog
  SOURCES src/catalog.cpp src/io.cpp src/apparent.cpp src/sky_index.cpp
  PUBLIC_LINKS starfix::core
  PRIVATE_LINKS PkgConfig::ERFA PkgConfig::CFITSIO)
