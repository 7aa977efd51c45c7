#include "starfix/starid/image_file.hpp"

#include <tiffio.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "starfix/core/fits.hpp"

namespace starfix::starid {
namespace {

std::string lower_extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char ch) { return static_cast<char>(std::tolower(ch)); });
  return ext;
}

std::optional<std::string> fits_string_key(fitsfile* f, const char* name) {
  char value[FLEN_VALUE] = "";
  int status = 0;
  fits_read_key(f, TSTRING, name, value, nullptr, &status);
  if (status) return std::nullopt;
  return std::string(value);
}

std::optional<Epoch> parse_fits_date(const std::string& text) {
  try {
    return Epoch::parse_utc(text);
  } catch (const std::invalid_argument&) {
    return std::nullopt;  // a date without a time of day says too little for apparent places
  }
}

LoadedImage load_fits(const std::string& path, bool with_truth) {
  LoadedImage out;
  {
    if (const std::string bad = fits::structure_problem(path); !bad.empty())
      throw std::runtime_error(path + ": " + bad);
    fits::File ff;
    int status = 0;
    fits_open_diskfile(&ff.f, path.c_str(), READONLY, &status);
    fits::check<std::runtime_error>(status, path, "open (not a FITS file, or corrupt?)");
    int naxis = 0, bitpix = 0;
    long naxes[3] = {0, 0, 0};
    fits_get_img_param(ff.f, 3, &bitpix, &naxis, naxes, &status);
    fits::check<std::runtime_error>(status, path, "image dimensions");
    if (naxis != 2 || naxes[0] <= 0 || naxes[1] <= 0)
      throw std::runtime_error(path +
                               ": expected a 2-D image in the primary HDU, found NAXIS = " + std::to_string(naxis));
    out.data_bits = std::abs(bitpix);
    out.dn.create(static_cast<int>(naxes[1]), static_cast<int>(naxes[0]), CV_32F);
    float nulval = std::numeric_limits<float>::quiet_NaN();
    int anynul = 0;
    // TFLOAT: cfitsio applies BSCALE/BZERO and converts any BITPIX without clipping (float holds 24-bit counts
    // exactly).
    fits_read_img(ff.f, TFLOAT, 1, static_cast<LONGLONG>(out.dn.total()), &nulval, out.dn.ptr<float>(), &anynul,
                  &status);
    fits::check<std::runtime_error>(status, path, "pixels (truncated or corrupt file?)");
    if (const auto avg = fits_string_key(ff.f, "DATE-AVG"); avg && (out.epoch = parse_fits_date(*avg))) {
      out.epoch_source = "DATE-AVG";
    } else if (const auto obs = fits_string_key(ff.f, "DATE-OBS"); obs && (out.epoch = parse_fits_date(*obs))) {
      double exptime = 0.0;
      int s = 0;
      fits_read_key(ff.f, TDOUBLE, "EXPTIME", &exptime, nullptr, &s);
      if (s == 0 && exptime > 0.0) {
        out.epoch = out.epoch->plus_seconds(0.5 * exptime);
        out.epoch_source = "DATE-OBS + EXPTIME/2";
      } else {
        out.epoch_source = "DATE-OBS (start of exposure; no EXPTIME)";
      }
    }
    int s = 0;
    double qw = 0.0;
    fits_read_key(ff.f, TDOUBLE, "QW", &qw, nullptr, &s);
    if (s != 0) return out;  // not a starfix frame: no pose header
  }
  const FrameFile f = read_frame_fits(path, with_truth, /*with_pixels=*/false);
  out.header = f.header;
  out.truth = f.truth;
  if (out.header) {
    out.epoch = out.header->t_mid;
    out.epoch_source = "DATE-AVG";
  }
  return out;
}

// The TIFF's own date: EXIF DateTimeOriginal, else the baseline DateTime tag.
void tiff_date(const std::string& path, LoadedImage& out) {
  // libtiff reports unknown tags of camera files as warnings on stderr: not the user's concern here.
  TIFFSetWarningHandler(nullptr);
  TIFF* tif = TIFFOpen(path.c_str(), "r");
  if (!tif) return;
  char* text = nullptr;
  std::optional<Epoch> base;
  if (TIFFGetField(tif, TIFFTAG_DATETIME, &text) == 1 && text) base = parse_exif_datetime(text);
  toff_t exif = 0;
  if (TIFFGetField(tif, TIFFTAG_EXIFIFD, &exif) == 1 && TIFFReadEXIFDirectory(tif, exif) == 1) {
    text = nullptr;
    if (TIFFGetField(tif, EXIFTAG_DATETIMEORIGINAL, &text) == 1 && text) {
      if ((out.epoch = parse_exif_datetime(text))) out.epoch_source = "EXIF DateTimeOriginal (taken as UTC)";
    }
  }
  TIFFClose(tif);
  if (!out.epoch && base) {
    out.epoch = base;
    out.epoch_source = "TIFF DateTime (taken as UTC)";
  }
}

}  // namespace

std::optional<Epoch> parse_exif_datetime(const std::string& text) {
  int y = 0, mo = 0, d = 0, h = 0, mi = 0, s = 0, n = 0;
  if (std::sscanf(text.c_str(), "%4d:%2d:%2d %2d:%2d:%2d%n", &y, &mo, &d, &h, &mi, &s, &n) != 6 || y < 1900) return {};
  char iso[32];
  std::snprintf(iso, sizeof iso, "%04d-%02d-%02dT%02d:%02d:%02d", y, mo, d, h, mi, s);
  try {
    return Epoch::parse_utc(iso);
  } catch (const std::invalid_argument&) {
    return {};
  }
}

namespace {

// Images larger than this are refused before they are decoded (a header can announce any size; the decoder would
// allocate it): 100 megapixels, ten times a large star-tracker detector.
constexpr double kMaxPixels = 1e8;

// Only PNG and TIFF go to OpenCV, recognised by their signatures: imread tries every codec it has on any file (DICOM
// and JPEG 2000 among them, whose decoders abort on malformed input: found by `make fuzz`). The size comes from the
// PNG header or libtiff's directory, before anything is decoded.
void check_png_or_tiff(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  unsigned char head[24] = {};
  in.read(reinterpret_cast<char*>(head), sizeof head);
  const auto got = in.gcount();
  double width = 0, height = 0;
  if (got >= 24 && std::memcmp(head, "\x89PNG\r\n\x1a\n", 8) == 0 && std::memcmp(head + 12, "IHDR", 4) == 0) {
    auto be32 = [&](int at) {
      return static_cast<double>((std::uint32_t{head[at]} << 24) | (std::uint32_t{head[at + 1]} << 16) |
                                 (std::uint32_t{head[at + 2]} << 8) | std::uint32_t{head[at + 3]});
    };
    width = be32(16);
    height = be32(20);
  } else if (got >= 4 && (std::memcmp(head, "II*\0", 4) == 0 || std::memcmp(head, "MM\0*", 4) == 0)) {
    TIFFSetWarningHandler(nullptr);
    TIFFErrorHandler quiet = TIFFSetErrorHandler(nullptr);
    TIFF* tif = TIFFOpen(path.c_str(), "r");
    TIFFSetErrorHandler(quiet);
    if (!tif) throw std::runtime_error(path + ": not a readable TIFF file (libtiff cannot open its directory)");
    std::uint32_t w = 0, h = 0;
    TIFFGetField(tif, TIFFTAG_IMAGEWIDTH, &w);
    TIFFGetField(tif, TIFFTAG_IMAGELENGTH, &h);
    TIFFClose(tif);
    width = w;
    height = h;
  } else {
    throw std::runtime_error(path + ": not a PNG, TIFF or FITS image (its first bytes are those of none of them)");
  }
  if (width < 1 || height < 1) throw std::runtime_error(path + ": the image header gives no size");
  if (width * height > kMaxPixels)
    throw std::runtime_error(path + ": the image header announces " + std::to_string(static_cast<long long>(width)) +
                             " x " + std::to_string(static_cast<long long>(height)) +
                             " pixels, more than the 100 megapixels starfix reads");
}

}  // namespace

LoadedImage load_image(const std::string& path, bool with_truth) {
  if (!std::filesystem::exists(path)) throw std::runtime_error(path + ": no such image");
  const std::string ext = lower_extension(path);
  if (ext == ".fits" || ext == ".fit" || ext == ".fts") return load_fits(path, with_truth);
  LoadedImage out;
  check_png_or_tiff(path);
  const cv::Mat raw = cv::imread(path, cv::IMREAD_ANYDEPTH | cv::IMREAD_ANYCOLOR);
  if (raw.empty()) throw std::runtime_error(path + ": cannot read image (not a PNG/TIFF/FITS file, or corrupt)");
  out.data_bits = raw.depth() == CV_8U ? 8 : raw.depth() == CV_16U ? 16 : 32;
  cv::Mat grey = raw;
  if (raw.channels() == 3 || raw.channels() == 4) {
    cv::cvtColor(raw, grey, raw.channels() == 3 ? cv::COLOR_BGR2GRAY : cv::COLOR_BGRA2GRAY);
    out.note = "colour reduced to luminance Y = 0.299 R + 0.587 G + 0.114 B";
  }
  grey.convertTo(out.dn, CV_32F);
  if (ext == ".tif" || ext == ".tiff") tiff_date(path, out);
  return out;
}

int clean_bayer_hot_pixels(cv::Mat& m, double threshold_sigma) {
  if (m.type() != CV_32F || m.rows < 5 || m.cols < 5) return 0;
  // Excess over the median of the 8 same-colour neighbours (2 px away), and its robust spread (MAD).
  const int W = m.cols, H = m.rows;
  cv::Mat excess(H, W, CV_32F, cv::Scalar(0.0f)), level(H, W, CV_32F, cv::Scalar(0.0f));
  std::vector<float> sample;
  sample.reserve(static_cast<std::size_t>((W / 7 + 1) * (H / 7 + 1)));
  for (int y = 2; y < H - 2; ++y)
    for (int x = 2; x < W - 2; ++x) {
      float n[8] = {m.at<float>(y - 2, x - 2), m.at<float>(y - 2, x),    m.at<float>(y - 2, x + 2),
                    m.at<float>(y, x - 2),     m.at<float>(y, x + 2),    m.at<float>(y + 2, x - 2),
                    m.at<float>(y + 2, x),     m.at<float>(y + 2, x + 2)};
      std::nth_element(n, n + 4, n + 8);
      level.at<float>(y, x) = n[4];
      excess.at<float>(y, x) = m.at<float>(y, x) - n[4];
      if (x % 7 == 0 && y % 7 == 0) sample.push_back(std::abs(excess.at<float>(y, x)));
    }
  if (sample.empty()) return 0;
  std::nth_element(sample.begin(), sample.begin() + static_cast<long>(sample.size() / 2), sample.end());
  const double sigma = 1.4826 * sample[sample.size() / 2];
  if (!(sigma > 0.0)) return 0;
  int cleaned = 0;
  cv::Mat out = m.clone();
  for (int y = 2; y < H - 2; ++y)
    for (int x = 2; x < W - 2; ++x) {
      const float e = excess.at<float>(y, x);
      if (e < threshold_sigma * sigma) continue;
      // A star lights its adjacent pixels (other colours, 1 px away) too: at least a tenth of its peak's excess.
      float adjacent = -INFINITY;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx)
          if (dx || dy) adjacent = std::max(adjacent, excess.at<float>(y + dy, x + dx));
      if (adjacent >= 0.1f * e) continue;
      out.at<float>(y, x) = level.at<float>(y, x);
      ++cleaned;
    }
  m = out;
  return cleaned;
}

cv::Mat luminance_from_bayer(const cv::Mat& mosaic) {
  cv::Mat raw = mosaic.clone();
  clean_bayer_hot_pixels(raw);
  const cv::Mat k = (cv::Mat_<float>(3, 1) << 0.25f, 0.5f, 0.25f);
  cv::Mat out;
  cv::sepFilter2D(raw, out, CV_32F, k, k, cv::Point(-1, -1), 0.0, cv::BORDER_REFLECT_101);
  return out;
}

}  // namespace starfix::starid
