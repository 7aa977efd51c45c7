cmake_minimum_required(VERSION 3.25)
project(starfix VERSION 0.1.0 LANGUAGES CXX)

# Release by default: the pipeline's speed targets are measured on optimised code.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# The static libraries also go into shared objects (a Python module): position-independent code throughout.
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
# gold links the test executables, each over the large static libraries, 7x faster than the default linker.
include(CheckLinkerFlag)
check_linker_flag(CXX "-fuse-ld=gold" STARFIX_HAVE_GOLD)
if(STARFIX_HAVE_GOLD)
  add_link_options(-fuse-ld=gold)
endif()

option(STARFIX_BUILD_TESTS "Build the tests and benchmarks" ON)
option(STARFIX_PYTHON "Build the Python module (needs pybind11-dev and python3-dev)" ON)
option(STARFIX_MPI "Run the command's trials and frames over MPI ranks (needs libopenmpi-dev)" ON)
set(STARFIX_PYTHON_INSTALL_DIR lib/python3/dist-packages CACHE STRING
  "Where `cmake --install` puts the Python package, relative to the prefix (Debian's layout)")

include(GNUInstallDirs)
list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(StarfixHelpers)
include(StarfixDependencies)  # the libraries' own dependencies; starfixConfig.cmake finds the same ones

find_package(CLI11 REQUIRED)
if(STARFIX_MPI)
  find_package(MPI COMPONENTS CXX)
  if(NOT MPI_CXX_FOUND)
    message(STATUS "starfix: MPI off (libopenmpi-dev not found): the command runs on one machine")
    set(STARFIX_MPI OFF)
  endif()
endif()
if(STARFIX_PYTHON)
  # Debian's interpreter, which sees python3-numpy and python3-pytest (another python3 may come first on PATH).
  if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python_EXECUTABLE /usr/bin/python3)
  endif()
  set(PYBIND11_FINDPYTHON ON)
  find_package(Python 3.9 COMPONENTS Interpreter Development.Module)
  find_package(pybind11 2.6 CONFIG)
  if(NOT Python_FOUND OR NOT pybind11_FOUND)
    message(STATUS "starfix: Python module off (pybind11-dev or python3-dev not found)")
    set(STARFIX_PYTHON OFF)
  endif()
endif()
if(STARFIX_BUILD_TESTS)
  find_package(GTest REQUIRED)
  find_package(benchmark REQUIRED)
endif()

# Where the build keeps the imported catalogue (see Makefile: `make catalog`). The tests read it from here.
set(STARFIX_DATA_DIR ${CMAKE_BINARY_DIR}/data)
set(STARFIX_KSTARS_DAT ${CMAKE_BINARY_DIR}/third_party/kstars/stars.dat)

add_subdirectory(core)
add_subdirectory(catalog)
add_subdirectory(render)
add_subdirectory(starid)
add_subdirectory(nav)
add_subdirectory(pipeline)
add_subdirectory(config)
add_subdirectory(sim)
add_subdirectory(cluster)
add_subdirectory(apps)
if(STARFIX_PYTHON)
  add_subdirectory(python)
endif()

# The command finds its files relative to itself: <prefix>/share/starfix when installed, and the same layout in the
# build tree (links to the source tree's assets and scripts), so build/bin/starfix and an installed one search alike.
file(MAKE_DIRECTORY ${CMAKE_BINARY_DIR}/share/starfix)
file(CREATE_LINK ${PROJECT_SOURCE_DIR}/assets ${CMAKE_BINARY_DIR}/share/starfix/assets SYMBOLIC)
file(CREATE_LINK ${PROJECT_SOURCE_DIR}/scripts ${CMAKE_BINARY_DIR}/share/starfix/scripts SYMBOLIC)

include(StarfixInstall)

if(STARFIX_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
