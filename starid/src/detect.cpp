#include "starfix/starid/detect.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <vector>

#include "starfix/core/psf.hpp"
#include "starfix/core/row_loop.hpp"

namespace starfix::starid {

namespace {

// Peak over the mean of its 8 neighbours for a pixel-centred star of this PSF: E0^2 / ((4 E0 E1 + 4 E1^2)/8),
// times the allowed factor.
double sharpness_limit(const DetectionOptions& o) {
  const double e0 = psf_pixel_fraction(0.0, o.psf_sigma_px), e1 = psf_pixel_fraction(1.0, o.psf_sigma_px);
  return o.sharpness_factor * e0 * e0 / ((4.0 * e0 * e1 + 4.0 * e1 * e1) / 8.0);
}

// flags = 1 where v > level + k rms (the candidates of cleaning), vectorised as threshold_row.
STARFIX_ROW_LOOP void above_level_row(const float* __restrict v, const float* __restrict level,
                                      const float* __restrict rms, std::uint8_t* __restrict flags, int n, float k) {
  for (int x = 0; x < n; ++x) flags[x] = v[x] > level[x] + k * rms[x];
}

// dst = src where finite (|v| <= FLT_MAX), else the background level. Both loaded unconditionally: a load inside
// the select is control flow, and the loop would stay scalar.
STARFIX_ROW_LOOP void copy_finite_row(const float* __restrict src, const float* __restrict level, float* __restrict dst,
                                      int n) {
  for (int x = 0; x < n; ++x) {
    const float v = src[x], b = level[x];
    dst[x] = std::abs(v) <= std::numeric_limits<float>::max() ? v : b;
  }
}

// flags[x] = 0 where the exclusion mask's row (binned by 2^shift) is set, a run of binned pixels at a time: on a
// limb frame the masked disk is most of a row, and a test per pixel cost more than the row's threshold.
void clear_excluded(std::uint8_t* flags, const std::uint8_t* excl, int shift, int n) {
  const int bins = (n + (1 << shift) - 1) >> shift;
  for (int b = 0; b < bins;) {
    if (!excl[b]) {
      ++b;
      continue;
    }
    const int b0 = b;
    while (b < bins && excl[b]) ++b;
    const int x0 = b0 << shift, x1 = std::min(n, b << shift);
    std::memset(flags + x0, 0, static_cast<std::size_t>(x1 - x0));
  }
}

// Calls f(x) for each x < n with flags[x] != 0, in order, passing over eight zeros at a time (they are most).
template <class F>
void for_each_set(const std::uint8_t* flags, int n, F&& f) {
  int x = 0;
  for (; x + 8 <= n; x += 8) {
    std::uint64_t word;
    std::memcpy(&word, flags + x, 8);
    if (!word) continue;
    for (int i = x; i < x + 8; ++i)
      if (flags[i]) f(i);
  }
  for (; x < n; ++x)
    if (flags[x]) f(x);
}

// A thread's rows of the background and noise maps, interpolated where they are read.
struct MapRows {
  std::vector<float> level, rms;
  void fill(const BackgroundMap& bg, int y, int width) {
    level.resize(static_cast<std::size_t>(width));
    rms.resize(static_cast<std::size_t>(width));
    bg.level_row(y, level.data());
    bg.rms_row(y, rms.data());
  }
};

}  // namespace

void clean_sharp_pixels(const cv::Mat& img, const BackgroundMap& bg, const DetectionOptions& o, cv::Mat& out,
                        DetectionStats* stats, DetectionWorkspace* workspace) {
  DetectionWorkspace local;
  const DetectionWorkspace& ws = workspace ? *workspace : local;
  out.create(img.rows, img.cols, CV_32F);
  // The row loops read img while they write out (restrict pointers): in place they would read cleaned neighbours.
  if (out.data == img.data) throw std::invalid_argument("clean_sharp_pixels: out must be another image than img");
  const double limit = sharpness_limit(o);
  // Neighbours are read from the input (NaN -> background) and replacements written to out: rows can run in
  // parallel and the result does not depend on the order.
  auto value = [&](int x, int y) {
    const float v = img.at<float>(y, x);
    return std::isfinite(v) ? v : bg.level_at(x, y);
  };
  std::atomic<int> cleaned{0};
  cv::parallel_for_(cv::Range(0, img.rows), [&](const cv::Range& rows) {
    float nb[8];
    int local_cleaned = 0;
    // Per thread, not per call: cv::parallel_for_ calls this once per row.
    thread_local std::vector<std::uint8_t> flags;
    thread_local MapRows maps;
    flags.resize(static_cast<std::size_t>(img.cols));
    for (int y = rows.start; y < rows.end; ++y) {
      const float* src = img.ptr<float>(y);
      maps.fill(bg, y, img.cols);
      const float* level = maps.level.data();
      const float* rms = maps.rms.data();
      float* dst = out.ptr<float>(y);
      const std::uint8_t* excl = ws.exclude.empty() ? nullptr : ws.exclude.ptr<std::uint8_t>(y >> ws.exclude_shift);
      // The copy first, in a loop the compiler vectorises, then the rare candidates.
      copy_finite_row(src, level, dst, img.cols);
      if (!o.reject_hot_pixels) continue;
      above_level_row(dst, level, rms, flags.data(), img.cols, 5.0f);
      // Excluded pixels (the masked disk) are all far above the sky's level and never detected: not candidates.
      if (excl) clear_excluded(flags.data(), excl, ws.exclude_shift, img.cols);
      for_each_set(flags.data(), img.cols, [&](int x) {
        const float v = dst[x];
        if (v >= o.saturation_dn) return;
        const double b = level[x];
        int n = 0;
        double sum = 0.0;
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            const int xx = x + dx, yy = y + dy;
            if ((!dx && !dy) || xx < 0 || yy < 0 || xx >= img.cols || yy >= img.rows) continue;
            nb[n] = value(xx, yy);
            sum += nb[n++] - b;
          }
        if (v - b > limit * std::max(0.0, sum / n)) {
          std::nth_element(nb, nb + n / 2, nb + n);
          dst[x] = nb[n / 2];
          ++local_cleaned;
        }
      });
    }
    cleaned += local_cleaned;
  });
  if (stats) stats->cleaned_pixels = cleaned;
}

namespace {

// Matched filter: a normalised Gaussian of the PSF width. For white noise of rms s the filtered noise is
// s * sqrt(sum g^2) = s / (2 sqrt(pi) sigma) for a sampled Gaussian.
struct MatchedFilter {
  int ksize = 0;
  cv::Mat k1;
  double noise_gain = 0.0;
};
MatchedFilter matched_filter(double psf_sigma_px, bool binomial_prefiltered) {
  MatchedFilter m;
  m.ksize = 2 * static_cast<int>(std::ceil(3.0 * psf_sigma_px)) + 1;
  m.k1 = cv::getGaussianKernel(m.ksize, psf_sigma_px, CV_32F);
  double sum_g2 = 0.0;
  for (int i = 0; i < m.ksize; ++i)
    for (int j = 0; j < m.ksize; ++j) sum_g2 += std::pow(m.k1.at<float>(i) * m.k1.at<float>(j), 2);
  m.noise_gain = std::sqrt(sum_g2);
  if (binomial_prefiltered) {
    // The noise reaching the output went through the binomial [1 2 1]/4 first: the measured pixel rms is the white
    // noise times 3/8 (the root of sum b^2 in 2-D), and the output is the white noise times sqrt(sum (g * b)^2),
    // separable: the 1-D sum of (g * b)^2.
    std::vector<double> c(static_cast<std::size_t>(m.ksize) + 2, 0.0);
    for (int i = 0; i < m.ksize; ++i) {
      const double g = m.k1.at<float>(i);
      c[static_cast<std::size_t>(i)] += 0.25 * g;
      c[static_cast<std::size_t>(i) + 1] += 0.5 * g;
      c[static_cast<std::size_t>(i) + 2] += 0.25 * g;
    }
    double sum_c2 = 0.0;
    for (double ci : c) sum_c2 += ci * ci;
    m.noise_gain = sum_c2 / 0.375;
  }
  return m;
}

// One row of the mask, 1 where above the threshold. Restrict pointers and values (not the lambda's references):
// a byte store may alias anything, and without them the loop stays scalar, reloading its bounds at every pixel.
STARFIX_ROW_LOOP void threshold_row(const float* __restrict f, const float* __restrict level,
                                    const float* __restrict rms, std::uint8_t* __restrict m, int n, float k_thr) {
  for (int x = 0; x < n; ++x) {
    // The floor keeps noise-free (synthetic) images from turning flat areas into one component.
    m[x] = f[x] > level[x] + std::max(k_thr * rms[x], 1e-4f * (1.0f + std::abs(level[x])));
  }
}

// The matched filter, then the threshold: background + k * rms * gain, one stripe of rows at a time (its filtered
// rows still in cache when they are thresholded). OpenCV's filter of a stripe reads the rows around it from the whole
// image (a view without BORDER_ISOLATED), so the stripes give the whole image's filter, bit for bit, on both threads.
// Pixels above the threshold are few: each stripe lists them (in the mask and as indices), and components are grown
// from that list (a full-image labelling pass would cost more than the rest).
std::vector<std::vector<int>> filter_and_threshold(const cv::Mat& clean, const MatchedFilter& mf,
                                                   const BackgroundMap& bg, const DetectionWorkspace& ws, float k_thr,
                                                   cv::Mat& filtered, cv::Mat& mask) {
  const int rows = clean.rows, cols = clean.cols;
  if (filtered.data == clean.data)
    throw std::invalid_argument("detect_sources: the workspace's filtered image is the input");
  filtered.create(rows, cols, CV_32F);
  mask.create(rows, cols, CV_8U);
  constexpr int kStripes = 16;
  std::vector<std::vector<int>> above(kStripes);
  cv::parallel_for_(cv::Range(0, kStripes), [&](const cv::Range& stripes) {
    MapRows maps;
    for (int sidx = stripes.start; sidx < stripes.end; ++sidx) {
      const int y0 = sidx * rows / kStripes, y1 = (sidx + 1) * rows / kStripes;
      cv::Mat out = filtered.rowRange(y0, y1);  // a view: the filter writes into the whole image's rows
      cv::sepFilter2D(clean.rowRange(y0, y1), out, CV_32F, mf.k1, mf.k1, cv::Point(-1, -1), 0.0, cv::BORDER_REPLICATE);
      for (int y = y0; y < y1; ++y) {
        const float* f = filtered.ptr<float>(y);
        maps.fill(bg, y, cols);
        const float* level = maps.level.data();
        const float* rms = maps.rms.data();
        std::uint8_t* m = mask.ptr<std::uint8_t>(y);
        const std::uint8_t* excl = ws.exclude.empty() ? nullptr : ws.exclude.ptr<std::uint8_t>(y >> ws.exclude_shift);
        // The mask in a loop the compiler vectorises, then the few pixels above listed.
        threshold_row(f, level, rms, m, cols, k_thr);
        // Excluded pixels (the masked disk and its band) are never grown: the disk would be one huge component.
        if (excl) clear_excluded(m, excl, ws.exclude_shift, cols);
        for_each_set(m, cols, [&](int x) { above[sidx].push_back(y * cols + x); });
      }
    }
  });
  return above;
}

// 8-connected components of the mask grown from the listed pixels (the mask is cleared as they are taken).
std::vector<std::vector<int>> grow_components(const std::vector<std::vector<int>>& above, cv::Mat& mask) {
  const int rows = mask.rows, cols = mask.cols;
  std::vector<std::vector<int>> components;
  std::vector<int> stack;
  for (const auto& list : above) {
    for (const int seed : list) {
      if (!mask.data[seed]) continue;  // already part of a component
      std::vector<int> pixels;
      stack.assign(1, seed);
      mask.data[seed] = 0;
      while (!stack.empty()) {
        const int p = stack.back();
        stack.pop_back();
        pixels.push_back(p);
        const int px = p % cols, py = p / cols;
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            const int xx = px + dx, yy = py + dy;
            if (xx < 0 || yy < 0 || xx >= cols || yy >= rows) continue;
            const int q = yy * cols + xx;
            if (mask.data[q]) {
              mask.data[q] = 0;
              stack.push_back(q);
            }
          }
      }
      components.push_back(std::move(pixels));
    }
  }
  return components;
}

// The extended components (the Earth's disk, a bright limb), recognised by their area, mask a band around them in
// 8 x 8 blocks, where the background estimate cannot follow the edge.
struct ExtendedMask {
  static constexpr int kBlock = 8;
  int cols = 0, bcols = 0;
  bool any = false;
  std::vector<std::uint8_t> blocks;
  bool covers(int p) const {
    return any && blocks[static_cast<std::size_t>((p / cols) / kBlock) * bcols + (p % cols) / kBlock];
  }
};
ExtendedMask mask_extended(const std::vector<std::vector<int>>& components, int cols, int rows,
                           const DetectionOptions& o, DetectionStats& st) {
  constexpr int kBlock = ExtendedMask::kBlock;
  ExtendedMask m;
  m.cols = cols;
  m.bcols = (cols + kBlock - 1) / kBlock;
  const int brows = (rows + kBlock - 1) / kBlock;
  m.blocks.assign(static_cast<std::size_t>(m.bcols) * brows, 0);
  for (const auto& c : components) {
    if (static_cast<int>(c.size()) <= o.max_area_px) continue;
    m.any = true;
    ++st.rejected_extended;
    const int band = (o.extended_band_px + kBlock - 1) / kBlock;
    for (const int p : c) {
      const int bx0 = (p % cols) / kBlock, by0 = (p / cols) / kBlock;
      for (int by = std::max(0, by0 - band); by <= std::min(brows - 1, by0 + band); ++by)
        for (int bx = std::max(0, bx0 - band); bx <= std::min(m.bcols - 1, bx0 + band); ++bx)
          m.blocks[static_cast<std::size_t>(by) * m.bcols + bx] = 1;
    }
  }
  return m;
}

// Shape of a component from its background-subtracted raw pixels: flux, second moments, saturation, and its peaks
// (3x3 local maxima of the raw image above 3 rms, brightest first; the matched filter would merge a pair 2-3 px
// apart; the brightest filtered pixel stands in when no raw maximum is significant).
struct ComponentShape {
  double flux = 0.0;
  double l1 = 0.0, l2 = 0.0;  // eigenvalues of the second moments
  bool saturated = false;
  std::vector<std::pair<int, int>> peaks;
};
ComponentShape measure_component(const std::vector<int>& pixels, const cv::Mat& clean, const cv::Mat& filtered,
                                 const BackgroundMap& bg, const DetectionOptions& o) {
  ComponentShape c;
  double s = 0, sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0;
  float best_filtered = -INFINITY;
  int best_fx = 0, best_fy = 0;
  for (const int p : pixels) {
    const int x = p % clean.cols, y = p / clean.cols;
    const float rawv = clean.at<float>(y, x);
    c.saturated = c.saturated || rawv >= o.saturation_dn;
    const double v = std::max(0.0, static_cast<double>(rawv - bg.level_at(x, y)));
    s += v;
    sx += v * x;
    sy += v * y;
    sxx += v * x * x;
    syy += v * y * y;
    sxy += v * x * y;
    bool is_max = true;
    for (int dy = -1; dy <= 1 && is_max; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        const int xx = x + dx, yy = y + dy;
        if ((dx || dy) && xx >= 0 && yy >= 0 && xx < clean.cols && yy < clean.rows && clean.at<float>(yy, xx) > rawv) {
          is_max = false;
          break;
        }
      }
    if (is_max && v > 3.0 * bg.rms_at(x, y)) c.peaks.emplace_back(x, y);
    if (filtered.at<float>(y, x) > best_filtered) best_filtered = filtered.at<float>(y, x), best_fx = x, best_fy = y;
  }
  c.flux = s;
  if (s <= 0.0) return c;
  if (c.peaks.empty()) c.peaks.emplace_back(best_fx, best_fy);
  std::sort(c.peaks.begin(), c.peaks.end(), [&](const auto& a, const auto& b) {
    return clean.at<float>(a.second, a.first) > clean.at<float>(b.second, b.first);
  });
  const double mx = sx / s, my = sy / s;
  const double cxx = sxx / s - mx * mx, cyy = syy / s - my * my, cxy = sxy / s - mx * my;
  const double tr = cxx + cyy, det = cxx * cyy - cxy * cxy;
  const double disc = std::sqrt(std::max(0.0, tr * tr / 4 - det));
  c.l1 = tr / 2 + disc;
  c.l2 = std::max(1e-6, tr / 2 - disc);
  return c;
}

// Deblending: keep peaks separated from every brighter kept peak by the minimum separation and with a dip in the
// raw image between them (otherwise they are one source). Without deblending, the brightest peak alone.
std::vector<std::pair<int, int>> deblend(const std::vector<std::pair<int, int>>& peaks, const cv::Mat& clean,
                                         const BackgroundMap& bg, const DetectionOptions& o) {
  std::vector<std::pair<int, int>> kept;
  for (const auto& p : peaks) {
    bool keep = true;
    for (const auto& q : kept) {
      const double d = std::hypot(p.first - q.first, p.second - q.second);
      if (d < o.deblend_min_separation_px) {
        keep = false;
        break;
      }
      // Minimum of the raw image on the segment between the peaks: a real pair dips between them.
      double low = INFINITY;
      const int steps = static_cast<int>(std::ceil(d * 2));
      for (int k = 1; k < steps; ++k) {
        const double t = static_cast<double>(k) / steps;
        const int xx = static_cast<int>(std::lround(q.first + t * (p.first - q.first)));
        const int yy = static_cast<int>(std::lround(q.second + t * (p.second - q.second)));
        low = std::min(low, static_cast<double>(clean.at<float>(yy, xx)));
      }
      const double fp = clean.at<float>(p.second, p.first);
      const double b = bg.level_at(p.first, p.second);
      if (low - b > 0.8 * (fp - b)) {
        keep = false;
        break;
      }
    }
    if (keep) kept.push_back(p);
    if (!o.deblend) break;
  }
  return kept;
}

// Hot pixel / cosmic-ray hit: the brightest raw pixel near the peak against the mean of its neighbours (only those
// inside the image).
bool is_sharp(int x, int y, const cv::Mat& clean, const BackgroundMap& bg, double sharp_limit) {
  int px = x, py = y;
  float best = -INFINITY;
  for (int dy = -1; dy <= 1; ++dy)
    for (int dx = -1; dx <= 1; ++dx) {
      const int xx = x + dx, yy = y + dy;
      if (xx < 0 || yy < 0 || xx >= clean.cols || yy >= clean.rows) continue;
      if (clean.at<float>(yy, xx) > best) best = clean.at<float>(yy, xx), px = xx, py = yy;
    }
  double sum8 = 0.0;
  int n8 = 0;
  const double b = bg.level_at(px, py);
  for (int dy = -1; dy <= 1; ++dy)
    for (int dx = -1; dx <= 1; ++dx) {
      const int xx = px + dx, yy = py + dy;
      if ((!dx && !dy) || xx < 0 || yy < 0 || xx >= clean.cols || yy >= clean.rows) continue;
      sum8 += clean.at<float>(yy, xx) - b;
      ++n8;
    }
  return best - b > sharp_limit * std::max(0.0, sum8 / std::max(1, n8));
}

}  // namespace

std::vector<Candidate> detect_sources(const cv::Mat& img, const BackgroundMap& bg, const DetectionOptions& o,
                                      DetectionStats* stats, DetectionWorkspace* workspace) {
  DetectionWorkspace local;
  DetectionWorkspace& ws = workspace ? *workspace : local;
  DetectionStats st;
  const MatchedFilter mf = matched_filter(o.psf_sigma_px, o.binomial_prefiltered);
  const double sharp_limit = sharpness_limit(o);
  // The image must be finite here (clean_sharp_pixels replaces NaNs by the background).
  const cv::Mat& clean = img;
  cv::Mat& filtered = ws.filtered;
  const auto above =
      filter_and_threshold(clean, mf, bg, ws, static_cast<float>(o.threshold_sigma * mf.noise_gain), filtered, ws.mask);
  // Every component first: the extended ones mask a band around them before the others are measured.
  const std::vector<std::vector<int>> components = grow_components(above, ws.mask);
  const ExtendedMask extended = mask_extended(components, img.cols, img.rows, o, st);

  std::vector<Candidate> out;
  const int half = mf.ksize / 2 + 1;
  for (const auto& pixels : components) {
    ++st.components;
    const int area = static_cast<int>(pixels.size());
    if (area < o.min_area_px || area > o.max_area_px) {
      if (area < o.min_area_px) ++st.rejected_small;
      continue;
    }
    if (extended.covers(pixels.front())) {
      ++st.rejected_extended;
      continue;
    }
    const ComponentShape shape = measure_component(pixels, clean, filtered, bg, o);
    if (shape.flux <= 0.0) continue;
    if (o.reject_tracks && !shape.saturated && area > 3 && std::sqrt(shape.l1 / shape.l2) > o.max_elongation &&
        shape.l2 < o.min_width_fraction * o.psf_sigma_px * o.psf_sigma_px) {
      ++st.rejected_track;
      continue;
    }
    const std::vector<std::pair<int, int>> kept = deblend(shape.peaks, clean, bg, o);
    for (const auto& [x, y] : kept) {
      // A source cut by the exclusion mask (its peak just inside) is not measurable either.
      if (!ws.exclude.empty() && ws.exclude.at<std::uint8_t>(y >> ws.exclude_shift, x >> ws.exclude_shift)) {
        ++st.rejected_extended;
        continue;
      }
      if (o.reject_hot_pixels && !shape.saturated && is_sharp(x, y, clean, bg, sharp_limit)) {
        ++st.rejected_hot;
        continue;
      }
      Candidate cand;
      cand.x = x;
      cand.y = y;
      const double noise = bg.rms_at(x, y) * mf.noise_gain;
      cand.peak_snr = noise > 0 ? (filtered.at<float>(y, x) - bg.level_at(x, y)) / noise : 0.0;
      cand.area_px = area;
      if (shape.saturated) cand.flags |= kDetSaturated;
      if (x < half || y < half || x >= img.cols - half || y >= img.rows - half) cand.flags |= kDetEdge;
      if (kept.size() > 1) cand.flags |= kDetBlended;
      out.push_back(cand);
    }
  }
  std::sort(out.begin(), out.end(), [](const Candidate& a, const Candidate& b) { return a.peak_snr > b.peak_snr; });
  if (static_cast<int>(out.size()) > o.max_sources) out.resize(static_cast<std::size_t>(o.max_sources));
  if (stats) *stats = st;
  return out;
}

}  // namespace starfix::starid
