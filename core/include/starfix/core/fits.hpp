#pragma once
// Small cfitsio helpers shared by the FITS adapters (the catalogue file and the frame file).
#include <fitsio.h>

#include <charconv>
#include <filesystem>
#include <string>
#include <string_view>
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

// Empty when the file keeps the FITS structure (80-byte ASCII cards with valid keywords and closed strings, an END
// card, data units as long as their headers say, HDU after HDU to the end), else what breaks it, naming the HDU and
// byte. Readers call it before cfitsio parses a file: cfitsio 4.2.0 aborts or allocates from garbage on such
// headers (core/src/fits_structure.cpp).
std::string structure_problem(const std::string& path);

// cfitsio's status in the user's terms, its own text kept as detail: "the file ends early (cfitsio: tried to move
// past end of file)".
inline std::string describe(int status) {
  char text[FLEN_STATUS];
  fits_get_errstatus(status, text);
  const std::string detail = std::string(" (cfitsio ") + std::to_string(status) + ": " + text + ")";
  switch (status) {
    case END_OF_FILE:
    case READ_ERROR:
      return "the file ends early" + detail;
    case UNKNOWN_REC:
    case NO_SIMPLE:
    case BAD_SIMPLE:
      return "not a FITS file" + detail;
    case NUM_OVERFLOW:
      return "values outside the range of the type they are read as" + detail;
    case KEY_NO_EXIST:
      return "a keyword is missing" + detail;
    case BAD_C2D:
    case BAD_C2I:
    case VALUE_UNDEFINED:
      return "a keyword's value is not a number" + detail;
    default:
      return std::string(text) + " (cfitsio " + std::to_string(status) + ")";
  }
}

// An integer keyword, its card's text parsed here: cfitsio 4.2.0's own integer conversions (ffc2i, ffc2uj) overflow a
// buffer and abort on a malformed value such as "(  2000006" (found by `make fuzz`, tests/fuzz/regressions/frame/).
// Sets status as cfitsio would: KEY_NO_EXIST when absent, BAD_C2I when the text is not an integer of type T.
template <class T>
void read_int_key(fitsfile* f, const char* name, T& out, int& status) {
  if (status) return;
  char value[FLEN_VALUE] = "";
  fits_read_keyword(f, name, value, nullptr, &status);
  if (status) return;
  std::string_view v(value);
  while (!v.empty() && v.front() == ' ') v.remove_prefix(1);
  while (!v.empty() && v.back() == ' ') v.remove_suffix(1);
  if (!v.empty() && v.front() == '+') v.remove_prefix(1);
  T parsed{};
  const auto [end, ec] = std::from_chars(v.data(), v.data() + v.size(), parsed);
  if (v.empty() || ec != std::errc() || end != v.data() + v.size()) {
    status = BAD_C2I;
    return;
  }
  out = parsed;
}

// Throws Error("path: FITS what: <describe(status)>") when status is set.
template <class Error>
void check(int status, const std::string& path, const std::string& what) {
  if (status == 0) return;
  throw Error(path + ": FITS " + what + ": " + describe(status));
}

// Empty when the file holds all of the current HDU's data, else "truncated: N bytes of the M its headers announce"
// (cfitsio itself only says that it tried to read past the end, and only when it does).
inline std::string truncation(fitsfile* f, const std::string& path) {
  LONGLONG head = 0, data = 0, end = 0;
  int status = 0;
  fits_get_hduaddrll(f, &head, &data, &end, &status);
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  if (status || ec || static_cast<LONGLONG>(size) >= end) return "";
  return "truncated: " + std::to_string(size) + " bytes of the " + std::to_string(end) + " its headers announce";
}

// A FITS file written as "path.tmp" and renamed over path by commit(), so that no reader sees half a file and a
// failed write leaves the old one and no temporary. ff.f is the open file, ff.tmp its name (for error messages).
template <class Error>
struct TempFile : File {
  std::string path, tmp;
  bool committed = false;
  explicit TempFile(std::string p) : path(std::move(p)), tmp(path + ".tmp") {
    std::filesystem::remove(tmp);
    int status = 0;
    fits_create_file(&f, tmp.c_str(), &status);
    check<Error>(status, tmp, "create");
  }
  TempFile(const TempFile&) = delete;
  TempFile& operator=(const TempFile&) = delete;
  ~TempFile() {
    if (committed) return;
    int s = 0;
    if (f) fits_close_file(f, &s);
    f = nullptr;
    std::error_code ec;
    std::filesystem::remove(tmp, ec);
  }
  void commit() {
    int status = 0;
    fits_close_file(f, &status);
    f = nullptr;
    if (status) {
      std::error_code ec;
      std::filesystem::remove(tmp, ec);
    }
    check<Error>(status, tmp, "close");
    std::filesystem::rename(tmp, path);
    committed = true;
  }
};

// Writes DATASUM and CHECKSUM (the FITS checksum convention) into the current HDU, after its data. Unlike
// fits_write_chksum, the comments carry no time stamp, so that the same frame is the same file byte for byte.
inline void write_checksums(fitsfile* f, int& status) {
  if (status) return;
  unsigned long datasum = 0, hdusum = 0;
  fits_set_hdustruc(f, &status);  // the table's rows and size settled before they are summed (as ffpcks does)
  fits_update_key(f, TSTRING, "CHECKSUM", const_cast<char*>("0000000000000000"), "HDU checksum", &status);
  fits_get_chksum(f, &datasum, &hdusum, &status);  // the data's sum does not depend on the header
  const std::string data_text = std::to_string(datasum);
  fits_update_key(f, TSTRING, "DATASUM", const_cast<char*>(data_text.c_str()), "data unit checksum", &status);
  fits_get_chksum(f, &datasum, &hdusum, &status);  // the HDU's sum with CHECKSUM still zeros
  char encoded[FLEN_VALUE] = "";
  fits_encode_chksum(hdusum, TRUE, encoded);  // complemented: the HDU then sums to -0
  fits_update_key(f, TSTRING, "CHECKSUM", encoded, "HDU checksum", &status);
}

// Whether the current HDU's CHECKSUM and DATASUM hold: empty, or what fails ("no checksum", "header or data
// changed").
inline std::string checksum_problem(fitsfile* f) {
  int data_ok = 0, hdu_ok = 0, status = 0;
  fits_verify_chksum(f, &data_ok, &hdu_ok, &status);
  if (status) return describe(status);
  if (hdu_ok == 0 || data_ok == 0) return "no checksum";
  if (data_ok < 0) return "the data differ from its DATASUM";
  if (hdu_ok < 0) return "the header or data differ from its CHECKSUM";
  return "";
}

}  // namespace starfix::fits
