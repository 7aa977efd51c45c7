#include "starfix/starid/centroid.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

#include "starfix/core/linalg.hpp"
#include "starfix/core/psf.hpp"

namespace starfix::starid {

namespace {

// A square window of pixels around a centre pixel, clipped to the image, with background and noise.
struct Window {
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;  // inclusive bounds
  double b = 0.0;                      // background level (DN)
  double rms = 0.0;                    // background noise (DN)
};

// The brightest pixel within +-1 px of (x, y): the window centre for every algorithm.
std::pair<int, int> brightest_near(const cv::Mat& img, int x, int y) {
  int bx = std::clamp(x, 0, img.cols - 1), by = std::clamp(y, 0, img.rows - 1);
  float best = img.at<float>(by, bx);
  for (int dy = -1; dy <= 1; ++dy)
    for (int dx = -1; dx <= 1; ++dx) {
      const int xx = x + dx, yy = y + dy;
      if (xx < 0 || yy < 0 || xx >= img.cols || yy >= img.rows) continue;
      if (img.at<float>(yy, xx) > best) best = img.at<float>(yy, xx), bx = xx, by = yy;
    }
  return {bx, by};
}

Window window_at(const cv::Mat& img, const BackgroundMap& bg, int cx, int cy, int size) {
  const int h = size / 2;
  Window w;
  w.x0 = std::max(0, cx - h);
  w.y0 = std::max(0, cy - h);
  w.x1 = std::min(img.cols - 1, cx + h);
  w.y1 = std::min(img.rows - 1, cy + h);
  w.b = bg.level(cx, cy);
  w.rms = bg.rms(cx, cy);
  return w;
}

// Variance of a pixel holding star_dn above the background: background noise, the star's shot noise and its
// PRNU (a fixed pattern, but random from star to star). The floor keeps weights finite on noise-free images.
double pixel_var(const Window& w, double star_dn, double gain, double prnu = 0.0) {
  const double s = std::max(0.0, star_dn);
  return std::max(w.rms * w.rms + gain * s + prnu * prnu * s * s, 1e-6);
}

// Centre of gravity over a window, optionally with a threshold subtracted and pixels below it ignored.
CentroidResult cog(const cv::Mat& img, const Window& w, double threshold, double gain, double prnu) {
  CentroidResult r;
  double s = 0, sx = 0, sy = 0;
  for (int y = w.y0; y <= w.y1; ++y)
    for (int x = w.x0; x <= w.x1; ++x) {
      const double v = img.at<float>(y, x) - w.b - threshold;
      if (threshold > 0.0 && v <= 0.0) continue;
      s += v;
      sx += v * x;
      sy += v * y;
    }
  if (!(s > 0.0)) return r;
  r.x = sx / s;
  r.y = sy / s;
  // First-order propagation: d xbar / d I_k = (x_k - xbar) / S.
  double vxx = 0, vyy = 0, vxy = 0, vs = 0, flux = 0;
  for (int y = w.y0; y <= w.y1; ++y)
    for (int x = w.x0; x <= w.x1; ++x) {
      const double star = img.at<float>(y, x) - w.b;
      if (threshold > 0.0 && star - threshold <= 0.0) continue;
      const double var = pixel_var(w, star, gain, prnu);
      vxx += (x - r.x) * (x - r.x) * var;
      vyy += (y - r.y) * (y - r.y) * var;
      vxy += (x - r.x) * (y - r.y) * var;
      vs += var;
      flux += star;
    }
  r.cov << vxx, vxy, vxy, vyy;
  r.cov /= s * s;
  r.flux_dn = flux;
  r.snr = flux / std::sqrt(vs);
  r.background_dn = w.b;
  r.ok = true;
  return r;
}

class CogCentroider final : public Centroider {
 public:
  // fixed_size: cog3/cog5/cog7 keep their window; cog and tcog take window_px when given.
  CogCentroider(const CentroidOptions& o, int size, bool fixed_size, bool thresholded, std::string name)
      : o_(o),
        size_(!fixed_size && o.window_px > 0 ? o.window_px : size),
        thresholded_(thresholded),
        name_(std::move(name)) {}
  CentroidResult measure(const cv::Mat& img, const BackgroundMap& bg, int x0, int y0) const override {
    const auto [cx, cy] = brightest_near(img, x0, y0);
    const Window w = window_at(img, bg, cx, cy, size_);
    return cog(img, w, thresholded_ ? o_.threshold_sigma * w.rms : 0.0, o_.gain_dn_per_e, o_.prnu);
  }
  std::string name() const override { return name_; }

 private:
  CentroidOptions o_;
  int size_;
  bool thresholded_;
  std::string name_;
};

// The window side: the configured one, else an odd side covering +- sigmas PSF widths.
int window_size(const CentroidOptions& o, double sigmas) {
  return o.window_px > 0 ? o.window_px : 2 * static_cast<int>(std::ceil(sigmas * o.psf_sigma_px)) + 1;
}

// SExtractor's windowed position: Gaussian weights of the PSF width around the current estimate,
// x <- x + 2 sum w I (x_i - x) / sum w I, until it stops moving.
class IwcCentroider final : public Centroider {
 public:
  explicit IwcCentroider(const CentroidOptions& o) : o_(o), size_(window_size(o, 4.0)) {}
  CentroidResult measure(const cv::Mat& img, const BackgroundMap& bg, int x0, int y0) const override {
    const auto [cx, cy] = brightest_near(img, x0, y0);
    const Window w = window_at(img, bg, cx, cy, size_);
    CentroidResult r = cog(img, window_at(img, bg, cx, cy, 3), 0.0, o_.gain_dn_per_e, o_.prnu);
    if (!r.ok) return r;
    const double inv2s2 = 1.0 / (2.0 * o_.psf_sigma_px * o_.psf_sigma_px);
    double swi = 0;
    for (int it = 0; it < o_.max_iterations; ++it) {
      double sx = 0, sy = 0;
      swi = 0;
      for (int y = w.y0; y <= w.y1; ++y)
        for (int x = w.x0; x <= w.x1; ++x) {
          const double v = img.at<float>(y, x) - w.b;
          const double wt = std::exp(-((x - r.x) * (x - r.x) + (y - r.y) * (y - r.y)) * inv2s2);
          swi += wt * v;
          sx += wt * v * (x - r.x);
          sy += wt * v * (y - r.y);
        }
      if (!(swi > 0.0)) return CentroidResult{};
      const double dx = 2.0 * sx / swi, dy = 2.0 * sy / swi;
      r.x += dx;
      r.y += dy;
      r.iterations = it + 1;
      if (std::hypot(dx, dy) < 1e-7) break;
      if (std::abs(r.x - cx) > size_ / 2 || std::abs(r.y - cy) > size_ / 2) return CentroidResult{};
    }
    // Linearised error of the fixed point sum w I (x_i - x) = 0: dx = sum w dI (x_i - x) / D_x with
    // D_x = sum w I (1 - (x_i - x)^2 / s^2). SExtractor's ERRX2WIN takes D_x = sum w I / 2, exact only when the
    // star's image is as wide as the window; the pixel-integrated PSF is wider (sigma^2 + 1/12), which made the
    // reported variance ~13 % too small.
    double vxx = 0, vyy = 0, vxy = 0, dxx = 0, dyy = 0;
    const double inv_s2 = 2.0 * inv2s2;
    for (int y = w.y0; y <= w.y1; ++y)
      for (int x = w.x0; x <= w.x1; ++x) {
        const double v = img.at<float>(y, x) - w.b;
        const double wt = std::exp(-((x - r.x) * (x - r.x) + (y - r.y) * (y - r.y)) * inv2s2);
        const double var = pixel_var(w, v, o_.gain_dn_per_e, o_.prnu);
        vxx += wt * wt * var * (x - r.x) * (x - r.x);
        vyy += wt * wt * var * (y - r.y) * (y - r.y);
        vxy += wt * wt * var * (x - r.x) * (y - r.y);
        dxx += wt * v * (1.0 - (x - r.x) * (x - r.x) * inv_s2);
        dyy += wt * v * (1.0 - (y - r.y) * (y - r.y) * inv_s2);
      }
    // A noisy, faint star can leave D near zero: fall back to the ERRX2WIN form there.
    if (!(dxx > 0.25 * swi)) dxx = 0.5 * swi;
    if (!(dyy > 0.25 * swi)) dyy = 0.5 * swi;
    r.cov << vxx / (dxx * dxx), vxy / (dxx * dyy), vxy / (dxx * dyy), vyy / (dyy * dyy);
    return r;
  }
  std::string name() const override { return "iwc"; }

 private:
  CentroidOptions o_;
  int size_;
};

// The pixel fractions E(d), -dE/dd (= dE/dx0) and dE/dsigma of n consecutive pixels whose first centre is d0 from
// the star, from the n + 1 pixel edges (each edge's erfc and density computed once, one-sided as in core/psf).
void psf_axis(double d0, int n, double sigma, double* e, double* de_dx0, double* de_ds) {
  constexpr int kMaxEdges = 65;
  double cdf_tail[kMaxEdges], pdf[kMaxEdges], t[kMaxEdges];
  const double k = 1.0 / (std::sqrt(2.0) * sigma);
  const double norm = 1.0 / (std::sqrt(2.0 * M_PI) * sigma);
  for (int i = 0; i <= n; ++i) {
    t[i] = d0 + i - 0.5;                                // edge position relative to the star
    cdf_tail[i] = 0.5 * std::erfc(std::abs(t[i]) * k);  // mass beyond |t| on its side
    pdf[i] = norm * std::exp(-t[i] * t[i] * k * k);
  }
  for (int i = 0; i < n; ++i) {
    const double a = t[i], b = t[i + 1];
    if (a >= 0.0)
      e[i] = cdf_tail[i] - cdf_tail[i + 1];
    else if (b <= 0.0)
      e[i] = cdf_tail[i + 1] - cdf_tail[i];
    else
      e[i] = 1.0 - cdf_tail[i] - cdf_tail[i + 1];
    de_dx0[i] = -(pdf[i + 1] - pdf[i]);
    if (de_ds) de_ds[i] = -(b * pdf[i + 1] - a * pdf[i]) / sigma;
  }
}

// What a Gaussian fit takes for the background under the star: a level b; a plane b + g_x (i - c_x) + g_y (j - c_y)
// about the window's centre pixel c; or that plane and a curvature k u^2 / 2 along the background's slope (u the
// pixel's offset from c along the map's gradient direction): the limb glow, which falls exponentially with height.
enum class BackgroundModel { kLevel, kPlane, kGlow };

// Weighted least squares of lambda_ij = F E(i - x) E(j - y) + background (and sigma when free) by
// Levenberg-Marquardt, with weights 1/(rms^2 + gain * model star DN), re-evaluated from the model at every
// step (the Poisson ML weighting: its solution is where J^T W r = 0, the score, with W the solution's own weights).
// A step is judged by chi^2 under the weights it was computed with: the objective it minimises. chi^2 with each
// point's own weights is another function, minimal elsewhere (lower model, lower variance), and judged by it the
// steps towards the score's root were refused near the end (10.5 iterations a star, stopping up to 2.7e-3 px short).
// The covariance is the inverse Fisher matrix at the solution. Parameters: x, y, F, b, then the plane's slopes
// (DN/px) and the glow's curvature (DN/px^2) where the model has them, then sigma when FreeSigma; fixed-size
// matrices keep the per-pixel work in registers.
template <bool FreeSigma, BackgroundModel Bg>
struct GaussFit {
  static constexpr bool kHasPlane = Bg != BackgroundModel::kLevel;
  static constexpr bool kHasCurvature = Bg == BackgroundModel::kGlow;
  static constexpr int NP = 4 + (kHasPlane ? 2 : 0) + (kHasCurvature ? 1 : 0) + (FreeSigma ? 1 : 0);
  static constexpr int kSigma = NP - 1, kSlope = 4, kCurvature = 6;
  using Vec = Eigen::Matrix<double, NP, 1>;
  using Mat = Eigen::Matrix<double, NP, NP>;
  static constexpr int kMax = 64;  // the largest window side

  // (u_x, u_y): the unit direction of the curvature (the glow model only).
  GaussFit(const cv::Mat& image, const Window& window, int c_x, int c_y, const CentroidOptions& options,
           double u_x = 0.0, double u_y = 1.0)
      : img(image), w(window), cx(c_x), cy(c_y), o(options), ux(u_x), uy(u_y) {}

  const cv::Mat& img;
  const Window& w;
  int cx, cy;
  const CentroidOptions& o;
  double ux, uy;
  int nx = w.x1 - w.x0 + 1, ny = w.y1 - w.y0 + 1;
  double ex[kMax], ey[kMax], dex[kMax], dey[kMax], dsx[kMax], dsy[kMax];

  double sigma(const Vec& q) const {
    if constexpr (FreeSigma) return q(kSigma);
    return o.psf_sigma_px;
  }
  double weight(double star) const {
    const double sp = std::max(0.0, star);
    return 1.0 / std::max(w.rms * w.rms + o.gain_dn_per_e * sp + o.prnu * o.prnu * sp * sp, 1e-6);
  }
  // The curvature term's coefficient at pixel (i, j): u^2 / 2.
  double half_u2(int i, int j) const {
    const double u = ux * (w.x0 + i - cx) + uy * (w.y0 + j - cy);
    return 0.5 * u * u;
  }
  double background(const Vec& q, int i, int j) const {
    double b = q(3);
    if constexpr (kHasPlane) b += q(kSlope) * (w.x0 + i - cx) + q(kSlope + 1) * (w.y0 + j - cy);
    if constexpr (kHasCurvature) b += q(kCurvature) * half_u2(i, j);
    return b;
  }
  // The pixel fractions of both axes at q; then jacobian() is that of pixel (i, j).
  void evaluate_psf(const Vec& q) {
    psf_axis(w.x0 - q(0), nx, sigma(q), ex, dex, FreeSigma ? dsx : nullptr);
    psf_axis(w.y0 - q(1), ny, sigma(q), ey, dey, FreeSigma ? dsy : nullptr);
  }
  Vec jacobian(const Vec& q, int i, int j) const {
    Vec J;
    J(0) = q(2) * dex[i] * ey[j];
    J(1) = q(2) * ex[i] * dey[j];
    J(2) = ex[i] * ey[j];
    J(3) = 1.0;
    if constexpr (kHasPlane) J(kSlope) = w.x0 + i - cx, J(kSlope + 1) = w.y0 + j - cy;
    if constexpr (kHasCurvature) J(kCurvature) = half_u2(i, j);
    if constexpr (FreeSigma) J(kSigma) = q(2) * (dsx[i] * ey[j] + ex[i] * dsy[j]);
    return J;
  }
  // chi^2 at a point under its own weights and under the weights of the point before it (the step's objective).
  struct Chi2 {
    double own = 0.0, previous = 0.0;
  };
  // Normal equations at q with q's own weights, which go to wt_new; wt_old: the previous point's (may be wt_new).
  Chi2 normal_equations(const Vec& q, Mat& A, Vec& g, const double* wt_old, double* wt_new) {
    evaluate_psf(q);
    A.setZero();
    g.setZero();
    Chi2 chi2;
    for (int j = 0; j < ny; ++j) {
      const float* row = img.ptr<float>(w.y0 + j) + w.x0;
      for (int i = 0; i < nx; ++i) {
        const int k = j * nx + i;
        const double old = wt_old[k];
        wt_new[k] = 0.0;
        if (row[i] >= o.saturation_dn) continue;  // a clipped pixel carries no position information we can model
        const double star = q(2) * ex[i] * ey[j];
        const double wt = weight(star), r = row[i] - (star + background(q, i, j));
        wt_new[k] = wt;
        const Vec J = jacobian(q, i, j);
        const Vec wJ = wt * J;
        A.noalias() += wJ * J.transpose();
        g += r * wJ;
        chi2.own += wt * r * r;
        chi2.previous += old * r * r;
      }
    }
    return chi2;
  }

  struct Solution {
    Vec p;
    Mat cov;  // the inverse Fisher matrix at p
    int iterations = 0;
  };
  Solution solve(Vec p) {
    Mat JtWJ, A2;
    Vec JtWr, g2;
    double wt_p[kMax * kMax], wt_q[kMax * kMax];  // the weights at p, at the trial point q
    std::fill_n(wt_p, nx * ny, 0.0);
    double lambda = 1e-3;
    double chi2 = normal_equations(p, JtWJ, JtWr, wt_p, wt_p).own;
    int it = 0;
    for (; it < o.max_iterations; ++it) {
      Mat A = JtWJ;
      A.diagonal() *= 1.0 + lambda;
      const Vec step = solve_symmetric(A, JtWr);
      Vec q = p + step;
      if constexpr (FreeSigma) q(kSigma) = std::clamp(q(kSigma), 0.2, 10.0);
      const Chi2 chi2_q = normal_equations(q, A2, g2, wt_p, wt_q);
      // Converged when the position moves by < 1e-6 px (far below any CRLB) or chi^2 stops changing.
      const bool tiny = std::abs(step(0)) < 1e-6 && std::abs(step(1)) < 1e-6;
      if (chi2_q.previous <= chi2 * (1.0 + 1e-12)) {
        const bool flat = chi2 - chi2_q.previous < 1e-10 * chi2;
        p = q;
        chi2 = chi2_q.own;
        JtWJ = A2;
        JtWr = g2;
        std::copy_n(wt_q, nx * ny, wt_p);
        lambda = std::max(lambda * 0.1, 1e-9);
        if (tiny || flat) break;
      } else {
        lambda *= 10.0;
        if (tiny || lambda > 1e8) break;
      }
    }
    return {p, inverse_symmetric(JtWJ), it + 1};
  }

  // A level fit's position error, to first order, where the background has the slopes (s_x, s_y) DN/px instead:
  // (J^T W J)^-1 J^T W s, the plane's part projected onto the fitted parameters. Needs evaluate_psf(p) first.
  Eigen::Vector2d slope_bias(const Vec& p, const Mat& cov, double s_x, double s_y) const {
    Vec proj = Vec::Zero();
    for (int j = 0; j < ny; ++j) {
      const float* row = img.ptr<float>(w.y0 + j) + w.x0;
      for (int i = 0; i < nx; ++i) {
        if (row[i] >= o.saturation_dn) continue;
        const double slope = s_x * (w.x0 + i - cx) + s_y * (w.y0 + j - cy);
        proj += weight(p(2) * ex[i] * ey[j]) * slope * jacobian(p, i, j);
      }
    }
    return (cov * proj).template head<2>();
  }

  // Photon transfer on the star's own pixels (residual variance against the model), for cameras of unknown gain.
  // Each squared residual is divided by 1 - h (h: the pixel's leverage in the fit), which makes it an unbiased
  // estimate of the pixel's variance; the bright central pixels have the most leverage.
  void photon_transfer(const Vec& p, const Mat& cov, CentroidResult& res) {
    evaluate_psf(p);
    for (int j = 0; j < ny; ++j) {
      const float* row = img.ptr<float>(w.y0 + j) + w.x0;
      for (int i = 0; i < nx; ++i) {
        if (row[i] >= o.saturation_dn) continue;
        const double star = p(2) * ex[i] * ey[j], r = row[i] - (star + background(p, i, j));
        const double sp = std::max(0.0, star);
        const Vec J = jacobian(p, i, j);
        const double h = weight(star) * J.dot(cov * J);
        if (h >= 0.95) continue;  // a pixel the fit passes through tells nothing of its noise
        res.excess_var_dot_model += (r * r / (1.0 - h) - w.rms * w.rms) * sp;
        res.model_squared += sp * sp;
      }
    }
  }
};

// The background level at the centre pixel from the ring of the window's nominal border (half side h; the image's
// edge and saturated pixels left out): a least-squares plane through the ring, fitted again without the pixels
// more than 4 rms above it (a neighbour, or a star off the window's centre, on part of the ring). The star's own
// light there is ~1e-3 of its flux at the default 3.5-sigma window. fallback where too few ring pixels are left.
double ring_level(const cv::Mat& img, const Window& w, int cx, int cy, int h, double saturation_dn, double fallback) {
  struct Pixel {
    double dx, dy, v;
  };
  std::array<Pixel, 8 * 32> ring;  // up to 8 h pixels, h < 32
  std::size_t n = 0;
  for (int y = w.y0; y <= w.y1; ++y)
    for (int x = w.x0; x <= w.x1; ++x) {
      if (std::abs(x - cx) != h && std::abs(y - cy) != h) continue;
      const float v = img.at<float>(y, x);
      if (v < saturation_dn && n < ring.size()) ring[n++] = {double(x - cx), double(y - cy), double(v)};
    }
  Eigen::Vector3d plane(fallback, 0.0, 0.0);
  for (int pass = 0; pass < 2; ++pass) {
    Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
    Eigen::Vector3d g = Eigen::Vector3d::Zero();
    for (std::size_t k = 0; k < n; ++k) {
      const Eigen::Vector3d J(1.0, ring[k].dx, ring[k].dy);
      if (pass == 1 && ring[k].v - plane.dot(J) > 4.0 * w.rms) continue;
      A += J * J.transpose();
      g += J * ring[k].v;
    }
    // A window clipped to a corner keeps two sides of its ring: still a plane.
    if (!(std::abs(A.determinant()) > 1e-9)) return pass == 0 ? fallback : plane(0);
    plane = A.inverse() * g;
  }
  return plane(0);
}

// The Gaussian fit of a star on one of the background models. A level is the better estimator on a flat sky (a
// plane's two slopes cost ~3 % of the position sigma in a 7 x 7 window), but on a sloped background (the limb glow)
// a level fit's position is pulled up the slope, and under a plane the glow's curvature, odd about a star off the
// window's centre pixel, moves it by an amount the star's sub-pixel phase sets: the same in every frame of a star at
// that phase. Choice::kAuto fits the level, or the glow model where the background map's slope at the star would
// bias a level fit by more than CentroidOptions::plane_bias_sigma. That bias is computed at the fit's start: the
// decision comes from the map (hundreds of pixels), so it selects nothing on the star's own noise, and a star under
// the glow is fitted once.
template <bool FreeSigma>
class GaussFitCentroider final : public Centroider {
 public:
  enum class Choice { kLevel, kPlane, kGlow, kAuto };
  GaussFitCentroider(const CentroidOptions& o, Choice c, std::string name)
      : o_(o), size_(window_size(o, 3.5)), choice_(c), name_(std::move(name)) {}

  CentroidResult measure(const cv::Mat& img, const BackgroundMap& bg, int x0, int y0) const override {
    const auto [cx, cy] = brightest_near(img, x0, y0);
    const Window w = window_at(img, bg, cx, cy, size_);
    if (w.x1 - w.x0 + 1 > Level::kMax || w.y1 - w.y0 + 1 > Level::kMax) return CentroidResult{};
    // The start's level is the window's own border: under a glow that falls by e in ~14 px the map's bilinear
    // level between 32-px mesh centres can sit tens of e- above the sky at the star, enough to leave the start's
    // centre of gravity no flux.
    const double level = ring_level(img, w, cx, cy, size_ / 2, o_.saturation_dn, w.b);
    Window w3 = window_at(img, bg, cx, cy, 3);
    w3.b = level;
    const CentroidResult start = cog(img, w3, 0.0, o_.gain_dn_per_e, o_.prnu);
    if (!start.ok) return CentroidResult{};
    double f0 = 0.0;
    int unsaturated = 0;
    for (int y = w.y0; y <= w.y1; ++y)
      for (int x = w.x0; x <= w.x1; ++x) {
        f0 += img.at<float>(y, x) - level;
        unsaturated += img.at<float>(y, x) < o_.saturation_dn;
      }
    typename Level::Vec p;
    p(0) = start.x;
    p(1) = start.y;
    p(2) = std::max(f0, 1.0);
    p(3) = level;
    if constexpr (FreeSigma) p(Level::kSigma) = o_.psf_sigma_px;
    const auto [s_x, s_y] = bg.slope(cx, cy);
    const Star f{img, w, cx, cy, p, s_x, s_y, unsaturated};
    switch (choice_) {
      case Choice::kLevel:
        return fit<BackgroundModel::kLevel>(f);
      case Choice::kPlane:
        return fit<BackgroundModel::kPlane>(f);
      case Choice::kGlow:
        return fit<BackgroundModel::kGlow>(f);
      case Choice::kAuto:
        break;
    }
    return level_fit_biased(f) ? fit<BackgroundModel::kGlow>(f) : fit<BackgroundModel::kLevel>(f);
  }
  std::string name() const override { return name_; }

 private:
  using Level = GaussFit<FreeSigma, BackgroundModel::kLevel>;
  // What every fit of one star starts from: its window, the level model's start, the map's slopes at the star.
  struct Star {
    const cv::Mat& img;
    const Window& w;
    int cx, cy;
    typename Level::Vec start;
    double s_x, s_y;
    int unsaturated;
  };

  // Whether the map's slope would bias a level fit by more than plane_bias_sigma (Mahalanobis), to first order at
  // the start: (J^T W J)^-1 J^T W s there.
  bool level_fit_biased(const Star& f) const {
    if (f.s_x == 0.0 && f.s_y == 0.0) return false;
    Level fit{f.img, f.w, f.cx, f.cy, o_};
    typename Level::Mat A;
    typename Level::Vec g;
    double wt[Level::kMax * Level::kMax];
    std::fill_n(wt, fit.nx * fit.ny, 0.0);
    fit.normal_equations(f.start, A, g, wt, wt);
    const typename Level::Mat cov = inverse_symmetric(A);
    if (!cov.allFinite()) return false;
    const Eigen::Vector2d bias = fit.slope_bias(f.start, cov, f.s_x, f.s_y);
    const Eigen::Matrix2d cov_xy = cov.template topLeftCorner<2, 2>();
    return bias.dot(cov_xy.inverse() * bias) > o_.plane_bias_sigma * o_.plane_bias_sigma;
  }

  // The fit on background model Bg from the start, the slopes from the map and no curvature; the curvature runs
  // along the map's gradient (y where the map is flat).
  template <BackgroundModel Bg>
  CentroidResult fit(const Star& f) const {
    using Fit = GaussFit<FreeSigma, Bg>;
    typename Fit::Vec p;
    p.template head<4>() = f.start.template head<4>();
    if constexpr (Fit::kHasPlane) p(Fit::kSlope) = f.s_x, p(Fit::kSlope + 1) = f.s_y;
    if constexpr (Fit::kHasCurvature) p(Fit::kCurvature) = 0.0;
    if constexpr (FreeSigma) p(Fit::kSigma) = f.start(Level::kSigma);
    const double slope = std::hypot(f.s_x, f.s_y);
    const double u_x = slope > 0.0 ? f.s_x / slope : 0.0, u_y = slope > 0.0 ? f.s_y / slope : 1.0;
    Fit fit{f.img, f.w, f.cx, f.cy, o_, u_x, u_y};
    CentroidResult res = result(fit, fit.solve(p), f.cx, f.cy, f.unsaturated);
    res.fitted_plane = Fit::kHasPlane;
    return res;
  }

  template <typename Fit>
  CentroidResult result(Fit& fit, const typename Fit::Solution& sol, int cx, int cy, int unsaturated) const {
    CentroidResult res;
    const auto& p = sol.p;
    if (!(p(2) > 0.0) || std::abs(p(0) - cx) > size_ / 2.0 || std::abs(p(1) - cy) > size_ / 2.0) return res;
    if (unsaturated < Fit::NP + 4) return res;  // too few pixels left to fit
    const typename Fit::Mat& cov = sol.cov;
    res.ok = cov.allFinite();
    res.x = p(0);
    res.y = p(1);
    res.flux_dn = p(2);
    res.background_dn = p(3);
    res.cov = cov.template topLeftCorner<2, 2>();
    res.snr = p(2) / std::sqrt(cov(2, 2));
    res.fitted_sigma_px = fit.sigma(p);
    res.iterations = sol.iterations;
    if (o_.photon_transfer) fit.photon_transfer(p, cov, res);
    return res;
  }

  CentroidOptions o_;
  int size_;
  Choice choice_;
  std::string name_;
};

}  // namespace

std::vector<std::string> centroider_names() {
  return {"cog",   "cog3",        "cog5",        "cog7",       "tcog",      "iwc",
          "gauss", "gauss_level", "gauss_plane", "gauss_glow", "gauss_free"};
}

std::unique_ptr<Centroider> make_centroider(const std::string& name, const CentroidOptions& o) {
  if (name == "cog") return std::make_unique<CogCentroider>(o, 5, false, false, name);
  if (name == "cog3") return std::make_unique<CogCentroider>(o, 3, true, false, name);
  if (name == "cog5") return std::make_unique<CogCentroider>(o, 5, true, false, name);
  if (name == "cog7") return std::make_unique<CogCentroider>(o, 7, true, false, name);
  if (name == "tcog") return std::make_unique<CogCentroider>(o, 7, false, true, name);
  if (name == "iwc") return std::make_unique<IwcCentroider>(o);
  using Fixed = GaussFitCentroider<false>;
  using Free = GaussFitCentroider<true>;
  if (name == "gauss") return std::make_unique<Fixed>(o, Fixed::Choice::kAuto, name);
  if (name == "gauss_level") return std::make_unique<Fixed>(o, Fixed::Choice::kLevel, name);
  if (name == "gauss_plane") return std::make_unique<Fixed>(o, Fixed::Choice::kPlane, name);
  if (name == "gauss_glow") return std::make_unique<Fixed>(o, Fixed::Choice::kGlow, name);
  if (name == "gauss_free") return std::make_unique<Free>(o, Free::Choice::kAuto, name);
  std::string list;
  for (const auto& n : centroider_names()) list += (list.empty() ? "" : ", ") + n;
  throw std::invalid_argument("unknown centroid algorithm '" + name + "' (known: " + list + ")");
}

}  // namespace starfix::starid
