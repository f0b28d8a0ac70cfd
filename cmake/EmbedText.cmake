# Generates a header that holds a text file as a C++ string constant:
#   cmake -DINPUT=in.py -DOUTPUT=out.hpp -DNAME=plot_experiment -P EmbedText.cmake
file(READ "${INPUT}" content)
string(FIND "${content}" ")dynkern_text\"" clash)
if(NOT clash EQUAL -1)
  message(FATAL_ERROR "${INPUT} contains the raw-string delimiter")
endif()
file(WRITE "${OUTPUT}.tmp"
  "// Generated from ${INPUT} by cmake/EmbedText.cmake; do not edit.\n#pragma once\n"
  "namespace dynkern::cli::embedded {\ninline constexpr const char* ${NAME} = R\"dynkern_text(${content})dynkern_text\";\n}\n")
file(RENAME "${OUTPUT}.tmp" "${OUTPUT}")
