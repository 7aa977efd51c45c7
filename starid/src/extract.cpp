#include "starfix/starid/extract.hpp"

#include <algorithm>
#include <filesystem>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

namespace starfix::starid {

StarExtractor::StarExtractor(ExtractOptions o)
    : o_(std::move(o)),
      centroider_(make_centroider(o_.algorithm, o_.centroid)),
      fallback_(make_centroider("cog3", o_.centroid)) {}

namespace {
constexpr int kBinShift = 2, kBin = 1 << kBinShift;  // the disk is found on a 4 x 4 binned copy
}  // namespace

bool StarExtractor::find_extended(const cv::Mat& img) {
  // Binned 4 x 4 the disk is 16 times fewer pixels to label, and its edge is still known to 4 px (the band is
  // wider). Its background meshes still mix the disk with the sky along the edge, so the edge component is only
  // part of the disk: the disk is everything connected to it above the sky side's threshold.
  cv::resize(img, binned_, cv::Size((img.cols + kBin - 1) / kBin, (img.rows + kBin - 1) / kBin), 0, 0, cv::INTER_AREA);
  // Meshes twice the full-resolution ones (the disk is ~20 sigma above the sky: a coarse threshold finds it).
  BackgroundOptions bo = o_.background;
  bo.mesh_px = std::max(4, 2 * bo.mesh_px / kBin);
  bo.subsample = 2;
  const BackgroundMap bg = estimate_background(binned_, bo);
  const cv::Mat threshold = bg.level_image() + o_.detection.threshold_sigma * bg.rms_image();
  cv::Mat above = binned_ > threshold, labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(above, labels, stats, centroids, 8, CV_32S);
  const int min_area = std::max(1, o_.detection.max_area_px / (kBin * kBin));
  float sky_threshold = INFINITY;
  std::vector<cv::Point> seeds;  // one pixel of each extended component
  std::vector<bool> seeded(static_cast<std::size_t>(n), false);
  for (int y = 0; y < labels.rows; ++y)
    for (int x = 0; x < labels.cols; ++x) {
      const int l = labels.at<int>(y, x);
      if (l == 0 || stats.at<int>(l, cv::CC_STAT_AREA) <= min_area) continue;
      sky_threshold = std::min(sky_threshold, threshold.at<float>(y, x));
      if (!seeded[static_cast<std::size_t>(l)]) seeded[static_cast<std::size_t>(l)] = true, seeds.emplace_back(x, y);
    }
  if (seeds.empty()) return false;
  cv::Mat disk = binned_ > sky_threshold;
  for (const cv::Point& p : seeds)
    if (disk.at<std::uint8_t>(p) == 255) cv::floodFill(disk, p, 128);
  disk = disk == 128;
  // The mask and the exclusion band stay binned (the users read them at (y >> kBinShift, x >> kBinShift)), dilated
  // by whole binned pixels, widened by the binned edge's uncertainty.
  auto widened = [&](int px, cv::Mat& out) {
    const int r = (px + 2 + kBin - 1) / kBin;
    cv::dilate(disk, out, cv::getStructuringElement(cv::MORPH_RECT, {2 * r + 1, 2 * r + 1}));
  };
  widened(o_.mask_dilation_px, dilated_);
  widened(o_.mask_dilation_px + o_.masked_band_px, exclude_);
  return true;
}

ExtractResult StarExtractor::extract(const cv::Mat& img) {
  if (img.empty() || img.type() != CV_32F)
    throw std::invalid_argument("StarExtractor: expected a non-empty CV_32F image");
  ExtractResult r;
  const bool masked = o_.mask_extended && find_extended(img);
  if (masked) ws_.exclude = exclude_, ws_.exclude_shift = kBinShift;  // shares the buffer
  // With the disk masked the background is the sky's; detections are trusted up to masked_band_px from it.
  r.background =
      masked ? estimate_background(img, dilated_, kBinShift, o_.background) : estimate_background(img, o_.background);
  DetectionStats cleaning;
  render_background(r.background, img.cols, img.rows, ws_);
  clean_sharp_pixels(img, r.background, o_.detection, clean_, &cleaning, &ws_);
  const std::vector<Candidate> cands = detect_sources(clean_, r.background, o_.detection, &r.detection, &ws_);
  ws_.exclude.release();
  r.detection.rejected_extended += masked ? 1 : 0;
  r.detection.cleaned_pixels = cleaning.cleaned_pixels;
  // Candidates are independent: measure them in parallel into their own slots, then keep the good ones in order.
  std::vector<std::optional<MeasuredStar>> measured(cands.size());
  cv::parallel_for_(cv::Range(0, static_cast<int>(cands.size())), [&](const cv::Range& range) {
    for (int k = range.start; k < range.end; ++k) {
      const Candidate& c = cands[static_cast<std::size_t>(k)];
      CentroidResult m = centroider_->measure(clean_, r.background, c.x, c.y);
      std::uint32_t flags = c.flags;
      if (!m.ok) {
        m = fallback_->measure(clean_, r.background, c.x, c.y);
        flags |= kStarFitFailed;
        if (!m.ok) continue;
      }
      // A fit that wandered off the image (sources cut by the edge) has no meaningful position.
      if (m.x < -0.5 || m.y < -0.5 || m.x > img.cols - 0.5 || m.y > img.rows - 0.5) continue;
      // A saturated star fitted on its wings, or one measured by the fallback, is worth at most 0.1 px.
      if (flags & (kStarSaturated | kStarFitFailed)) m.cov = m.cov.cwiseMax(Eigen::Matrix2d::Identity() * 0.01);
      measured[static_cast<std::size_t>(k)] = MeasuredStar{m.x, m.y, m.flux_dn, m.cov, m.snr, flags};
    }
  });
  for (const auto& m : measured)
    if (m) r.stars.push_back(*m);
  std::stable_sort(r.stars.begin(), r.stars.end(),
                   [](const MeasuredStar& a, const MeasuredStar& b) { return a.flux_dn > b.flux_dn; });
  return r;
}

ExtractResult extract_stars(const cv::Mat& img, const ExtractOptions& o) {
  return StarExtractor(o).extract(img);
}

}  // namespace starfix::starid
