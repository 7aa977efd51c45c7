#include "starfix/core/file_kind.hpp"

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>

namespace starfix {

std::string file_kind(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return "unreadable";
  char head[256];
  in.read(head, sizeof head);
  const auto n = static_cast<std::size_t>(in.gcount());
  const auto starts = [&](const char* magic, std::size_t len) {
    return n >= len && std::memcmp(head, magic, len) == 0;
  };
  if (n == 0) return "an empty file";
  if (starts("SIMPLE  =", 9)) return "a FITS file";
  if (starts("\x89PNG\r\n\x1a\n", 8)) return "a PNG image";
  if (starts("II*\0", 4) || starts("MM\0*", 4)) return "a TIFF image";
  const bool text = std::all_of(head, head + n, [](char c) {
    const auto u = static_cast<unsigned char>(c);
    return u >= 0x20 || c == '\n' || c == '\r' || c == '\t';
  });
  if (text) {
    std::string line(head, std::find_if(head, head + n, [](char c) { return c == '\n' || c == '\r'; }));
    if (line.size() > 40) line = line.substr(0, 40) + "...";
    return "text beginning '" + line + "'";
  }
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  return "binary data (" + (ec ? std::string("unknown size") : std::to_string(size) + " bytes") + ")";
}

}  // namespace starfix
