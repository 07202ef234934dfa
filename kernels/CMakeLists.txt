# Numerical passes: pure functions over SoA spans and neighbour blocks (no I/O, no allocation,
# no knowledge of scenarios). Depends on nothing in engine/ or scenarios/.
file(GLOB IBSPH_KERNEL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(IBSPH_KERNEL_SOURCES)
  add_library(ibsph_kernels STATIC ${IBSPH_KERNEL_SOURCES})
  target_include_directories(ibsph_kernels PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(ibsph_kernels PUBLIC ibsph_xsimd Eigen3::Eigen ibsph_options)
else()
  add_library(ibsph_kernels INTERFACE)
  target_include_directories(ibsph_kernels INTERFACE ${PROJECT_SOURCE_DIR})
  target_link_libraries(ibsph_kernels INTERFACE ibsph_xsimd Eigen3::Eigen ibsph_options)
endif()
