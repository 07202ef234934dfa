add_executable(couette_migration main.cpp)
target_link_libraries(couette_migration PRIVATE ibsph_engine CLI11::CLI11)
target_include_directories(couette_migration PRIVATE ${PROJECT_SOURCE_DIR})
