#pragma once
// From an image to measured stars: background, detection, centroiding. Works on any image: a starfix FITS frame
// or a real 8/16-bit PNG/TIFF/FITS (values in DN).
#include <cstdint>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "starfix/core/frame_file.hpp"
#include "starfix/starid/background.hpp"
#include "starfix/starid/centroid.hpp"
#include "starfix/starid/detect.hpp"
#include "starfix/starid/image_file.hpp"

namespace starfix::starid {

enum StarFlag : std::uint32_t {
  kStarSaturated = kDetSaturated,
  kStarEdge = kDetEdge,
  kStarBlended = kDetBlended,
  kStarFitFailed = 1u << 3,  // the chosen centroider failed; the position is the 3x3 centre of gravity
};

struct MeasuredStar {
  double x = 0.0, y = 0.0;  // pixel convention
  double flux_dn = 0.0;
  Eigen::Matrix2d cov = Eigen::Matrix2d::Identity();
  double snr = 0.0;
  std::uint32_t flags = 0;
};

struct ExtractOptions {
  BackgroundOptions background;
  DetectionOptions detection;
  CentroidOptions centroid;
  std::string algorithm = "gauss";
  // Extended bright objects (the Earth's disk) are found first on a 4 x 4 binned copy and masked (dilated by
  // mask_dilation_px): the background meshes along the edge then hold the sky alone, and detections are rejected
  // only within masked_band_px of the mask (instead of detection.extended_band_px around an unmasked edge).
  bool mask_extended = true;
  int mask_dilation_px = 3;
  int masked_band_px = 14;
};

struct ExtractResult {
  std::vector<MeasuredStar> stars;  // brightest first
  DetectionStats detection;
  BackgroundMap background;
};

// Background, cosmetic cleaning, detection and centroiding, with buffers kept between frames.
class StarExtractor {
 public:
  explicit StarExtractor(ExtractOptions o);
  ExtractResult extract(const cv::Mat& img);
  const ExtractOptions& options() const { return o_; }

 private:
  ExtractOptions o_;
  std::unique_ptr<Centroider> centroider_, fallback_;
  // The extended objects of img, found on the binned copy, as binned masks: dilated_ (the objects, widened by
  // mask_dilation_px) and exclude_ (also the band); false if there are none.
  bool find_extended(const cv::Mat& img);
  cv::Mat clean_, dilated_, exclude_, binned_;
  DetectionWorkspace ws_;
};

// One-off convenience (a StarExtractor for a single image).
ExtractResult extract_stars(const cv::Mat& img, const ExtractOptions& o);

}  // namespace starfix::starid
