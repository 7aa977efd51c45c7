#pragma once
// The fuzz targets' one helper: the readers take paths, so each input is written to a file of this process's own
// (with the extension the reader dispatches on) and read back from there.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

namespace starfix::fuzz {

inline std::string input_file(const std::uint8_t* data, std::size_t size, const std::string& extension) {
  const std::string path =
      (std::filesystem::temp_directory_path() / ("starfix_fuzz_" + std::to_string(getpid()) + extension)).string();
  std::ofstream(path, std::ios::binary | std::ios::trunc)
      .write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  return path;
}

}  // namespace starfix::fuzz
