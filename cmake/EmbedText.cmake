# Writes the text of IN into a C++ source OUT as frag::embedded::materials_toml().
file(READ ${IN} TEXT)
set(DELIM "FRAGEMBED")
file(WRITE ${OUT}.tmp "// Generated from ${IN}; do not edit.\n#include <string_view>\nnamespace frag::embedded {\nstd::string_view materials_toml() {\n  static const char text[] = R\"${DELIM}(${TEXT})${DELIM}\";\n  return {text, sizeof(text) - 1};\n}\n}  // namespace frag::embedded\n")
execute_process(COMMAND ${CMAKE_COMMAND} -E copy_if_different ${OUT}.tmp ${OUT})
file(REMOVE ${OUT}.tmp)
