#include "sky_quantile.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <mutex>
#include <tuple>

#include "random.hpp"

namespace starfix::render::detail {

namespace {
constexpr double kInvSqrt2 = 0.70710678118654752440;
constexpr double kInvSqrt2Pi = 0.39894228040143267794;
}  // namespace

SkyQuantile::SkyQuantile(double dark_mean_e, double gain_dn_per_e, double read_dn)
    : gain_(gain_dn_per_e),
      read_(read_dn),
      sigma_(std::sqrt(gain_dn_per_e * gain_dn_per_e * dark_mean_e + read_dn * read_dn)) {
  max_error_ = std::numeric_limits<double>::infinity();
  // Above the one-normal range the pixels' dark charge is not exact Poisson anyway, and the table would be wide.
  if (!(read_dn > 0.0) || !(gain_dn_per_e > 0.0) || !(dark_mean_e >= 0.0) || dark_mean_e >= kOneNormalPoissonMin)
    return;
  // Poisson(dark) while a term matters: past the mode the terms fall geometrically, and what is left below 1e-25
  // is far under the smallest tail the table holds (2^-41 x kTolerance ~ 5e-22).
  double p = std::exp(-dark_mean_e);
  pmf_.push_back(p);
  for (int k = 1; k <= dark_mean_e || p > 1e-25; ++k) {
    p *= dark_mean_e / k;
    pmf_.push_back(p);
  }

  // The quantiles at the cells' ends, each half from the median outwards (each the start of the next search):
  // node s of octave o is at w = 2^-(o+2) (1 + s/32), s = 0 .. 32, the octave's s = 32 the previous one's s = 0.
  constexpr int kNodes = kSkyCellsPerOctave + 1;
  cells_.assign(4 * 2 * kSkyCellsPerHalf + 4, 0.0);
  offset_ = (32 - reinterpret_cast<std::uintptr_t>(cells_.data()) % 32) % 32 / sizeof(double);
  double* out = cells_.data() + offset_;
  double worst = 0.0;
  for (int half = 0; half < 2; ++half) {
    const bool upper = half == 1;
    // Each search starts from the last node, stepped by its slope dx/dw to this node's w.
    double previous_x = 0.0, previous_w = 0.0, previous_dxdw = 0.0;
    std::vector<double> x(kNodes), slope(kNodes);
    for (int o = 0; o < kSkyOctaves; ++o) {
      const double scale = std::ldexp(1.0, -(o + 2));  // the octave's lower end
      for (int s = kNodes - 1; s >= 0; --s) {
        if (o > 0 && s == kNodes - 1) {  // the previous octave's first node
          x[static_cast<std::size_t>(s)] = x[0];
          slope[static_cast<std::size_t>(s)] = slope[0] * 0.5;  // dx/dt scales with the cell's width in w
          continue;
        }
        const double w = scale * (1.0 + s / double{kSkyCellsPerOctave});
        const double start = previous_w > 0.0 ? previous_x + (w - previous_w) * previous_dxdw : gain_ * dark_mean_e;
        const double xs = quantile(w, upper, start);
        // dx/dt = (dw/dt) dx/dw, with dw/dt the cell's width and dx/dw = +-1 / density.
        const double dxdw = (upper ? -1.0 : 1.0) / density(xs);
        previous_x = xs, previous_w = w, previous_dxdw = dxdw;
        x[static_cast<std::size_t>(s)] = xs;
        slope[static_cast<std::size_t>(s)] = scale / kSkyCellsPerOctave * dxdw;
      }
      for (int s = 0; s < kSkyCellsPerOctave; ++s) {
        const auto a = static_cast<std::size_t>(s), b = a + 1;
        double* c = out + 4 * (static_cast<std::size_t>(half) * kSkyCellsPerHalf +
                               static_cast<std::size_t>(o) * kSkyCellsPerOctave + a);
        c[0] = x[a];
        c[1] = slope[a];
        c[2] = 3.0 * (x[b] - x[a]) - 2.0 * slope[a] - slope[b];
        c[3] = 2.0 * (x[a] - x[b]) + slope[a] + slope[b];
        // The cubic's largest error is near the cell's middle (it vanishes at both ends with its slope).
        const double t = 0.5, mid = c[0] + t * (c[1] + t * (c[2] + t * c[3]));
        const double w_mid = scale * (1.0 + (s + 0.5) / kSkyCellsPerOctave);
        worst = std::max(worst, std::abs(tail(mid, upper) - w_mid) / w_mid);
      }
    }
  }
  max_error_ = worst;
}

double SkyQuantile::tail(double x, bool upper) const {
  double sum = 0.0;
  const double sign = upper ? kInvSqrt2 : -kInvSqrt2;
  for (std::size_t k = 0; k < pmf_.size(); ++k)
    sum += pmf_[k] * std::erfc(sign * (x - gain_ * static_cast<double>(k)) / read_);
  return 0.5 * sum;
}

double SkyQuantile::density(double x) const {
  double sum = 0.0;
  for (std::size_t k = 0; k < pmf_.size(); ++k) {
    const double y = (x - gain_ * static_cast<double>(k)) / read_;
    sum += pmf_[k] * std::exp(-0.5 * y * y);
  }
  return sum * kInvSqrt2Pi / read_;
}

// The x whose lower (upper) tail probability is w, from a start close to it: Newton's steps on log tail(x) = log w
// (the tails are nearly exponential in x^2 there, which the log makes nearly linear) to 1e-12 of w; where they do
// not get there, bisection inside a bracket.
double SkyQuantile::quantile(double w, bool upper, double start) const {
  const double out = upper ? 1.0 : -1.0;  // outwards: down for the lower half, up for the upper one
  const double log_w = std::log(w);
  double x = start;
  for (int i = 0; i < 20; ++i) {
    const double tx = tail(x, upper), h = std::log(tx) - log_w;
    if (std::abs(h) < 1e-12) return x;
    const double d = density(x);
    const double next = x + h * tx / (out * d);  // d log tail / dx = -out density / tail
    if (!std::isfinite(next)) break;
    x = next;
  }
  // Bisection: `inner` keeps tail >= w, `outer` tail < w.
  auto beyond = [&](double v) { return tail(v, upper) < w; };
  double inner = start, outer = start;
  if (beyond(start)) {
    for (double step = 0.25 * sigma_; beyond(inner); step *= 2.0) {
      outer = inner;
      inner -= out * step;
    }
  } else {
    for (double step = 0.25 * sigma_; !beyond(outer); step *= 2.0) {
      inner = outer;
      outer += out * step;
    }
  }
  for (int i = 0; i < 200 && std::abs(outer - inner) > 2e-15 * (std::abs(inner) + sigma_); ++i) {
    const double mid = 0.5 * (inner + outer);
    (beyond(mid) ? outer : inner) = mid;
  }
  return 0.5 * (inner + outer);
}

std::shared_ptr<const SkyQuantile> SkyQuantile::shared(double dark_mean_e, double gain_dn_per_e, double read_dn) {
  static std::mutex mutex;
  static std::map<std::tuple<double, double, double>, std::shared_ptr<const SkyQuantile>> tables;
  const std::lock_guard lock(mutex);
  auto& table = tables[{dark_mean_e, gain_dn_per_e, read_dn}];
  if (!table) table = std::make_shared<const SkyQuantile>(dark_mean_e, gain_dn_per_e, read_dn);
  return table->verified() ? table : nullptr;
}

}  // namespace starfix::render::detail
