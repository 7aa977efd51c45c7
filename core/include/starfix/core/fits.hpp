#pragma once
// Small cfitsio helpers shared by the FITS adapters (the catalogue file and the frame file).
#include <fitsio.h>

#include <string>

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

}  // namespace starfix::fits
