# A program outside the engine's tree that uses the installed package: what a C++ user writes.
#   cmake -S tests/install_example -B example_build -DCMAKE_PREFIX_PATH=<install prefix>
cmake_minimum_required(VERSION 3.25)
project(ibsph_install_example LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
find_package(ibsph 0.1 REQUIRED)
add_executable(cavity_against_the_api main.cpp)
target_link_libraries(cavity_against_the_api PRIVATE ibsph::engine)
