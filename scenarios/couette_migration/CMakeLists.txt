add_executable(couette_migration main.cpp)
target_link_libraries(couette_migration PRIVATE ibsph_cli ibsph_warnings)
ibsph_embed_case(couette_migration ${CMAKE_CURRENT_SOURCE_DIR}/case.json)
