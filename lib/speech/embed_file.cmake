# cmake -DIN=file -DOUT=file.c -DNAME=symbol -P embed_file.cmake: IN's
# bytes as `const unsigned char NAME[]` and `const size_t NAME_size`.
file(READ "${IN}" hex HEX)
string(LENGTH "${hex}" n)
math(EXPR bytes "${n} / 2")
string(REGEX REPLACE "([0-9a-f][0-9a-f])" "0x\\1," body "${hex}")
string(REGEX REPLACE "((0x..,){16})" "\\1\n" body "${body}")
file(WRITE "${OUT}.tmp" "/* Generated from ${IN} by embed_file.cmake. */\n#include <stddef.h>\n"
     "__attribute__((visibility(\"hidden\"))) const unsigned char ${NAME}[] = {\n${body}\n};\n"
     "__attribute__((visibility(\"hidden\"))) const size_t ${NAME}_size = ${bytes};\n")
file(RENAME "${OUT}.tmp" "${OUT}")
