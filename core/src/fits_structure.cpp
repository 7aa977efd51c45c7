// The FITS structure checked before cfitsio parses a file: cfitsio 4.2.0 aborts (buffer overflows caught by
// _FORTIFY_SOURCE in ffgtbp, ffc2i) or allocates from garbage (a corrupt NAXISn) on headers that break the standard's
// card layout, all found by `make fuzz` (tests/fuzz/regressions/). The standard (FITS 4.0, section 4) is simple
// enough to check in one pass: 80-byte cards of printable ASCII, a keyword of A-Z 0-9 - _ left-justified, an END
// card, and a data unit of |BITPIX|/8 * GCOUNT * (PCOUNT + NAXIS1 * ... * NAXISn) bytes, padded to 2880.
#include <charconv>
#include <cstdlib>
#include <fstream>
#include <string>
#include <string_view>
#include <vector>

#include "starfix/core/fits.hpp"

namespace starfix::fits {

namespace {

constexpr std::size_t kBlock = 2880, kCard = 80;

bool keyword_ok(std::string_view k) {
  bool ended = false;
  for (const char c : k) {
    if (c == ' ') {
      ended = true;
    } else if (ended || !((c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '-' || c == '_')) {
      return false;
    }
  }
  return true;
}

// The integer value of a "KEY     = value / comment" card, if it has one.
bool integer_value(std::string_view card, long long& out) {
  if (card.size() < 10 || card.substr(8, 2) != "= ") return false;
  std::string_view v = card.substr(10);
  if (const auto slash = v.find('/'); slash != std::string_view::npos) v = v.substr(0, slash);
  while (!v.empty() && v.front() == ' ') v.remove_prefix(1);
  while (!v.empty() && v.back() == ' ') v.remove_suffix(1);
  const auto [end, ec] = std::from_chars(v.data(), v.data() + v.size(), out);
  return !v.empty() && ec == std::errc() && end == v.data() + v.size();
}

}  // namespace

std::string structure_problem(const std::string& path) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) return "cannot be opened";
  const auto size = static_cast<long long>(in.tellg());
  if (size == 0) return "an empty file, not FITS";
  char simple[9] = {};
  in.seekg(0);
  in.read(simple, sizeof simple);
  if (std::string_view(simple, static_cast<std::size_t>(in.gcount())) != "SIMPLE  =")
    return "not a FITS file (it does not begin with SIMPLE  =)";
  long long at = 0;
  std::string block(kBlock, '\0');
  for (int hdu = 1; at < size; ++hdu) {
    std::string name = hdu == 1 ? "primary HDU" : "HDU " + std::to_string(hdu);
    long long bitpix = 0, naxis = -1, pcount = 0, gcount = 1;
    std::vector<long long> axes;
    bool end = false;
    long long card_at = at;
    // Headers only are read (block by block); data units are skipped by their announced size.
    while (!end) {
      if (card_at + static_cast<long long>(kBlock) > size)
        return name + ": truncated: " + std::to_string(size) + " bytes, the header has no END card";
      in.seekg(card_at);
      in.read(block.data(), kBlock);
      for (std::size_t c = 0; c < kBlock && !end; c += kCard, card_at += kCard) {
        const std::string_view card(block.data() + c, kCard);
        const std::string at_byte = " at byte " + std::to_string(card_at);
        for (const char ch : card)
          if (ch < 0x20 || ch > 0x7e) return name + ": the header card" + at_byte + " holds a byte that is not text";
        if (!keyword_ok(card.substr(0, 8)))
          return name + ": the header card" + at_byte + " has no valid keyword ('" + std::string(card.substr(0, 8)) +
                 "')";
        if (card.substr(8, 2) == "= ") {
          // A string value must close its quote on its own card (cfitsio copies it into fixed buffers).
          const std::size_t q = card.find_first_not_of(' ', 10);
          if (q != std::string_view::npos && card[q] == '\'') {
            std::size_t k = q + 1;
            for (; k < kCard; ++k) {
              if (card[k] != '\'') continue;
              if (k + 1 < kCard && card[k + 1] == '\'') {
                ++k;  // '' is a quote inside the string
                continue;
              }
              break;
            }
            if (k >= kCard)
              return name + ": the string value of " + std::string(card.substr(0, 8)) + at_byte +
                     " has no closing quote";
            if (card.substr(0, 8) == "EXTNAME ") {
              std::string_view ext = card.substr(q + 1, k - q - 1);
              while (!ext.empty() && ext.back() == ' ') ext.remove_suffix(1);  // FITS pads strings to 8 characters
              name += " (" + std::string(ext) + ")";
            }
          }
        }
        const std::string_view key = card.substr(0, 8);
        long long v = 0;
        if (key == "END     ")
          end = true;
        else if (key == "BITPIX  " && integer_value(card, v))
          bitpix = v;
        else if (key == "NAXIS   " && integer_value(card, v))
          naxis = v;
        else if (key == "PCOUNT  " && integer_value(card, v))
          pcount = v;
        else if (key == "GCOUNT  " && integer_value(card, v))
          gcount = v;
        else if (key.substr(0, 5) == "NAXIS" && integer_value(card, v))
          axes.push_back(v);
      }
    }
    if (bitpix != 8 && bitpix != 16 && bitpix != 32 && bitpix != 64 && bitpix != -32 && bitpix != -64)
      return name + ": BITPIX is missing or not 8, 16, 32, 64, -32 or -64";
    if (naxis < 0 || naxis > 999 || static_cast<long long>(axes.size()) != naxis)
      return name + ": NAXIS is missing or does not match its NAXISn cards";
    const long long header_end = (card_at - at + kBlock - 1) / kBlock * kBlock + at;
    // The data unit's size, |BITPIX|/8 * GCOUNT * (PCOUNT + NAXIS1 * ... * NAXISn), without overflow (a corrupt
    // NAXISn can be anything).
    if (pcount < 0 || gcount < 0) return name + ": PCOUNT or GCOUNT is negative";
    long long elements = naxis == 0 ? 0 : 1;
    bool overflow = false;
    for (const long long n : axes) {
      if (n < 0) return name + ": a NAXISn is negative";
      overflow = overflow || __builtin_mul_overflow(elements, n, &elements);
    }
    long long data = 0;
    long long per_element = 0;
    overflow = overflow || __builtin_mul_overflow(gcount, std::abs(bitpix) / 8, &per_element) ||
               __builtin_add_overflow(elements, pcount, &data) || __builtin_mul_overflow(data, per_element, &data);
    if (overflow || header_end + data > size)
      return name + ": truncated: " + std::to_string(size) + " bytes of the " +
             (overflow ? std::string("more than 2^63") : std::to_string(header_end + data)) + " its headers announce";
    at = header_end + (data + kBlock - 1) / kBlock * kBlock;
  }
  return "";
}

}  // namespace starfix::fits
