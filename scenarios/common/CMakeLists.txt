# What the runners share (scenarios/common/case_cli.hpp): flags, running a case, exit codes.
add_library(ibsph_cli STATIC case_cli.cpp)
target_link_libraries(ibsph_cli PUBLIC ibsph_engine CLI11::CLI11 PRIVATE ibsph_warnings)
target_include_directories(ibsph_cli PUBLIC ${PROJECT_SOURCE_DIR})
