# Build step: writes a C++ header holding cli/serve/page/index.html as one raw string
# literal, so the binary serves the page without any installed file.
# Usage: cmake -DINPUT=index.html -DOUTPUT=serve_page.h -P embed_page.cmake
file(READ "${INPUT}" page)
string(FIND "${page}" ")MSPAGE\"" bad)
if(NOT bad EQUAL -1)
  message(FATAL_ERROR "${INPUT} contains the raw-string delimiter )MSPAGE\"")
endif()
file(WRITE "${OUTPUT}.tmp"
  "// Generated from cli/serve/page/index.html by cli/serve/embed_page.cmake. Do not edit.\n"
  "#pragma once\n"
  "namespace microsculpt::serve {\n"
  "inline const char kServePage[] = R\"MSPAGE(${page})MSPAGE\";\n"
  "}  // namespace microsculpt::serve\n")
file(RENAME "${OUTPUT}.tmp" "${OUTPUT}")
