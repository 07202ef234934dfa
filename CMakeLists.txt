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

# Instruction set: the host's by default (AVX-512 or AVX2 on the development machines);
# IBSPH_PORTABLE=ON builds for baseline x86-64 (SSE2) so binaries run anywhere.
option(IBSPH_PORTABLE "Build for baseline x86-64 instead of -march=native" OFF)
option(IBSPH_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(IBSPH_BUILD_BENCH "Build the Google Benchmark suite" ON)
option(IBSPH_BUILD_TESTS "Build the Catch2 test suite" ON)

find_package(xsimd 8 REQUIRED)
# Debian's xsimd target lists "xtl" as a link library although xsimd's headers do not need it
# (xtl is only for xtensor's complex types); use the headers alone.
add_library(ibsph_xsimd INTERFACE)
target_include_directories(ibsph_xsimd SYSTEM INTERFACE ${xsimd_INCLUDE_DIRS})
set_target_properties(ibsph_xsimd PROPERTIES EXPORT_NAME xsimd_headers)
find_package(OpenMP)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)
include(PythonWithNumpy)
include(EmbedCase)

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

# What code that includes the engine's headers must be compiled with: the instruction set (the
# SIMD kernels are inline in the headers, so a program linking the engine must use the same one),
# OpenMP and the sanitizers. Exported with the engine (ibsph::arch).
add_library(ibsph_arch INTERFACE)
set_target_properties(ibsph_arch PROPERTIES EXPORT_NAME arch)
if(IBSPH_PORTABLE)
  target_compile_options(ibsph_arch INTERFACE -march=x86-64 -mtune=generic)
else()
  target_compile_options(ibsph_arch INTERFACE -march=native)
endif()
# No -ffast-math: the physics tests compare against round-off and the NaN guard must see NaNs.
if(IBSPH_SANITIZE)
  target_compile_options(ibsph_arch INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  target_link_options(ibsph_arch INTERFACE -fsanitize=address,undefined)
endif()
if(OpenMP_CXX_FOUND)
  target_link_libraries(ibsph_arch INTERFACE OpenMP::OpenMP_CXX)
endif()
# This project's own warnings (not exported).
add_library(ibsph_warnings INTERFACE)
target_compile_options(ibsph_warnings INTERFACE -Wall -Wextra -Wpedantic)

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

# The engine as a package: `cmake --install build --prefix P` puts the libraries, the headers
# (under P/include/ibsph) and ibsphConfig.cmake in place; find_package(ibsph) then gives the
# targets ibsph::engine and ibsph::kernels (tests/install_example/ is such a user).
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
install(TARGETS ibsph_engine ibsph_kernels ibsph_arch ibsph_xsimd EXPORT ibsphTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/ibsph)
install(DIRECTORY engine kernels DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/ibsph FILES_MATCHING PATTERN "*.hpp")
install(EXPORT ibsphTargets NAMESPACE ibsph:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/ibsph)
configure_package_config_file(cmake/ibsphConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/ibsphConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/ibsph)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/ibsphConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/ibsphConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/ibsphConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/ibsph)
