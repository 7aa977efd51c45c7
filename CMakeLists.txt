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
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(StarfixHelpers)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
find_package(PkgConfig REQUIRED)
pkg_check_modules(ERFA REQUIRED IMPORTED_TARGET erfa)
pkg_check_modules(CFITSIO REQUIRED IMPORTED_TARGET cfitsio)

# Where the build keeps the imported catalogue (see Makefile: `make catalog`).
set(STARFIX_DATA_DIR ${CMAKE_BINARY_DIR}/data)
set(STARFIX_KSTARS_DAT ${CMAKE_BINARY_DIR}/third_party/kstars/stars.dat)

add_subdirectory(core)
add_subdirectory(catalog)
add_subdirectory(render)
add_subdirectory(starid)
add_subdirectory(nav)
add_subdirectory(apps)

enable_testing()
add_subdirectory(tests)
