#pragma once
// Catalogue readers and the project's FITS catalogue format. Every reader validates what it reads and throws
// CatalogError naming the file and the line or row at fault.
#include <stdexcept>
#include <string>

#include "starfix/catalog/catalog.hpp"

namespace starfix::catalog {

class CatalogError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// KStars stars.dat (Debian kstars-data): fixed-width text derived from Hipparcos/Tycho, J2000 positions.
// The id of a star is its data-line number in the file (1-based, comment lines not counted).
Catalog read_kstars_dat(const std::string& path);

// CSV with a header naming at least id,ra_deg,dec_deg,vmag; optional columns epoch_jyear (default 2000),
// pmra_cosdec_mas_yr, pmdec_mas_yr, parallax_mas, bv (default 0). Extra columns are ignored.
Catalog read_catalog_csv(const std::string& path);

// The project's catalogue file: FITS, binary table extension CATALOG (format version kFitsFormatVersion).
inline constexpr int kFitsFormatVersion = 1;
void write_catalog_fits(const Catalog& c, const std::string& path);  // atomic: temporary file, then rename
Catalog read_catalog_fits(const std::string& path);

}  // namespace starfix::catalog
