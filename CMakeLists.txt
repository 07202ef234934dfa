cmake_minimum_required(VERSION 3.25)
project(ibsph VERSION 0.1.0 LANGUAGES CXX)

# IB-SPH engine: weakly compressible SPH with direct and immersed-boundary solid treatments.
# Every dependency is a Debian package found with find_package; nothing is vendored or downloaded.

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# Instruction set: the host's by default (AVX-512 on the development machines);
# IBSPH_PORTABLE=ON builds for baseline x86-64 (SSE2) so binaries run anywhere.
option(IBSPH_PORTABLE "Build for baseline x86-64 instead of -march=native" OFF)
option(IBSPH_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(IBSPH_BUILD_BENCH "Build the Google Benchmark suite" ON)
option(IBSPH_BUILD_TESTS "Build the Catch2 test suite" ON)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(xsimd 8 REQUIRED)
# Debian's xsimd target lists "xtl" as a link library although xsimd's headers do not need it
# (xtl is only for xtensor's complex types); use the headers alone.
add_library(ibsph_xsimd INTERFACE)
target_include_directories(ibsph_xsimd SYSTEM INTERFACE ${xsimd_INCLUDE_DIRS})
find_package(OpenMP)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)
include(PythonWithNumpy)
include(EmbedCase)

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

add_library(ibsph_options INTERFACE)
target_compile_options(ibsph_options INTERFACE -Wall -Wextra -Wpedantic)
if(IBSPH_PORTABLE)
  target_compile_options(ibsph_options INTERFACE -march=x86-64 -mtune=generic)
else()
  target_compile_options(ibsph_options INTERFACE -march=native)
endif()
# No -ffast-math: the physics tests compare against round-off and the NaN guard must see NaNs.
if(IBSPH_SANITIZE)
  target_compile_options(ibsph_options INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  target_link_options(ibsph_options INTERFACE -fsanitize=address,undefined)
endif()
if(OpenMP_CXX_FOUND)
  target_link_libraries(ibsph_options INTERFACE OpenMP::OpenMP_CXX)
endif()

add_subdirectory(kernels)
add_subdirectory(engine)
add_subdirectory(scenarios)

if(IBSPH_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(IBSPH_BUILD_BENCH)
  add_subdirectory(bench)
endif()
