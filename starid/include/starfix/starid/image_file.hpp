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

// A raw colour-filter-array image (a Bayer mosaic of any of the four layouts) as luminance (R + 2G + B) / 4 at every
// pixel, without a shift: the symmetric 3 x 3 binomial filter weighs the colours so wherever it is centred. It widens
// the PSF by 0.5 px^2 in variance per axis (sigma^2 + 0.5). Borders are reflected.
cv::Mat luminance_from_bayer(const cv::Mat& mosaic);

// "YYYY:MM:DD HH:MM:SS" (TIFF/EXIF) as an epoch, taken as UTC; none for any other text.
std::optional<Epoch> parse_exif_datetime(const std::string& text);

}  // namespace starfix::starid
