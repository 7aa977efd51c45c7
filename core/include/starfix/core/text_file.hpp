#pragma once
// Text outputs written whole or not at all.
#include <string>

namespace starfix {

// Writes text to path atomically (path.tmp, then rename), creating the parent folder. Throws std::runtime_error
// naming the path when the file cannot be written; the temporary file is removed then.
void write_text_atomic(const std::string& path, const std::string& text);

}  // namespace starfix
