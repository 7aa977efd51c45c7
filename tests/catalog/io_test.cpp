#include "starfix/catalog/io.hpp"

#include <fitsio.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>

namespace starfix::catalog {
namespace {

namespace fs = std::filesystem;

std::string temp_path(const std::string& name) {
  return (fs::temp_directory_path() / ("starfix_io_test_" + name)).string();
}

std::string error_of(auto&& fn) {
  try {
    fn();
  } catch (const CatalogError& e) {
    return e.what();
  }
  return "";
}

const CatalogStar* nearest(const Catalog& c, double ra_deg, double dec_deg, double max_vmag) {
  const CatalogStar* best = nullptr;
  double best_d = 1e9;
  for (const auto& s : c.stars) {
    if (s.vmag > max_vmag) continue;
    const double d = std::hypot((s.ra_deg - ra_deg) * std::cos(dec_deg * M_PI / 180), s.dec_deg - dec_deg);
    if (d < best_d) best_d = d, best = &s;
  }
  return best;
}

class KStarsCatalog : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    ASSERT_TRUE(fs::exists(STARFIX_KSTARS_DAT)) << STARFIX_KSTARS_DAT << " missing: run `make catalog` first";
    cat_ = new Catalog(read_kstars_dat(STARFIX_KSTARS_DAT));
  }
  static void TearDownTestSuite() { delete cat_; }
  static Catalog* cat_;
};
Catalog* KStarsCatalog::cat_ = nullptr;

TEST_F(KStarsCatalog, HasTheWholeHipparcosTychoList) {
  EXPECT_EQ(cat_->stars.size(), 125982u);
  EXPECT_DOUBLE_EQ(cat_->epoch_jyear, 2000.0);
  // Ids are data-line numbers: unique and increasing.
  for (std::size_t k = 1; k < cat_->stars.size(); ++k) ASSERT_EQ(cat_->stars[k].id, cat_->stars[k - 1].id + 1);
}

TEST_F(KStarsCatalog, KnownStarsAtTheirPublishedIcrsPositions) {
  // Positions: SIMBAD ICRS at J2000; proper motions and parallaxes: Hipparcos 1997 (ESA SP-1200), which KStars
  // carries. KStars rounds to 0.01 s in RA and 0.1" in Dec.
  struct Known {
    const char* name;
    double ra_deg, dec_deg, vmag, pmra, pmdec, plx;
  };
  const Known known[] = {
      {"Sirius", 101.28715533, -16.71611586, -1.44, -546.01, -1223.08, 379.21},
      {"Vega", 279.23473479, 38.78368896, 0.03, 201.02, 287.46, 128.93},
      {"Polaris", 37.95456067, 89.26410897, 1.97, 44.22, -11.74, 7.56},
      {"Betelgeuse", 88.79293899, 7.40706400, 0.45, 27.33, 10.86, 7.63},
  };
  for (const auto& k : known) {
    const CatalogStar* s = nearest(*cat_, k.ra_deg, k.dec_deg, 3.0);
    ASSERT_NE(s, nullptr);
    const double cosd = std::cos(k.dec_deg * M_PI / 180.0);
    EXPECT_NEAR((s->ra_deg - k.ra_deg) * cosd * 3600.0, 0.0, 0.2) << k.name;
    EXPECT_NEAR((s->dec_deg - k.dec_deg) * 3600.0, 0.0, 0.2) << k.name;
    EXPECT_NEAR(s->vmag, k.vmag, 0.1) << k.name;
    EXPECT_NEAR(s->pmra_cosdec_mas_yr, k.pmra, 0.6) << k.name;
    EXPECT_NEAR(s->pmdec_mas_yr, k.pmdec, 0.6) << k.name;
    EXPECT_NEAR(s->parallax_mas, k.plx, 0.1) << k.name;
  }
}

TEST(KStarsReader, MalformedLineNamesFileAndLine) {
  const std::string path = temp_path("bad_stars.dat");
  std::ofstream(path) << "# comment\n"
                      << "064508.92 -164258.0 -000546.0-001223.100379.2 -1.4400.01A0 1            , alp CMa, Sirius\n"
                      << "06450x.92 -164258.0 -000546.0-001223.100379.2 -1.4400.01A0 1\n";
  const std::string msg = error_of([&] { read_kstars_dat(path); });
  EXPECT_NE(msg.find(path + ":3"), std::string::npos) << msg;
  EXPECT_NE(error_of([] { read_kstars_dat("/nonexistent/stars.dat"); }).find("cannot open"), std::string::npos);
}

Catalog small_catalog() {
  Catalog c;
  c.source = "test";
  c.epoch_jyear = 2000.0;
  c.mag_limit = 8.0;
  c.stars = {{7, 10.5, -20.25, 2000.0, 1.5, -2.5, 3.25, 5.5, 0.6},
             {42, 359.999, 89.9, 1991.25, -100.0, 50.0, 0.0, 7.75, -0.1},
             {9000000001, 0.0, -90.0, 2000.0, 0.0, 0.0, 100.0, -1.0, 1.5}};
  return c;
}

TEST(CatalogFits, RoundTripKeepsEveryField) {
  const std::string path = temp_path("roundtrip.fits");
  const Catalog c = small_catalog();
  write_catalog_fits(c, path);
  EXPECT_FALSE(fs::exists(path + ".tmp"));
  const Catalog r = read_catalog_fits(path);
  EXPECT_EQ(r.source, "test");
  EXPECT_DOUBLE_EQ(r.mag_limit, 8.0);
  ASSERT_EQ(r.stars.size(), c.stars.size());
  for (std::size_t k = 0; k < c.stars.size(); ++k) {
    EXPECT_EQ(r.stars[k].id, c.stars[k].id);
    EXPECT_DOUBLE_EQ(r.stars[k].ra_deg, c.stars[k].ra_deg);
    EXPECT_DOUBLE_EQ(r.stars[k].dec_deg, c.stars[k].dec_deg);
    EXPECT_DOUBLE_EQ(r.stars[k].epoch_jyear, c.stars[k].epoch_jyear);
    EXPECT_DOUBLE_EQ(r.stars[k].pmra_cosdec_mas_yr, c.stars[k].pmra_cosdec_mas_yr);
    EXPECT_DOUBLE_EQ(r.stars[k].pmdec_mas_yr, c.stars[k].pmdec_mas_yr);
    EXPECT_DOUBLE_EQ(r.stars[k].parallax_mas, c.stars[k].parallax_mas);
    EXPECT_FLOAT_EQ(static_cast<float>(r.stars[k].vmag), static_cast<float>(c.stars[k].vmag));
    EXPECT_FLOAT_EQ(static_cast<float>(r.stars[k].bv), static_cast<float>(c.stars[k].bv));
  }
}

// Edits a written catalogue with cfitsio to make it bad in one way.
void edit_fits(const std::string& path, auto&& edit) {
  fitsfile* f = nullptr;
  int status = 0;
  fits_open_file(&f, path.c_str(), READWRITE, &status);
  fits_movnam_hdu(f, BINARY_TBL, const_cast<char*>("CATALOG"), 0, &status);
  edit(f, status);
  fits_close_file(f, &status);
  ASSERT_EQ(status, 0);
}

TEST(CatalogFits, MissingColumnIsNamed) {
  const std::string path = temp_path("nocol.fits");
  write_catalog_fits(small_catalog(), path);
  edit_fits(path, [](fitsfile* f, int& status) { fits_delete_col(f, 6, &status); });  // PMDEC
  const std::string msg = error_of([&] { read_catalog_fits(path); });
  EXPECT_NE(msg.find(path), std::string::npos) << msg;
  EXPECT_NE(msg.find("missing column 'PMDEC'"), std::string::npos) << msg;
}

TEST(CatalogFits, NanPositionNamesRow) {
  const std::string path = temp_path("nan.fits");
  write_catalog_fits(small_catalog(), path);
  edit_fits(path, [](fitsfile* f, int& status) {
    double nan = std::numeric_limits<double>::quiet_NaN();
    fits_write_col(f, TDOUBLE, 3, 2, 1, 1, &nan, &status);  // DEC of row 2
  });
  const std::string msg = error_of([&] { read_catalog_fits(path); });
  EXPECT_NE(msg.find("row 2 (id 42)"), std::string::npos) << msg;
}

TEST(CatalogFits, UnknownVersionIsRejected) {
  const std::string path = temp_path("version.fits");
  write_catalog_fits(small_catalog(), path);
  edit_fits(path, [](fitsfile* f, int& status) {
    int v = 99;
    fits_update_key(f, TINT, "SFXFMT", &v, nullptr, &status);
  });
  const std::string msg = error_of([&] { read_catalog_fits(path); });
  EXPECT_NE(msg.find("unknown catalogue format version 99"), std::string::npos) << msg;
}

TEST(CatalogFits, NotAFitsFileOrMissing) {
  const std::string path = temp_path("junk.fits");
  std::ofstream(path) << "this is not FITS\n";
  EXPECT_NE(error_of([&] { read_catalog_fits(path); }).find(path), std::string::npos);
  EXPECT_NE(error_of([] { read_catalog_fits("/nonexistent/c.fits"); }).find("no such catalogue file"),
            std::string::npos);
}

TEST(CatalogCsv, ReadsDocumentedColumnsAndRejectsBadRows) {
  const std::string path = temp_path("cat.csv");
  std::ofstream(path) << "id,ra_deg,dec_deg,vmag,pmra_cosdec_mas_yr,extra\n"
                      << "1,10.0,20.0,5.5,12.5,x\n"
                      << "2,11.0,-21.0,6.5,,y\n";
  const Catalog c = read_catalog_csv(path);
  ASSERT_EQ(c.stars.size(), 2u);
  EXPECT_DOUBLE_EQ(c.stars[0].pmra_cosdec_mas_yr, 12.5);
  EXPECT_DOUBLE_EQ(c.stars[1].pmra_cosdec_mas_yr, 0.0);
  EXPECT_DOUBLE_EQ(c.stars[1].epoch_jyear, 2000.0);

  const std::string bad = temp_path("bad.csv");
  std::ofstream(bad) << "id,ra_deg,dec_deg,vmag\n1,10,20,5\n2,abc,20,5\n";
  const std::string msg = error_of([&] { read_catalog_csv(bad); });
  EXPECT_NE(msg.find(bad + ":3"), std::string::npos) << msg;
  EXPECT_NE(msg.find("ra_deg"), std::string::npos) << msg;

  const std::string nocol = temp_path("nocol.csv");
  std::ofstream(nocol) << "id,ra_deg,vmag\n1,10,5\n";
  EXPECT_NE(error_of([&] { read_catalog_csv(nocol); }).find("missing required column 'dec_deg'"), std::string::npos);
}

TEST(Catalog, FilterKeepsIds) {
  const Catalog f = filter_by_magnitude(small_catalog(), 6.0);
  ASSERT_EQ(f.stars.size(), 2u);
  EXPECT_EQ(f.stars[0].id, 7);
  EXPECT_EQ(f.stars[1].id, 9000000001);
  EXPECT_DOUBLE_EQ(f.mag_limit, 6.0);
}

}  // namespace
}  // namespace starfix::catalog
