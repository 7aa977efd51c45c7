// Images as cameras write them: FITS of any BITPIX with BSCALE/BZERO (values kept, none clipped), 8/16-bit PNG and
// TIFF, colour reduced to luminance (and said), and the epoch from the file's own date keywords or tags.
#include "starfix/starid/image_file.hpp"

#include <fitsio.h>
#include <gtest/gtest.h>
#include <tiffio.h>

#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

namespace starfix::starid {
namespace {

namespace fs = std::filesystem;

std::string temp(const std::string& name) {
  return (fs::temp_directory_path() / ("starfix_image_file_" + name)).string();
}

// A 4 x 3 FITS image of the given type with the values v (row-major, row 0 first) and optional keywords.
void write_fits(const std::string& path, int bitpix, const std::vector<double>& v,
                const std::vector<std::pair<std::string, std::string>>& strings = {}, double exptime = -1.0) {
  fs::remove(path);
  fitsfile* f = nullptr;
  int status = 0;
  long naxes[2] = {4, 3};
  fits_create_file(&f, path.c_str(), &status);
  fits_create_img(f, bitpix, 2, naxes, &status);
  for (const auto& [k, value] : strings)
    fits_write_key(f, TSTRING, k.c_str(), const_cast<char*>(value.c_str()), "", &status);
  if (exptime >= 0) fits_write_key(f, TDOUBLE, "EXPTIME", &exptime, "", &status);
  std::vector<double> data(v);
  fits_write_img(f, TDOUBLE, 1, static_cast<LONGLONG>(data.size()), data.data(), &status);
  fits_close_file(f, &status);
  ASSERT_EQ(status, 0);
}

TEST(ImageFile, FitsFloatKeepsItsValuesAndTakesDateObsPlusHalfTheExposure) {
  const std::string path = temp("float.fits");
  const std::vector<double> v{-5.5, 0.0, 1.25, 70000.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0, 1e6};
  write_fits(path, FLOAT_IMG, v, {{"DATE-OBS", "2026-03-01T20:15:00"}}, 2.0);
  const LoadedImage img = load_image(path);
  ASSERT_EQ(img.dn.cols, 4);
  ASSERT_EQ(img.dn.rows, 3);
  for (int k = 0; k < 12; ++k) EXPECT_EQ(img.dn.at<float>(k / 4, k % 4), static_cast<float>(v[k])) << k;
  ASSERT_TRUE(img.epoch.has_value());
  EXPECT_NEAR(img.epoch->seconds_since(Epoch::parse_utc("2026-03-01T20:15:00")), 1.0, 1e-6);
  EXPECT_EQ(img.epoch_source, "DATE-OBS + EXPTIME/2");
  EXPECT_FALSE(img.header.has_value());
  EXPECT_EQ(img.data_bits, 32);
  fs::remove(path);
}

TEST(ImageFile, FitsUnsignedAndLongIntegersAreNotClipped) {
  const std::string u16 = temp("u16.fits"), i32 = temp("i32.fits");
  std::vector<double> v(12, 0.0);
  v[0] = 65535.0;
  v[1] = 32768.0;
  v[11] = 1.0;
  write_fits(u16, USHORT_IMG, v, {{"DATE-AVG", "2026-03-01T20:15:00.5"}});  // BITPIX 16 with BZERO 32768
  const LoadedImage a = load_image(u16);
  EXPECT_EQ(a.dn.at<float>(0, 0), 65535.0f);
  EXPECT_EQ(a.dn.at<float>(0, 1), 32768.0f);
  EXPECT_EQ(a.dn.at<float>(2, 3), 1.0f);
  EXPECT_EQ(a.epoch_source, "DATE-AVG");
  v[0] = 250000.0;
  v[1] = -7.0;
  write_fits(i32, LONG_IMG, v);
  const LoadedImage b = load_image(i32);
  EXPECT_EQ(b.dn.at<float>(0, 0), 250000.0f);
  EXPECT_EQ(b.dn.at<float>(0, 1), -7.0f);
  EXPECT_FALSE(b.epoch.has_value());
  fs::remove(u16);
  fs::remove(i32);
}

TEST(ImageFile, ColourIsReducedToLuminanceAndSaid) {
  const std::string path = temp("rgb.png");
  cv::Mat bgr(5, 6, CV_8UC3, cv::Scalar(10, 50, 100));  // B, G, R
  ASSERT_TRUE(cv::imwrite(path, bgr));
  const LoadedImage img = load_image(path);
  EXPECT_EQ(img.dn.at<float>(2, 3), 60.0f);  // 0.299 * 100 + 0.587 * 50 + 0.114 * 10 = 60.39
  EXPECT_NE(img.note.find("luminance"), std::string::npos);
  EXPECT_EQ(img.data_bits, 8);
  fs::remove(path);
}

TEST(ImageFile, TwelveBitDataInSixteenBitPngKeepItsCodes) {
  const std::string path = temp("u12.png");
  cv::Mat m(4, 4, CV_16U, cv::Scalar(4095));
  m.at<std::uint16_t>(1, 2) = 17;
  ASSERT_TRUE(cv::imwrite(path, m));
  const LoadedImage img = load_image(path);
  EXPECT_EQ(img.dn.at<float>(0, 0), 4095.0f);
  EXPECT_EQ(img.dn.at<float>(1, 2), 17.0f);
  EXPECT_TRUE(img.note.empty());
  EXPECT_EQ(img.data_bits, 16);
  fs::remove(path);
}

TEST(ImageFile, TiffDateTimeGivesTheEpoch) {
  const std::string path = temp("dated.tif");
  TIFF* tif = TIFFOpen(path.c_str(), "w");
  ASSERT_NE(tif, nullptr);
  const std::uint32_t w = 8, h = 2;
  TIFFSetField(tif, TIFFTAG_IMAGEWIDTH, w);
  TIFFSetField(tif, TIFFTAG_IMAGELENGTH, h);
  TIFFSetField(tif, TIFFTAG_BITSPERSAMPLE, 16);
  TIFFSetField(tif, TIFFTAG_SAMPLESPERPIXEL, 1);
  TIFFSetField(tif, TIFFTAG_PHOTOMETRIC, PHOTOMETRIC_MINISBLACK);
  TIFFSetField(tif, TIFFTAG_PLANARCONFIG, PLANARCONFIG_CONTIG);
  TIFFSetField(tif, TIFFTAG_DATETIME, "2026:12:15 01:02:03");
  std::vector<std::uint16_t> row(w, 1234);
  for (std::uint32_t y = 0; y < h; ++y) TIFFWriteScanline(tif, row.data(), y, 0);
  TIFFClose(tif);
  const LoadedImage img = load_image(path);
  EXPECT_EQ(img.dn.at<float>(1, 7), 1234.0f);
  ASSERT_TRUE(img.epoch.has_value());
  EXPECT_NEAR(img.epoch->seconds_since(Epoch::parse_utc("2026-12-15T01:02:03")), 0.0, 1e-6);
  EXPECT_NE(img.epoch_source.find("DateTime"), std::string::npos);
  fs::remove(path);
}

TEST(ImageFile, BayerMosaicBecomesLuminanceWithoutAShift) {
  // A flat scene of colour (R, G, B) = (a, b, c) under each of the four mosaic layouts: (a + 2b + c) / 4 everywhere.
  const float a = 400.0f, b = 1000.0f, c = 250.0f;
  for (int layout = 0; layout < 4; ++layout) {
    cv::Mat m(32, 32, CV_32F);
    for (int y = 0; y < m.rows; ++y)
      for (int x = 0; x < m.cols; ++x) {
        const int px = (x + layout) & 1, py = (y + layout / 2) & 1;
        m.at<float>(y, x) = px == py ? b : (py == 0 ? a : c);  // G on the diagonal, R and B off it
      }
    const cv::Mat y = luminance_from_bayer(m);
    double worst = 0.0;
    for (float v : std::vector<float>(y.begin<float>(), y.end<float>()))
      worst = std::max(worst, std::abs(v - (a + 2 * b + c) / 4.0));
    EXPECT_LT(worst, 1e-3) << "layout " << layout;
  }
  // A point at (10, 7) stays centred there: the filter is symmetric.
  cv::Mat p(21, 21, CV_32F, cv::Scalar(0.0f));
  p.at<float>(7, 10) = 16.0f;
  const cv::Moments mo = cv::moments(luminance_from_bayer(p));
  EXPECT_NEAR(mo.m10 / mo.m00, 10.0, 1e-9);
  EXPECT_NEAR(mo.m01 / mo.m00, 7.0, 1e-9);
  // Its variance grows by 0.5 px^2 per axis.
  EXPECT_NEAR(mo.mu20 / mo.m00, 0.5, 1e-9);
}

TEST(ImageFile, BayerHotPixelsAreCleanedAndStarsKept) {
  // An RGGB mosaic: sky 100 DN with 3 DN noise, 40 hot pixels (+600 DN, alone), 12 stars (Gaussian, sigma 1 px,
  // peak 2000 DN, seen through the filters at R 0.6, G 1, B 0.4).
  std::mt19937 rng(3);
  std::normal_distribution<float> noise(0.0f, 3.0f);
  cv::Mat m(128, 128, CV_32F);
  for (int y = 0; y < m.rows; ++y)
    for (int x = 0; x < m.cols; ++x) m.at<float>(y, x) = 100.0f + noise(rng);
  auto colour = [](int x, int y) { return (x & 1) != (y & 1) ? 1.0f : ((y & 1) == 0 ? 0.6f : 0.4f); };
  std::vector<cv::Point2f> stars;
  for (int k = 0; k < 12; ++k) stars.emplace_back(12.3f + 30.0f * (k % 4), 14.7f + 35.0f * (k / 4));
  for (const auto& c : stars)
    for (int y = 0; y < m.rows; ++y)
      for (int x = 0; x < m.cols; ++x) {
        const float d2 = (x - c.x) * (x - c.x) + (y - c.y) * (y - c.y);
        if (d2 < 36.0f) m.at<float>(y, x) += 2000.0f * std::exp(-0.5f * d2) * colour(x, y);
      }
  std::vector<cv::Point> hot;
  for (int k = 0; k < 40; ++k) hot.emplace_back(4 + (k * 37) % 120, 27 + (k * 13) % 10 + 40 * (k % 2));
  const cv::Mat before = m.clone();
  for (const auto& p : hot) m.at<float>(p) += 600.0f;
  cv::Mat cleaned = m.clone();
  const int n = clean_bayer_hot_pixels(cleaned);
  for (const auto& p : hot) EXPECT_NEAR(cleaned.at<float>(p), 100.0f, 15.0f) << p;
  // Every star pixel is as it was (none of them is taken for a hot pixel).
  for (const auto& c : stars)
    for (int dy = -2; dy <= 2; ++dy)
      for (int dx = -2; dx <= 2; ++dx) {
        const cv::Point p(static_cast<int>(std::lround(c.x)) + dx, static_cast<int>(std::lround(c.y)) + dy);
        EXPECT_EQ(cleaned.at<float>(p), m.at<float>(p)) << p;
      }
  EXPECT_GE(n, 40);
  EXPECT_LE(n, 42);  // at 8 sigma, sky noise alone cleans nothing in 16k pixels
}

TEST(ImageFile, ExifDateTimeText) {
  ASSERT_TRUE(parse_exif_datetime("2024:06:30 23:59:58").has_value());
  EXPECT_NEAR(parse_exif_datetime("2024:06:30 23:59:58")->seconds_since(Epoch::parse_utc("2024-06-30T23:59:58")), 0.0,
              1e-6);
  EXPECT_FALSE(parse_exif_datetime("    :  :     :  :  ").has_value());  // "unknown" as cameras write it
  EXPECT_FALSE(parse_exif_datetime("2024-06-30T23:59:58").has_value());
}

TEST(ImageFile, ErrorsNameTheFile) {
  const std::string path = temp("garbage.fits");
  std::ofstream(path) << "not a FITS file";
  try {
    load_image(path);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
  fs::remove(path);
  EXPECT_THROW(load_image(temp("missing.png")), std::runtime_error);
}

}  // namespace
}  // namespace starfix::starid
