# cmake -DINPUT=file -DOUTPUT=file.cpp -DFUNCTION=name -P EmbedText.cmake
# Writes a C++ source defining `const std::string& tactex::FUNCTION()` that returns INPUT's text.
file(READ ${INPUT} text)
set(delimiter "tactex_embed")
string(FIND "${text}" ")${delimiter}\"" clash)
if(NOT clash EQUAL -1)
  message(FATAL_ERROR "${INPUT} contains the raw-string delimiter")
endif()
file(WRITE ${OUTPUT}.tmp "// Generated from ${INPUT} by cmake/EmbedText.cmake; do not edit.\n"
  "#include <string>\nnamespace tactex {\nconst std::string& ${FUNCTION}() {\n"
  "  static const std::string text = R\"${delimiter}(${text})${delimiter}\";\n  return text;\n}\n}  // namespace tactex\n")
file(RENAME ${OUTPUT}.tmp ${OUTPUT})
