#pragma once
// What a file is, from its first bytes: for messages that refuse to overwrite a file that is not what was expected.
#include <string>

namespace starfix {

// "an empty file", "a FITS file", "a PNG image", "a TIFF image", "text beginning 'time_utc,qw,...'" (its first
// line, cut at 40 characters) or "binary data (N bytes)"; "unreadable" when it cannot be opened.
std::string file_kind(const std::string& path);

}  // namespace starfix
