#pragma once
// Images as cameras write them, into DN as CV_32F:
// - FITS of any BITPIX, BSCALE/BZERO applied (cfitsio gives the physical values: unsigned 16-bit, 32-bit counts and
//   float images keep their values, none clipped); starfix frames also give their pose header and TRUTH table.
// - PNG and TIFF of 8 or 16 bits (12-bit data in 16-bit containers keep their codes); colour is reduced to
//   luminance Y = 0.299 R + 0.587 G + 0.114 B, and the note says so.
// The epoch comes from the file where it has one: a starfix frame's DATE-AVG; FITS DATE-AVG, else DATE-OBS plus
// half of EXPTIME (DATE-OBS is the start of the exposure); TIFF/EXIF DateTimeOriginal, else DateTime (these carry no
// time zone: taken as UTC).
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "starfix/core/frame_file.hpp"
#include "starfix/core/time.hpp"

namespace starfix::starid {

struct LoadedImage {
  cv::Mat dn;
  std::optional<FrameHeader> header;  // starfix frames only
  std::vector<TruthStar> truth;
  std::optional<Epoch> epoch;  // the file's own date (mid-exposure), when it has one
  std::string epoch_source;    // which keyword or tag gave it
  std::string note;            // what was done to the data (colour reduced), empty when nothing
  int data_bits = 0;           // of the container: 8, 16 (PNG/TIFF), |BITPIX| (FITS)
};

// Throws std::runtime_error naming the file for a missing, unreadable or non-2-D image.
LoadedImage load_image(const std::string& path, bool with_truth = false);

// Hot pixels of a raw Bayer mosaic (CV_32F), replaced by the median of their 8 same-colour neighbours (2 px away):
// a pixel above that median by threshold_sigma times the image's robust spread of such excesses, whose 8 adjacent
// pixels (other colours) all stay below a tenth of its excess (a star lights them too). Returns how many.
int clean_bayer_hot_pixels(cv::Mat& mosaic, double threshold_sigma = 8.0);

// A raw colour-filter-array image (a Bayer mosaic of any of the four layouts) as luminance (R + 2G + B) / 4 at every
// pixel, without a shift: hot pixels cleaned first (clean_bayer_hot_pixels: the filter would spread them into
// star-like blobs), then the symmetric 3 x 3 binomial filter, which weighs the colours so wherever it is centred. It
// widens the PSF by 0.5 px^2 in variance per axis (sigma^2 + 0.5). Borders are reflected.
cv::Mat luminance_from_bayer(const cv::Mat& mosaic);

// "YYYY:MM:DD HH:MM:SS" (TIFF/EXIF) as an epoch, taken as UTC; none for any other text.
std::optional<Epoch> parse_exif_datetime(const std::string& text);

}  // namespace starfix::starid
