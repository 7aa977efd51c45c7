#pragma once
// Source detection: matched filter (the PSF as a Gaussian kernel), a threshold in units of the local noise of the
// filtered image, connected components, deblending of close pairs by local maxima, and rejection of hot pixels and
// cosmic-ray tracks by shape.
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "starfix/starid/background.hpp"

namespace starfix::starid {

enum DetectionFlag : std::uint32_t {
  kDetSaturated = 1u << 0,  // a pixel of the source reached the saturation level
  kDetEdge = 1u << 1,       // the measurement window crosses the image edge
  kDetBlended = 1u << 2,    // the source was split from a component with another peak
};

struct DetectionOptions {
  double psf_sigma_px = 0.8;
  double threshold_sigma = 5.0;   // in units of the filtered image's noise
  int min_area_px = 2;            // pixels above threshold
  double saturation_dn = 4095.0;  // pixels at or above are saturated
  bool deblend = true;
  double deblend_min_separation_px = 2.0;
  // Hot pixels and cosmic-ray hits are sharper than any star: a peak that exceeds the mean of its 8 neighbours
  // by more than sharpness_factor times what a pixel-centred star of the PSF would is rejected.
  // The image was smoothed by the 3 x 3 binomial (a Bayer mosaic's luminance): its noise is correlated, and the
  // filtered noise is larger than the white-noise formula gives.
  bool binomial_prefiltered = false;
  bool reject_hot_pixels = true;
  double sharpness_factor = 2.0;
  // Cosmic-ray tracks: elongated and narrower than the PSF across (a blended pair or a smeared star is
  // elongated too, but as wide as the PSF).
  bool reject_tracks = true;
  double max_elongation = 2.5;       // ratio of the principal second-moment axes
  double min_width_fraction = 0.35;  // minor-axis variance below this fraction of sigma^2 is a track
  int max_sources = 2000;
  // Extended objects (the Earth's disk, a bright limb): components larger than this are not stars, and detections
  // within the band around them are rejected (the background mesh cannot follow a sharp edge).
  int max_area_px = 2000;
  int extended_band_px = 16;
  // When an extended component is found, return without candidates (the caller detects again with it masked).
  bool stop_at_extended = false;
};

struct Candidate {
  int x = 0, y = 0;       // peak pixel of the filtered image
  double peak_snr = 0.0;  // filtered peak over its noise
  int area_px = 0;
  std::uint32_t flags = 0;
};

struct DetectionStats {
  int cleaned_pixels = 0;  // hot pixels / single-pixel hits replaced before detection
  int components = 0;
  int rejected_hot = 0;
  int rejected_track = 0;
  int rejected_small = 0;
  int rejected_extended = 0;
};

// Buffers reused from frame to frame (fresh 4 MB allocations cost more in page faults than the work itself). The
// background and noise maps are not among them: each pass interpolates the rows it reads from the mesh, so no 8 MB
// of maps per frame and none left stale from the last frame (in the e2e loop it costs the same time: docs/speed.md).
struct DetectionWorkspace {
  cv::Mat filtered, mask;
  // Set by the caller: CV_8U, non-zero where nothing is detected (StarExtractor: the Earth's disk and a band
  // around it), binned by 2^exclude_shift (pixel (x, y) reads exclude(y >> shift, x >> shift)). Its pixels never
  // join a component, so the disk is not grown pixel by pixel.
  cv::Mat exclude;
  int exclude_shift = 0;
};

// Cosmetic correction: pixels far sharper than the PSF allows (hot pixels, single-pixel cosmic-ray hits) are
// replaced by the median of their neighbours, so that a star next to a hot pixel is still found and measured.
// Writes the cleaned copy into out, another image than img (NaNs become the local background); counts go to
// stats->cleaned_pixels.
void clean_sharp_pixels(const cv::Mat& img, const BackgroundMap& bg, const DetectionOptions& o, cv::Mat& out,
                        DetectionStats* stats = nullptr, DetectionWorkspace* workspace = nullptr);

// img: CV_32F, finite (use clean_sharp_pixels first). Candidates come brightest (highest filtered SNR) first.
std::vector<Candidate> detect_sources(const cv::Mat& img, const BackgroundMap& bg, const DetectionOptions& o,
                                      DetectionStats* stats = nullptr, DetectionWorkspace* workspace = nullptr);

}  // namespace starfix::starid
