#include "starfix/starid/background.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <vector>

#include "median9.hpp"
#include "starfix/core/row_loop.hpp"

namespace starfix::starid {

namespace {

// Clipped statistics of one mesh: (background, rms). Empty meshes give NaN (filled from neighbours later).
std::pair<double, double> clipped_stats(std::vector<float>& v, const BackgroundOptions& o) {
  if (v.size() < 8) return {NAN, NAN};
  double lo = -INFINITY, hi = INFINITY, mean = 0.0, sd = 0.0;
  std::size_t n0 = v.size(), n = 0;
  for (int it = 0; it < o.clip_iterations; ++it) {
    double s = 0.0, s2 = 0.0;
    n = 0;
    // Without a branch (which value is clipped is unpredictable); an excluded value adds an exact zero, so the
    // sums are those of the kept values in their order.
    for (float x : v) {
      const bool kept = x >= lo && x <= hi;
      s += kept ? static_cast<double>(x) : 0.0;
      s2 += kept ? static_cast<double>(x) * x : 0.0;
      n += kept;
    }
    if (n < 4) return {NAN, NAN};
    mean = s / static_cast<double>(n);
    sd = std::sqrt(std::max(0.0, s2 / static_cast<double>(n) - mean * mean));
    const double new_lo = mean - o.clip_sigma * sd, new_hi = mean + o.clip_sigma * sd;
    if (new_lo == lo && new_hi == hi) break;
    lo = new_lo;
    hi = new_hi;
  }
  // SExtractor: where clipping removed little the mesh is not crowded and the clipped mean is the background;
  // otherwise the mode estimate 2.5 median - 1.5 mean.
  if (sd > 0.0 && static_cast<double>(n) < 0.8 * static_cast<double>(n0)) {
    auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
    std::nth_element(v.begin(), mid, v.end());
    const double median = *mid;
    if (std::abs(mean - median) / sd < 0.3) return {2.5 * median - 1.5 * mean, sd};
    return {median, sd};
  }
  return {mean, sd};
}

void fill_missing(cv::Mat& m) {
  // Meshes without statistics take the mean of their valid neighbours, repeatedly.
  for (int pass = 0; pass < m.rows + m.cols; ++pass) {
    bool missing = false;
    cv::Mat next = m.clone();
    for (int r = 0; r < m.rows; ++r)
      for (int c = 0; c < m.cols; ++c) {
        if (!std::isnan(m.at<double>(r, c))) continue;
        double s = 0;
        int k = 0;
        for (int dr = -1; dr <= 1; ++dr)
          for (int dc = -1; dc <= 1; ++dc) {
            const int rr = r + dr, cc = c + dc;
            if (rr < 0 || cc < 0 || rr >= m.rows || cc >= m.cols) continue;
            const double v = m.at<double>(rr, cc);
            if (!std::isnan(v)) s += v, ++k;
          }
        if (k)
          next.at<double>(r, c) = s / k;
        else
          missing = true;
      }
    m = next;
    if (!missing) return;
  }
  m.setTo(0.0, m != m);  // an image without any valid pixel: zeros
}

cv::Mat median_filter(const cv::Mat& m, int size) {
  if (size <= 1) return m.clone();
  cv::Mat out = m.clone();
  const int h = size / 2;
  if (size == 3) {  // the default: by the fixed network (it runs on every frame, on one thread)
    for (int r = 0; r < m.rows; ++r) {
      const double* rows[3] = {m.ptr<double>(std::max(r - 1, 0)), m.ptr<double>(r),
                               m.ptr<double>(std::min(r + 1, m.rows - 1))};
      for (int c = 0; c < m.cols; ++c) {
        const int cl = std::max(c - 1, 0), cr = std::min(c + 1, m.cols - 1);
        out.at<double>(r, c) = detail::median_of_9({rows[0][cl], rows[0][c], rows[0][cr], rows[1][cl], rows[1][c],
                                                    rows[1][cr], rows[2][cl], rows[2][c], rows[2][cr]});
      }
    }
    return out;
  }
  std::vector<double> v;
  v.reserve(static_cast<std::size_t>(size) * static_cast<std::size_t>(size));
  for (int r = 0; r < m.rows; ++r)
    for (int c = 0; c < m.cols; ++c) {
      v.clear();
      for (int dr = -h; dr <= h; ++dr)
        for (int dc = -h; dc <= h; ++dc) {
          const int rr = std::clamp(r + dr, 0, m.rows - 1), cc = std::clamp(c + dc, 0, m.cols - 1);
          v.push_back(m.at<double>(rr, cc));
        }
      std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
      out.at<double>(r, c) = v[v.size() / 2];
    }
  return out;
}

// Whether every binned pixel of the ignore mask (binned by 2^shift) over pixels [x0, x1] x [y0, y1] is set (set =
// true) or clear (false).
bool mask_is_all(const cv::Mat& ignore, int shift, int x0, int y0, int x1, int y1, bool set) {
  const int c1 = std::min(x1 >> shift, ignore.cols - 1), r1 = std::min(y1 >> shift, ignore.rows - 1);
  for (int r = y0 >> shift; r <= r1; ++r) {
    const std::uint8_t* m = ignore.ptr<std::uint8_t>(r);
    for (int c = x0 >> shift; c <= c1; ++c)
      if ((m[c] != 0) != set) return false;
  }
  return true;
}
bool clear_of(const cv::Mat& ignore, int shift, int x0, int y0, int x1, int y1) {
  return ignore.empty() || mask_is_all(ignore, shift, x0, y0, x1, y1, false);
}
bool all_ignored(const cv::Mat& ignore, int shift, int x0, int y0, int x1, int y1) {
  return !ignore.empty() && mask_is_all(ignore, shift, x0, y0, x1, y1, true);
}

// A mesh's values and Laplacians (estimate_background's loop) where every pixel has its four neighbours and none is
// ignored: non-finite values are written and not counted.
void sample_interior(const cv::Mat& img, int x0, int x1, int y0, int y1, int step, std::vector<float>& v,
                     std::vector<float>& d) {
  const std::size_t cap =
      static_cast<std::size_t>((x1 - x0 + step - 1) / step) * static_cast<std::size_t>((y1 - y0 + step - 1) / step);
  v.resize(cap);
  d.resize(cap);
  std::size_t nv = 0, nd = 0;
  for (int y = y0; y < y1; y += step) {
    const float* row = img.ptr<float>(y);
    const float* above = img.ptr<float>(y - 1);
    const float* below = img.ptr<float>(y + 1);
    for (int x = x0; x < x1; x += step) {
      const float c = row[x];
      // A non-finite centre makes the Laplacian non-finite too: neither is kept, as in the general loop.
      const float lap = row[x - 1] + row[x + 1] + above[x] + below[x] - 4.0f * c;
      v[nv] = c;
      nv += std::isfinite(c);
      d[nd] = lap;
      nd += std::isfinite(lap);
    }
  }
  v.resize(nv);
  d.resize(nd);
}

}  // namespace

BackgroundMap::BackgroundMap(cv::Mat level_mesh, cv::Mat rms_mesh, int width, int height, int mesh_px)
    : level_(std::move(level_mesh)), rms_(std::move(rms_mesh)), width_(width), height_(height), mesh_px_(mesh_px) {
  col_t_.resize(static_cast<std::size_t>(width_));
  for (int x = 0; x < width_; ++x) {
    const double fc = std::clamp((x + 0.5) / mesh_px_ - 0.5, 0.0, level_.cols - 1.0);
    const int c0 = std::min(static_cast<int>(fc), level_.cols - 1);
    col_t_[x] = static_cast<float>(fc - c0);
    if (runs_.empty() || runs_.back().c0 != c0) runs_.push_back({x, x, c0, std::min(c0 + 1, level_.cols - 1)});
    runs_.back().end = x + 1;
    col_run_.push_back(static_cast<int>(runs_.size()) - 1);
  }
}

double BackgroundMap::sample(const cv::Mat& mesh, double x, double y) const {
  // Mesh (r, c) has its centre at pixel ((c + 0.5) m - 0.5, (r + 0.5) m - 0.5).
  const double fc = std::clamp((x + 0.5) / mesh_px_ - 0.5, 0.0, mesh.cols - 1.0);
  const double fr = std::clamp((y + 0.5) / mesh_px_ - 0.5, 0.0, mesh.rows - 1.0);
  const int c0 = std::min(static_cast<int>(fc), mesh.cols - 1), r0 = std::min(static_cast<int>(fr), mesh.rows - 1);
  const int c1 = std::min(c0 + 1, mesh.cols - 1), r1 = std::min(r0 + 1, mesh.rows - 1);
  const double tc = fc - c0, tr = fr - r0;
  return (1 - tr) * ((1 - tc) * mesh.at<double>(r0, c0) + tc * mesh.at<double>(r0, c1)) +
         tr * ((1 - tc) * mesh.at<double>(r1, c0) + tc * mesh.at<double>(r1, c1));
}

double BackgroundMap::level(double x, double y) const {
  return sample(level_, x, y);
}
double BackgroundMap::rms(double x, double y) const {
  return sample(rms_, x, y);
}
std::pair<double, double> BackgroundMap::slope(double x, double y) const {
  // Over a whole mesh, so that the slope is the one between mesh centres wherever the pixel sits (the bilinear map's
  // own derivative jumps at every mesh centre).
  const double h = 0.5 * mesh_px_;
  return {(sample(level_, x + h, y) - sample(level_, x - h, y)) / (2.0 * h),
          (sample(level_, x, y + h) - sample(level_, x, y - h)) / (2.0 * h)};
}

BackgroundMap::RowWeights BackgroundMap::row_weights(const cv::Mat& mesh, int y) const {
  const double fr = std::clamp((y + 0.5) / mesh_px_ - 0.5, 0.0, mesh.rows - 1.0);
  const int r0 = std::min(static_cast<int>(fr), mesh.rows - 1), r1 = std::min(r0 + 1, mesh.rows - 1);
  return {r0, r1, fr - r0};
}

float BackgroundMap::interpolate_pixel(const cv::Mat& mesh, int x, int y) const {
  // interpolate_row's operations for one pixel, so that a pixel read alone is the row's value bit for bit.
  const auto [r0, r1, tr] = row_weights(mesh, y);
  const ColumnRun& run = runs_[static_cast<std::size_t>(col_run_[static_cast<std::size_t>(x)])];
  const float a0 = static_cast<float>((1 - tr) * mesh.at<double>(r0, run.c0) + tr * mesh.at<double>(r1, run.c0));
  const float a1 = static_cast<float>((1 - tr) * mesh.at<double>(r0, run.c1) + tr * mesh.at<double>(r1, run.c1));
  return a0 + col_t_[static_cast<std::size_t>(x)] * (a1 - a0);
}

STARFIX_ROW_LOOP void BackgroundMap::interpolate_row(const cv::Mat& mesh, int y, float* out) const {
  // Bilinear between mesh centres, clamped at the edges (as sample()): first along y, then along x.
  const auto [r0, r1, tr] = row_weights(mesh, y);
  const double* m0 = mesh.ptr<double>(r0);
  const double* m1 = mesh.ptr<double>(r1);
  float along_y[512];
  std::vector<float> wide;
  float* a = along_y;
  if (mesh.cols > 512) {
    wide.resize(static_cast<std::size_t>(mesh.cols));
    a = wide.data();
  }
  for (int c = 0; c < mesh.cols; ++c) a[c] = static_cast<float>((1 - tr) * m0[c] + tr * m1[c]);
  const float* __restrict t = col_t_.data();
  float* __restrict o = out;
  for (const ColumnRun& run : runs_) {
    const float a0 = a[run.c0], d = a[run.c1] - a0;
    for (int x = run.begin, end = run.end; x < end; ++x) o[x] = a0 + t[x] * d;
  }
}

cv::Mat BackgroundMap::upsample(const cv::Mat& mesh) const {
  cv::Mat out(height_, width_, CV_32F);
  for (int y = 0; y < height_; ++y) interpolate_row(mesh, y, out.ptr<float>(y));
  return out;
}

cv::Mat BackgroundMap::level_image() const {
  return upsample(level_);
}
cv::Mat BackgroundMap::rms_image() const {
  return upsample(rms_);
}

BackgroundMap estimate_background(const cv::Mat& img, const BackgroundOptions& o) {
  return estimate_background(img, cv::Mat(), 0, o);
}

BackgroundMap estimate_background(const cv::Mat& img, const cv::Mat& ignore, int shift, const BackgroundOptions& o) {
  if (img.type() != CV_32F || img.empty()) throw std::invalid_argument("estimate_background: expected a CV_32F image");
  const int bin = 1 << shift;
  if (!ignore.empty() && (ignore.type() != CV_8U || ignore.cols != (img.cols + bin - 1) / bin ||
                          ignore.rows != (img.rows + bin - 1) / bin))
    throw std::invalid_argument(
        "estimate_background: the ignore mask must be CV_8U, the image's size binned by 2^shift");
  if (o.mesh_px < 4 || o.subsample < 1) throw std::invalid_argument("estimate_background: bad mesh options");
  const int mesh_cols = std::max(1, (img.cols + o.mesh_px / 2) / o.mesh_px);
  const int mesh_rows = std::max(1, (img.rows + o.mesh_px / 2) / o.mesh_px);
  cv::Mat level(mesh_rows, mesh_cols, CV_64F), rms(mesh_rows, mesh_cols, CV_64F);
  // Mesh rows are independent: split them over the available threads.
  cv::parallel_for_(cv::Range(0, mesh_rows), [&](const cv::Range& range) {
    std::vector<float> v, d;
    for (int r = range.start; r < range.end; ++r) {
      const int y0 = r * img.rows / mesh_rows, y1 = (r + 1) * img.rows / mesh_rows;
      for (int c = 0; c < mesh_cols; ++c) {
        const int x0 = c * img.cols / mesh_cols, x1 = (c + 1) * img.cols / mesh_cols;
        v.clear();
        d.clear();
        if (x0 > 0 && y0 > 0 && x1 < img.cols && y1 < img.rows && clear_of(ignore, shift, x0 - 1, y0 - 1, x1, y1)) {
          // Most meshes: inside the image and nothing ignored within a pixel of them. The same values in the same
          // order as the general loop below, kept by a count rather than a branch.
          sample_interior(img, x0, x1, y0, y1, o.subsample, v, d);
        } else if (all_ignored(ignore, shift, x0, y0, x1 - 1, y1 - 1)) {
          // Inside the ignored region (the masked disk): no values, as the loop below would find.
        } else {
          for (int y = y0; y < y1; y += o.subsample) {
            const float* row = img.ptr<float>(y);
            const float* above = img.ptr<float>(std::max(y - 1, 0));
            const float* below = img.ptr<float>(std::min(y + 1, img.rows - 1));
            const std::uint8_t* skip = ignore.empty() ? nullptr : ignore.ptr<std::uint8_t>(y >> shift);
            const std::uint8_t* skip_above =
                ignore.empty() ? nullptr : ignore.ptr<std::uint8_t>(std::max(y - 1, 0) >> shift);
            const std::uint8_t* skip_below =
                ignore.empty() ? nullptr : ignore.ptr<std::uint8_t>(std::min(y + 1, img.rows - 1) >> shift);
            for (int x = x0; x < x1; x += o.subsample) {
              if (!std::isfinite(row[x]) || (skip && skip[x >> shift])) continue;
              v.push_back(row[x]);
              // The discrete Laplacian carries the pixel noise (x sqrt 20) but not smooth structure: on the limb
              // glow the spread of the values is the gradient's, that of the Laplacian still the noise's.
              if (y == 0 || x == 0 || y + 1 >= img.rows || x + 1 >= img.cols) continue;
              if (skip && (skip[(x - 1) >> shift] || skip[(x + 1) >> shift] || skip_above[x >> shift] ||
                           skip_below[x >> shift]))
                continue;
              const float lap = row[x - 1] + row[x + 1] + above[x] + below[x] - 4.0f * row[x];
              if (std::isfinite(lap)) d.push_back(lap);
            }
          }
        }
        level.at<double>(r, c) = clipped_stats(v, o).first;
        rms.at<double>(r, c) = clipped_stats(d, o).second / std::sqrt(20.0) * o.noise_scale;
      }
    }
  });
  fill_missing(level);
  fill_missing(rms);
  // The actual mesh size in pixels (meshes are spread evenly over the image).
  const int mesh_px = img.cols / mesh_cols;
  return BackgroundMap(median_filter(level, o.median_filter), median_filter(rms, o.median_filter), img.cols, img.rows,
                       mesh_px);
}

double binomial_noise_scale() {
  // The 5 x 5 kernel of the Laplacian applied after the binomial, by direct convolution.
  const double b[3] = {0.25, 0.5, 0.25};
  double lb[5][5] = {};
  const int L[3][3] = {{0, 1, 0}, {1, -4, 1}, {0, 1, 0}};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int u = 0; u < 3; ++u)
        for (int v = 0; v < 3; ++v) lb[i + u][j + v] += L[i][j] * b[u] * b[v];
  double sum = 0.0;
  for (const auto& row : lb)
    for (double x : row) sum += x * x;
  return 0.375 / std::sqrt(sum / 20.0);
}

}  // namespace starfix::starid
