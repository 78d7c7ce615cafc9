# Embeds a text file (a plot script) into a C++ source as a raw string literal, so that the
# executable can run it wherever the build tree or the binary is moved to.
# Inputs: IN (the text file), OUT (the .cpp to write), SYMBOL (the variable's name).
file(READ "${IN}" text)
string(FIND "${text}" ")FCTLAB_EMBED\"" clash)
if(NOT clash EQUAL -1)
  message(FATAL_ERROR "${IN} contains the raw-string delimiter )FCTLAB_EMBED\"")
endif()
file(WRITE "${OUT}" "// Generated from ${IN} by studies/cmake/embed_text.cmake; do not edit.
namespace fctlab::study {
extern const char* const ${SYMBOL};
const char* const ${SYMBOL} = R\"FCTLAB_EMBED(${text})FCTLAB_EMBED\";
}  // namespace fctlab::study
")
