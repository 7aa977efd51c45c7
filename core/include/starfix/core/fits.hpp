#pragma once
// Small cfitsio helpers shared by the FITS adapters (the catalogue file and the frame file).
#include <fitsio.h>

#include <filesystem>
#include <string>
#include <utility>

namespace starfix::fits {

// Closes the file when it goes out of scope (errors while closing after another error are not interesting).
struct File {
  fitsfile* f = nullptr;
  File() = default;
  File(const File&) = delete;
  File& operator=(const File&) = delete;
  ~File() {
    int s = 0;
    if (f) fits_close_file(f, &s);
  }
};

// Throws Error("path: FITS what: cfitsio's message") when status is set.
template <class Error>
void check(int status, const std::string& path, const std::string& what) {
  if (status == 0) return;
  char text[FLEN_STATUS];
  fits_get_errstatus(status, text);
  throw Error(path + ": FITS " + what + ": " + text);
}

// A FITS file written as "path.tmp" and renamed over path by commit(), so that no reader sees half a file and a
// failed write leaves the old one. ff.f is the open file, ff.tmp its name (for error messages).
template <class Error>
struct TempFile : File {
  std::string path, tmp;
  explicit TempFile(std::string p) : path(std::move(p)), tmp(path + ".tmp") {
    std::filesystem::remove(tmp);
    int status = 0;
    fits_create_file(&f, tmp.c_str(), &status);
    check<Error>(status, tmp, "create");
  }
  void commit() {
    int status = 0;
    fits_close_file(f, &status);
    f = nullptr;
    check<Error>(status, tmp, "close");
    std::filesystem::rename(tmp, path);
  }
};

}  // namespace starfix::fits
