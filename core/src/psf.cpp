#include "starfix/core/psf.hpp"

#include <cmath>
#include <numbers>

namespace starfix {

namespace {
double gauss_pdf(double t, double sigma) {
  return std::exp(-0.5 * t * t / (sigma * sigma)) / (std::sqrt(2.0 * std::numbers::pi) * sigma);
}
}  // namespace

double psf_pixel_fraction(double d_px, double sigma_px) {
  const double k = 1.0 / (std::numbers::sqrt2 * sigma_px);
  const double a = (d_px - 0.5) * k;
  const double b = (d_px + 0.5) * k;
  if (a >= 0.0) return 0.5 * (std::erfc(a) - std::erfc(b));
  if (b <= 0.0) return 0.5 * (std::erfc(-b) - std::erfc(-a));
  return 1.0 - 0.5 * (std::erfc(-a) + std::erfc(b));
}

double psf_pixel_fraction_dd(double d_px, double sigma_px) {
  return gauss_pdf(d_px + 0.5, sigma_px) - gauss_pdf(d_px - 0.5, sigma_px);
}

double psf_pixel_fraction_dsigma(double d_px, double sigma_px) {
  // E = Phi((d + 1/2)/s) - Phi((d - 1/2)/s): dE/ds = -[(d + 1/2) g(d + 1/2) - (d - 1/2) g(d - 1/2)] / s
  return -((d_px + 0.5) * gauss_pdf(d_px + 0.5, sigma_px) - (d_px - 0.5) * gauss_pdf(d_px - 0.5, sigma_px)) / sigma_px;
}

}  // namespace starfix
