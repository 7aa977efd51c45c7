# A program of its own that uses an installed starfix: renders one frame at a given attitude and solves it.
#   cmake -S examples/consumer -B build-consumer -DCMAKE_PREFIX_PATH=<prefix> && cmake --build build-consumer
cmake_minimum_required(VERSION 3.25)
project(starfix_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(starfix 0.1 REQUIRED)
add_executable(render_and_solve render_and_solve.cpp)
target_link_libraries(render_and_solve PRIVATE starfix::render starfix::pipeline starfix::config)
