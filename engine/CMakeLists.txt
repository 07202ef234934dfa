# Data and orchestration: particle store, Morton sort, neighbour search, boundaries and bodies,
# the per-half-step pipeline, time stepping, output.
file(GLOB IBSPH_ENGINE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(ibsph_engine STATIC ${IBSPH_ENGINE_SOURCES})
target_include_directories(ibsph_engine PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ibsph_engine PUBLIC ibsph_kernels ibsph_options nlohmann_json::nlohmann_json)
target_compile_definitions(ibsph_engine PUBLIC IBSPH_VERSION="${PROJECT_VERSION}")
