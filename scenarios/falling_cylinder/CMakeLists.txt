add_executable(falling_cylinder main.cpp)
target_link_libraries(falling_cylinder PRIVATE ibsph_cli ibsph_warnings)
ibsph_embed_case(falling_cylinder ${CMAKE_CURRENT_SOURCE_DIR}/case.json)
