#include "starfix/starid/extract.hpp"

#include <algorithm>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

namespace starfix::starid {

StarExtractor::StarExtractor(ExtractOptions o)
    : o_(std::move(o)),
      centroider_(make_centroider(o_.algorithm, o_.centroid)),
      fallback_(make_centroider("cog3", o_.centroid)) {}

ExtractResult StarExtractor::extract(const cv::Mat& img) {
  if (img.empty() || img.type() != CV_32F)
    throw std::invalid_argument("StarExtractor: expected a non-empty CV_32F image");
  ExtractResult r;
  r.background = estimate_background(img, o_.background);
  DetectionStats cleaning;
  render_background(r.background, img.cols, img.rows, ws_);
  clean_sharp_pixels(img, r.background, o_.detection, clean_, &cleaning, &ws_);
  const std::vector<Candidate> cands = detect_sources(clean_, r.background, o_.detection, &r.detection, &ws_);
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

LoadedImage load_image(const std::string& path, bool with_truth) {
  if (!std::filesystem::exists(path)) throw std::runtime_error(path + ": no such image");
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char ch) { return static_cast<char>(std::tolower(ch)); });
  LoadedImage out;
  if (ext == ".fits" || ext == ".fit" || ext == ".fts") {
    FrameFile f = read_frame_fits(path, with_truth);
    cv::Mat u16(f.height, f.width, CV_16UC1, f.dn.data());
    u16.convertTo(out.dn, CV_32F);
    out.header = f.header;
    out.truth = std::move(f.truth);
    return out;
  }
  const cv::Mat raw = cv::imread(path, cv::IMREAD_ANYDEPTH | cv::IMREAD_ANYCOLOR);
  if (raw.empty()) throw std::runtime_error(path + ": cannot read image (not a PNG/TIFF/FITS file, or corrupt)");
  cv::Mat grey = raw;
  if (raw.channels() == 3)
    cv::cvtColor(raw, grey, cv::COLOR_BGR2GRAY);
  else if (raw.channels() == 4)
    cv::cvtColor(raw, grey, cv::COLOR_BGRA2GRAY);
  grey.convertTo(out.dn, CV_32F);
  return out;
}

}  // namespace starfix::starid
