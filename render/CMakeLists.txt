# render: photometry, PSF, rasterisers (CPU reference, OSMesa, EGL), detector noise, frame rendering.
# Depends on core and catalog. The GL backends are built where their libraries are found (StarfixDependencies):
# OSMesa and EGL each linked alone, never libGL/libOpenGL (see src/gl_star_program.cpp).

# starfix_render_sources(<out-var> <with-osmesa> <with-egl>): the sources, links and definitions of a render library
# with that choice of backends. The library below uses the build's; the render tests build one without OSMesa too,
# the build a machine without libOSMesa gets.
function(starfix_render_variant target with_osmesa with_egl)
  set(dir ${PROJECT_SOURCE_DIR}/render/src)
  set(sources ${dir}/psf.cpp ${dir}/cpu_rasterizer.cpp ${dir}/backends.cpp ${dir}/noise.cpp ${dir}/noise_avx2.cpp
      ${dir}/noise_avx512.cpp ${dir}/sky_quantile.cpp
      ${dir}/frame_renderer.cpp)
  set(links Threads::Threads opencv_core)
  if(with_osmesa OR with_egl)
    list(APPEND sources ${dir}/gl_star_program.cpp)
  endif()
  if(with_osmesa)
    list(APPEND sources ${dir}/osmesa_rasterizer.cpp)
    list(APPEND links PkgConfig::OSMESA)
  endif()
  if(with_egl)
    list(APPEND sources ${dir}/egl_rasterizer.cpp)
    list(APPEND links PkgConfig::EGL)
  endif()
  target_sources(${target} PRIVATE ${sources})
  # AVX-512 has fused multiply-adds: contracted into them, the vector lanes' sums would differ from the scalar
  # loop's. Not precompiled: GCC restores the header's optimisation options with it, and the contraction came back.
  # GCC 12 warns of the undefined source register inside its own AVX-512 intrinsics (GCC bug 105593): not ours.
  set_source_files_properties(${dir}/noise_avx512.cpp TARGET_DIRECTORY ${target} PROPERTIES
    COMPILE_OPTIONS "-ffp-contract=off;$<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>" SKIP_PRECOMPILE_HEADERS ON)
  target_link_libraries(${target} PRIVATE ${links})
  target_compile_definitions(${target} PRIVATE STARFIX_WITH_OSMESA=$<BOOL:${with_osmesa}>
                                               STARFIX_WITH_EGL=$<BOOL:${with_egl}>)
endfunction()

starfix_add_library(render PUBLIC_LINKS starfix::core starfix::catalog)
starfix_render_variant(starfix_render ${STARFIX_OSMESA} ${STARFIX_EGL})
