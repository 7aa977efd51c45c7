#include "starfix/core/text_file.hpp"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <stdexcept>

namespace starfix {

AtomicFile::AtomicFile(std::string path) : path_(std::move(path)), tmp_(path_ + ".tmp") {
  const std::filesystem::path p(path_);
  if (p.has_parent_path()) std::filesystem::create_directories(p.parent_path());
  out_.open(tmp_, std::ios::binary | std::ios::trunc);
  if (!out_) fail("cannot create");
}

AtomicFile::~AtomicFile() {
  if (committed_) return;
  out_.close();
  std::error_code ec;
  std::filesystem::remove(tmp_, ec);
}

void AtomicFile::fail(const char* what) {
  const int err = errno;
  out_.close();
  std::error_code ec;
  std::filesystem::remove(tmp_, ec);
  committed_ = true;  // nothing left to remove
  throw std::runtime_error(path_ + ": " + what + (err ? std::string(" (") + std::strerror(err) + ")" : ""));
}

void AtomicFile::commit() {
  if (committed_) return;
  errno = 0;
  out_.flush();
  if (!out_) fail("cannot write");
  out_.close();
  if (!out_) fail("cannot write");
  std::error_code ec;
  std::filesystem::rename(tmp_, path_, ec);
  if (ec) {
    std::filesystem::remove(tmp_, ec);
    committed_ = true;
    throw std::runtime_error(path_ + ": cannot rename " + tmp_ + " over it (" + ec.message() + ")");
  }
  committed_ = true;
}

void write_text_atomic(const std::string& path, const std::string& text) {
  AtomicFile file(path);
  file.stream() << text;
  file.commit();
}

}  // namespace starfix
