# Numerical passes: pure functions over SoA spans and neighbour blocks (no I/O, no allocation,
# no knowledge of scenarios). Depends on nothing in engine/ or scenarios/.
file(GLOB IBSPH_KERNEL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(ibsph_kernels STATIC ${IBSPH_KERNEL_SOURCES})
set_target_properties(ibsph_kernels PROPERTIES EXPORT_NAME kernels)
target_include_directories(ibsph_kernels PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(ibsph_kernels PUBLIC ibsph_xsimd ibsph_arch PRIVATE $<BUILD_INTERFACE:ibsph_warnings>)
# GCC 12's own AVX-512 headers (_mm512_undefined_* initialising themselves, GCC bug 105593, fixed in
# GCC 13) make every inlined xsimd AVX-512 call of the kernels warn, as -Wmaybe-uninitialized or,
# depending on inlining, -Wuninitialized: silenced for these files, with that compiler only.
target_compile_options(ibsph_kernels PRIVATE
  $<$<AND:$<CXX_COMPILER_ID:GNU>,$<VERSION_LESS:$<CXX_COMPILER_VERSION>,13>>:-Wno-maybe-uninitialized -Wno-uninitialized>)
