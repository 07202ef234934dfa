add_executable(falling_cylinder main.cpp)
target_link_libraries(falling_cylinder PRIVATE ibsph_engine CLI11::CLI11)
target_include_directories(falling_cylinder PRIVATE ${PROJECT_SOURCE_DIR})
