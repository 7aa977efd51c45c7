#include "starfix/core/text_file.hpp"

#include <filesystem>
#include <fstream>
#include <stdexcept>

namespace starfix {

void write_text_atomic(const std::string& path, const std::string& text) {
  const std::filesystem::path p(path);
  if (p.has_parent_path()) std::filesystem::create_directories(p.parent_path());
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary);
    out << text;
    out.close();  // a full disk shows at close for small files
    if (!out) {
      std::error_code ec;
      std::filesystem::remove(tmp, ec);
      throw std::runtime_error(path + ": cannot write");
    }
  }
  std::filesystem::rename(tmp, path);
}

}  // namespace starfix
