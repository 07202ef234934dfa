# build/bin/ibsph: runs any case file (ibsph run), checks one (ibsph check), lists the keys (ibsph keys).
add_executable(ibsph main.cpp)
target_link_libraries(ibsph PRIVATE ibsph_cli ibsph_warnings)
