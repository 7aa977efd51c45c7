#pragma once
// The star catalogue: one row per star with a stable identifier (never an array index: indexes change when the
// catalogue is filtered), ICRS position at a reference epoch, proper motion, parallax and photometry.
#include <cstdint>
#include <string>
#include <vector>

namespace starfix::catalog {

struct CatalogStar {
  std::int64_t id = 0;              // stable catalogue identifier (see docs/catalog.md for its origin per source)
  double ra_deg = 0.0;              // ICRS right ascension at epoch_jyear
  double dec_deg = 0.0;             // ICRS declination at epoch_jyear
  double epoch_jyear = 2000.0;      // reference epoch of the position (Julian year, TT)
  double pmra_cosdec_mas_yr = 0.0;  // proper motion in RA, times cos(Dec)
  double pmdec_mas_yr = 0.0;
  double parallax_mas = 0.0;
  double vmag = 0.0;  // Johnson V (astronomical: larger is fainter)
  double bv = 0.0;    // B-V colour index
};

struct Catalog {
  std::string source;           // e.g. "kstars-data stars.dat (Hipparcos/Tycho)"
  double epoch_jyear = 2000.0;  // reference epoch of the positions
  double mag_limit = 99.0;      // V limit applied when the catalogue was built
  std::vector<CatalogStar> stars;
};

// Stars with vmag <= mag_max, in the input order, ids unchanged.
Catalog filter_by_magnitude(const Catalog& in, double mag_max);

}  // namespace starfix::catalog
