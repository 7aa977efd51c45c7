starfix_add_test(catalog_io_test io_test.cpp LINKS starfix::catalog PkgConfig::CFITSIO)
starfix_add_test(catalog_apparent_test apparent_test.cpp LINKS starfix::catalog PkgConfig::ERFA)
starfix_add_test(catalog_sky_index_test sky_index_test.cpp LINKS starfix::catalog)
starfix_add_bench(catalog_bench catalog_bench.cpp LINKS starfix::catalog)
