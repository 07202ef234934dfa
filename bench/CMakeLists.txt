# Google Benchmark suite: one executable per pass family (bench_<family>.cpp -> bin/bench_<family>).
find_package(benchmark REQUIRED)
file(GLOB IBSPH_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
foreach(src ${IBSPH_BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE ibsph_engine benchmark::benchmark ibsph_warnings)
  target_compile_definitions(${name} PRIVATE IBSPH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endforeach()
# The symmetric-pair prototype inlines xsimd's AVX-512 calls: see kernels/CMakeLists.txt (GCC 12 bug 105593).
set_source_files_properties(bench_symmetric_pairs.cpp PROPERTIES COMPILE_OPTIONS
  "$<$<AND:$<CXX_COMPILER_ID:GNU>,$<VERSION_LESS:$<CXX_COMPILER_VERSION>,13>>:-Wno-maybe-uninitialized;-Wno-uninitialized>")
