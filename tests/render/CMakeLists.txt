pkg_check_modules(WCSLIB REQUIRED IMPORTED_TARGET wcslib)
starfix_add_test(render_psf_test psf_test.cpp LINKS starfix::render)
starfix_add_test(render_noise_test noise_test.cpp LINKS starfix::render)
starfix_add_test(render_random_test random_test.cpp LINKS starfix::render)
target_include_directories(render_random_test PRIVATE ${PROJECT_SOURCE_DIR}/render/src)  # the internal header
starfix_add_test(render_sky_quantile_test sky_quantile_test.cpp LINKS starfix::render)
target_include_directories(render_sky_quantile_test PRIVATE ${PROJECT_SOURCE_DIR}/render/src)

# The rasteriser and frame tests run against the build's render library and, where the build has both GL backends,
# against one built without OSMesa too (what a machine with Mesa 25.1 or later builds): the same tests through EGL.
set(render_variants starfix::render)
if(STARFIX_OSMESA AND STARFIX_EGL)
  add_library(starfix_render_without_osmesa STATIC)
  target_include_directories(starfix_render_without_osmesa PUBLIC ${PROJECT_SOURCE_DIR}/render/include)
  target_link_libraries(starfix_render_without_osmesa PUBLIC starfix::core starfix::catalog)
  starfix_warnings(starfix_render_without_osmesa)
  starfix_precompile(starfix_render_without_osmesa GROUP libraries)
  starfix_render_variant(starfix_render_without_osmesa OFF ON)
  list(APPEND render_variants starfix_render_without_osmesa)
endif()
foreach(lib IN LISTS render_variants)
  if(lib STREQUAL "starfix::render")
    set(suffix "")
    set(with_osmesa ${STARFIX_OSMESA})
    set(one_process "")
  else()
    set(suffix "_without_osmesa")
    set(with_osmesa OFF)
    set(one_process ONE_PROCESS)  # one ctest each: the test names would repeat the first variant's
  endif()
  starfix_add_test(render_rasterizer_test${suffix} rasterizer_test.cpp LINKS ${lib} ${one_process})
  starfix_add_test(render_frame_test${suffix} frame_renderer_test.cpp LINKS ${lib} PkgConfig::WCSLIB PkgConfig::CFITSIO
    ${one_process})
  foreach(t render_rasterizer_test${suffix} render_frame_test${suffix})
    target_compile_definitions(${t} PRIVATE STARFIX_EXPECT_OSMESA=$<BOOL:${with_osmesa}>
                                            STARFIX_EXPECT_EGL=$<BOOL:${STARFIX_EGL}>)
  endforeach()
endforeach()
starfix_add_bench(render_bench render_bench.cpp LINKS starfix::render)
