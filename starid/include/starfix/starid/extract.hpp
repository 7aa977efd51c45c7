#pragma once
// From an image to measured stars: background, detection, centroiding. Works on any image: a starfix FITS frame
// or a real 8/16-bit PNG/TIFF/FITS (values in DN).
#include <array>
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
  // Saturation unknown (a camera without a data sheet): each image's own level, plateau_saturation_dn.
  bool saturation_from_image = false;
  // Gain unknown: each image's stars are fitted without shot noise, the gain is measured from their pixel
  // residuals (CentroidResult's photon-transfer sums, pooled over the last 4000 stars of the images this extractor
  // has seen: the gain is the camera's), and they are fitted again with it (Gaussian fits only).
  bool gain_from_stars = false;
};

// The level at which an image saturates, read from its pixels: its maximum when it is an ADC's top code
// (2^bits - 1, 8 bits or more) or when at least 2 pixels share it (a saturated star is flat-topped; an unsaturated
// peak is one pixel), else none (+infinity).
double plateau_saturation_dn(const cv::Mat& img);

// The gain (DN per electron) from the stars' photon-transfer sums {a, b} (CentroidResult): sum a / sum b over the
// stars whose own a / b is within 4 times the b-weighted median (blends and clipped cores left out); 0 when none.
double pooled_gain(const std::vector<std::array<double, 2>>& stars);

struct ExtractResult {
  std::vector<MeasuredStar> stars;  // brightest first
  DetectionStats detection;
  BackgroundMap background;
  double gain_dn_per_e = 0.0;  // the gain the centroids were weighted with (measured with gain_from_stars)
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
  // Centroids of the candidates, in order (empty where no fit succeeded); photon-transfer sums added to *ptc.
  std::vector<std::optional<MeasuredStar>> measure(const cv::Mat& img, const std::vector<Candidate>& cands,
                                                   const BackgroundMap& bg, const Centroider& fit,
                                                   std::vector<std::array<double, 2>>* ptc = nullptr);
  cv::Mat clean_, dilated_, exclude_, binned_;
  std::vector<std::array<double, 2>> ptc_;  // gain_from_stars: every star's photon-transfer sums so far
  DetectionWorkspace ws_;
};

// One-off convenience (a StarExtractor for a single image).
ExtractResult extract_stars(const cv::Mat& img, const ExtractOptions& o);

}  // namespace starfix::starid
