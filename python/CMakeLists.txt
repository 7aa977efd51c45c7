# python: the `starfix` Python module. A pybind11 extension (_starfix) over the engine's libraries and a small
# pure-Python package around it (default files, the nav submodule, type stubs). Built into build/python/starfix
# (PYTHONPATH=build/python) and installed into <prefix>/${STARFIX_PYTHON_INSTALL_DIR}/starfix. An edge like
# apps/: it knows where the default files live (starfix/_paths.py); the libraries still take every path.
# NO_EXTRAS: no link-time optimisation (it recompiled the bindings serially at link time, ~30 s of a clean build).
pybind11_add_module(starfix_python MODULE NO_EXTRAS
  src/module.cpp src/convert.cpp src/sensor_catalog.cpp src/frames.cpp src/pipeline.cpp src/nav.cpp)
target_link_libraries(starfix_python PRIVATE starfix::sim starfix::pipeline starfix::config opencv_core)
starfix_warnings(starfix_python)
# pybind11's headers are system headers; its casts trip -Wshadow/-Wconversion in our own lambdas.
target_compile_options(starfix_python PRIVATE -Wno-shadow -Wno-conversion)
starfix_precompile(starfix_python HEADERS <pybind11/pybind11.h> <pybind11/numpy.h> <pybind11/stl.h>)
set(package_dir ${CMAKE_BINARY_DIR}/python/starfix)
# Two unity sources of three files each: the pybind11 casters are instantiated twice instead of once per file.
set_target_properties(starfix_python PROPERTIES OUTPUT_NAME _starfix LIBRARY_OUTPUT_DIRECTORY ${package_dir}
  UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 3)

set(STARFIX_PYTHON_FILES __init__.py _paths.py nav.py __init__.pyi nav.pyi py.typed)
foreach(f IN LISTS STARFIX_PYTHON_FILES)
  configure_file(starfix/${f} ${package_dir}/${f} COPYONLY)  # copied again whenever the source changes
endforeach()

install(TARGETS starfix_python LIBRARY DESTINATION ${STARFIX_PYTHON_INSTALL_DIR}/starfix)
list(TRANSFORM STARFIX_PYTHON_FILES PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/starfix/)
install(FILES ${STARFIX_PYTHON_FILES} DESTINATION ${STARFIX_PYTHON_INSTALL_DIR}/starfix)
