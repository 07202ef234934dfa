# ibsph_embed_case(TARGET FILE): compiles FILE (a case file) into TARGET as
#   inline constexpr std::string_view embedded_case  (header "embedded_case.hpp"),
# so that a scenario binary runs its own case wherever it is started. CMake re-runs when the
# file changes.
function(ibsph_embed_case target json_file)
  file(READ ${json_file} content)
  set(dir ${CMAKE_CURRENT_BINARY_DIR}/embedded)
  file(CONFIGURE OUTPUT ${dir}/embedded_case.hpp
       CONTENT "#pragma once\n// Generated from @json_file@ by cmake/EmbedCase.cmake.\n#include <string_view>\ninline constexpr std::string_view embedded_case = R\"ibsph_case(@content@)ibsph_case\";\n"
       @ONLY)
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${json_file})
  target_include_directories(${target} PRIVATE ${dir})
endfunction()
