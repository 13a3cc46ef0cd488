// Numbers from text, strictly: the whole text is the number (no blanks, no trailing characters),
// finite and representable. One parser for the command line, the fault SPECs and the file readers.
#pragma once

#include <string>

namespace hlad::sim {

bool parse_double(const std::string& text, double* out);
// Decimal, within [-1e9, 1e9].
bool parse_int(const std::string& text, int* out);

}  // namespace hlad::sim
