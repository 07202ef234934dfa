# Data and orchestration: particle store, Morton sort, neighbour search, boundaries and bodies,
# the per-half-step pipeline, time stepping, the case layer, output.
file(GLOB IBSPH_ENGINE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(ibsph_engine STATIC ${IBSPH_ENGINE_SOURCES})
set_target_properties(ibsph_engine PROPERTIES EXPORT_NAME engine)
target_include_directories(ibsph_engine PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(ibsph_engine PUBLIC ibsph_kernels ibsph_arch nlohmann_json::nlohmann_json PRIVATE $<BUILD_INTERFACE:ibsph_warnings>)
target_compile_definitions(ibsph_engine PUBLIC IBSPH_VERSION="${PROJECT_VERSION}")
# The neighbour listing inlines xsimd's AVX-512 calls too: see kernels/CMakeLists.txt (GCC 12 bug 105593).
set_source_files_properties(neighbour_search.cpp PROPERTIES COMPILE_OPTIONS
  "$<$<AND:$<CXX_COMPILER_ID:GNU>,$<VERSION_LESS:$<CXX_COMPILER_VERSION>,13>>:-Wno-maybe-uninitialized;-Wno-uninitialized>")
