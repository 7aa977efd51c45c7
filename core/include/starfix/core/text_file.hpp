#pragma once
// Text outputs written whole or not at all.
#include <fstream>
#include <string>

namespace starfix {

// A file (text or binary) written as "path.tmp" and renamed over path by commit(): a reader never sees half a file, and
// a failed write (a full disk shows only at close for small files) leaves the old file and no temporary. Throws
// std::runtime_error naming the path when the file cannot be created or written.
class AtomicFile {
 public:
  explicit AtomicFile(std::string path);  // creates the parent folder
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  ~AtomicFile();  // not committed: the temporary is removed

  std::ostream& stream() { return out_; }
  void commit();

 private:
  void fail(const char* what);
  std::string path_, tmp_;
  std::ofstream out_;
  bool committed_ = false;
};

// Writes text to path atomically (an AtomicFile committed at once).
void write_text_atomic(const std::string& path, const std::string& text);

}  // namespace starfix
