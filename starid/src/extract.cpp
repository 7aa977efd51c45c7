#include "starfix/starid/extract.hpp"

#include <algorithm>
#include <array>
#include <cmath>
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
  const cv::Size binned_size((img.cols + kBin - 1) / kBin, (img.rows + kBin - 1) / kBin);
  if (img.cols % kBin == 0 && img.rows % kBin == 0) {
    // By a whole factor INTER_AREA averages each block alone, and OpenCV runs a result this small as one stripe:
    // two bands of rows binned on the pool's threads are the same pixels in half the time.
    binned_.create(binned_size, img.type());
    const int half = binned_size.height / 2;
    cv::parallel_for_(cv::Range(0, 2), [&](const cv::Range& bands) {
      for (int b = bands.start; b < bands.end; ++b) {
        const int r0 = b == 0 ? 0 : half, r1 = b == 0 ? half : binned_size.height;
        cv::Mat out = binned_.rowRange(r0, r1);  // a view: resize writes into binned_ itself
        cv::resize(img.rowRange(r0 * kBin, r1 * kBin), out, out.size(), 0, 0, cv::INTER_AREA);
      }
    });
  } else {
    cv::resize(img, binned_, binned_size, 0, 0, cv::INTER_AREA);
  }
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

double plateau_saturation_dn(const cv::Mat& img) {
  double max_dn = 0.0;
  cv::minMaxLoc(img, nullptr, &max_dn);
  // An ADC's top code is 2^bits - 1: a maximum there is the clip level even when one pixel reaches it.
  const double top = std::exp2(std::round(std::log2(max_dn + 1.0))) - 1.0;
  const bool top_code = max_dn >= 255.0 && std::abs(max_dn - top) < 1e-3;
  return top_code || cv::countNonZero(img >= max_dn) >= 2 ? max_dn : std::numeric_limits<double>::infinity();
}

double pooled_gain(const std::vector<std::array<double, 2>>& stars) {
  // Each star's estimate is a / b; blends and clipped cores give wild ones. Pool the stars (sum a / sum b, the
  // least-squares gain) whose estimate lies within 4 times the weighted median of the whole set.
  if (stars.empty()) return 0.0;
  std::vector<std::pair<double, double>> g;  // (estimate, weight)
  double total = 0.0;
  for (const auto& s : stars) g.emplace_back(s[0] / s[1], s[1]), total += s[1];
  std::sort(g.begin(), g.end());
  double acc = 0.0, median = g.back().first;
  for (const auto& [est, w] : g)
    if ((acc += w) >= 0.5 * total) {
      median = est;
      break;
    }
  if (!(median > 0.0)) return 0.0;
  double a = 0.0, b = 0.0;
  for (const auto& s : stars)
    if (std::abs(s[0] / s[1]) <= 4.0 * median) a += s[0], b += s[1];
  return b > 0.0 ? std::max(0.0, a / b) : 0.0;
}

ExtractResult StarExtractor::extract(const cv::Mat& img) {
  if (img.empty() || img.type() != CV_32F)
    throw std::invalid_argument("StarExtractor: expected a non-empty CV_32F image");
  if (o_.saturation_from_image) {
    const double level = plateau_saturation_dn(img);
    if (level != o_.detection.saturation_dn) {
      o_.detection.saturation_dn = o_.centroid.saturation_dn = level;
      centroider_ = make_centroider(o_.algorithm, o_.centroid);
      fallback_ = make_centroider("cog3", o_.centroid);
    }
  }
  ExtractResult r;
  const bool masked = o_.mask_extended && find_extended(img);
  if (masked) ws_.exclude = exclude_, ws_.exclude_shift = kBinShift;  // shares the buffer
  // With the disk masked the background is the sky's; detections are trusted up to masked_band_px from it.
  r.background =
      masked ? estimate_background(img, dilated_, kBinShift, o_.background) : estimate_background(img, o_.background);
  DetectionStats cleaning;
  clean_sharp_pixels(img, r.background, o_.detection, clean_, &cleaning, &ws_);
  const std::vector<Candidate> cands = detect_sources(clean_, r.background, o_.detection, &r.detection, &ws_);
  ws_.exclude.release();
  r.detection.rejected_extended += masked ? 1 : 0;
  r.detection.cleaned_pixels = cleaning.cleaned_pixels;
  r.gain_dn_per_e = o_.centroid.gain_dn_per_e;
  std::vector<std::optional<MeasuredStar>> measured;
  if (o_.gain_from_stars) {
    // Fixed point: fit with the gain so far (none at first), measure it from the residuals (this image's stars
    // pooled with the earlier images'), refit with it; the leverage correction is exact once the weights are right.
    CentroidOptions co = o_.centroid;
    co.gain_dn_per_e = pooled_gain(ptc_);
    co.photon_transfer = true;
    std::vector<std::array<double, 2>> mine;
    for (int pass = 0; pass < 4; ++pass) {
      mine.clear();
      measured = measure(img, cands, r.background, *make_centroider(o_.algorithm, co), &mine);
      std::vector<std::array<double, 2>> all = ptc_;
      all.insert(all.end(), mine.begin(), mine.end());
      const double g = pooled_gain(all);
      const bool converged = std::abs(g - co.gain_dn_per_e) <= 0.02 * g;
      co.gain_dn_per_e = g;
      if (converged) break;
    }
    ptc_.insert(ptc_.end(), mine.begin(), mine.end());
    // The most recent stars only: enough for a 1 % estimate, and the cost per image stays bounded.
    constexpr std::size_t kPool = 4000;
    if (ptc_.size() > kPool) ptc_.erase(ptc_.begin(), ptc_.end() - static_cast<std::ptrdiff_t>(kPool));
    r.gain_dn_per_e = co.gain_dn_per_e;
  } else {
    measured = measure(img, cands, r.background, *centroider_);
  }
  for (const auto& m : measured)
    if (m) r.stars.push_back(*m);
  std::stable_sort(r.stars.begin(), r.stars.end(),
                   [](const MeasuredStar& a, const MeasuredStar& b) { return a.flux_dn > b.flux_dn; });
  return r;
}

std::vector<std::optional<MeasuredStar>> StarExtractor::measure(const cv::Mat& img, const std::vector<Candidate>& cands,
                                                                const BackgroundMap& bg, const Centroider& fit,
                                                                std::vector<std::array<double, 2>>* ptc) {
  // Candidates are independent: measure them in parallel into their own slots, then keep the good ones in order.
  std::vector<std::optional<MeasuredStar>> measured(cands.size());
  std::vector<std::array<double, 2>> sums(cands.size(), {0.0, 0.0});
  cv::parallel_for_(cv::Range(0, static_cast<int>(cands.size())), [&](const cv::Range& range) {
    for (int k = range.start; k < range.end; ++k) {
      const Candidate& c = cands[static_cast<std::size_t>(k)];
      CentroidResult m = fit.measure(clean_, bg, c.x, c.y);
      std::uint32_t flags = c.flags;
      if (!m.ok) {
        m = fallback_->measure(clean_, bg, c.x, c.y);
        flags |= kStarFitFailed;
        if (!m.ok) continue;
      }
      // A fit that wandered off the image (sources cut by the edge) has no meaningful position.
      if (m.x < -0.5 || m.y < -0.5 || m.x > img.cols - 0.5 || m.y > img.rows - 0.5) continue;
      // A saturated star fitted on its wings, or one measured by the fallback, is worth at most 0.1 px.
      if (flags & (kStarSaturated | kStarFitFailed))
        m.cov = m.cov.cwiseMax(Eigen::Matrix2d::Identity() * 0.01);
      else
        sums[static_cast<std::size_t>(k)] = {m.excess_var_dot_model, m.model_squared};
      measured[static_cast<std::size_t>(k)] = MeasuredStar{m.x, m.y, m.flux_dn, m.cov, m.snr, flags};
    }
  });
  if (ptc)  // in candidate order: the same estimate every run
    for (const auto& s : sums)
      if (s[1] > 0.0) ptc->push_back(s);
  return measured;
}

ExtractResult extract_stars(const cv::Mat& img, const ExtractOptions& o) {
  return StarExtractor(o).extract(img);
}

}  // namespace starfix::starid
