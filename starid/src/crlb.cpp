#include "starfix/starid/crlb.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <numbers>

#include "starfix/core/psf.hpp"

namespace starfix::starid {

namespace {
// d E(i - x0) / d x0 = -dE/dd
double dE_dx0(double d, double sigma) {
  return -psf_pixel_fraction_dd(d, sigma);
}
}  // namespace

double crlb_x_exact(const CrlbInput& in, double fx, double fy, int r) {
  Eigen::Matrix4d I = Eigen::Matrix4d::Zero();
  const double beta = in.read_noise_e * in.read_noise_e;
  for (int j = -r; j <= r; ++j) {
    const double ey = psf_pixel_fraction(j - fy, in.psf_sigma_px), dey = dE_dx0(j - fy, in.psf_sigma_px);
    for (int i = -r; i <= r; ++i) {
      const double ex = psf_pixel_fraction(i - fx, in.psf_sigma_px), dex = dE_dx0(i - fx, in.psf_sigma_px);
      const double lambda = in.flux_e * ex * ey + in.background_e;
      const Eigen::Vector4d d(in.flux_e * dex * ey, in.flux_e * ex * dey, ex * ey, 1.0);
      I += d * d.transpose() / (lambda + beta);
    }
  }
  return std::sqrt(I.inverse()(0, 0));
}

double crlb_x_phase_averaged(const CrlbInput& in, int n, int r) {
  double var = 0.0;
  for (int a = 0; a < n; ++a)
    for (int b = 0; b < n; ++b) {
      const double fx = (a + 0.5) / n - 0.5, fy = (b + 0.5) / n - 0.5;
      const double s = crlb_x_exact(in, fx, fy, r);
      var += s * s;
    }
  return std::sqrt(var / (n * n));
}

double crlb_x_mortensen(const CrlbInput& in) {
  const double sa2 = in.psf_sigma_px * in.psf_sigma_px + 1.0 / 12.0;
  const double beta = in.background_e + in.read_noise_e * in.read_noise_e;
  const double tau = 2.0 * std::numbers::pi * sa2 * beta / in.flux_e;
  // int_0^1 ln t / (1 + t/tau) dt by Gauss-Legendre on t = u^2 (removes the log singularity's slope).
  double integral = 0.0;
  const int n = 2000;
  for (int k = 0; k < n; ++k) {
    const double u = (k + 0.5) / n, t = u * u;
    integral += std::log(t) / (1.0 + t / tau) * 2.0 * u / n;
  }
  return std::sqrt(sa2 / in.flux_e / (1.0 + integral));
}

double star_snr(const CrlbInput& in) {
  const double beta = in.background_e + in.read_noise_e * in.read_noise_e;
  const double area = 4.0 * std::numbers::pi * in.psf_sigma_px * in.psf_sigma_px;
  return in.flux_e / std::sqrt(in.flux_e + area * beta);
}

double flux_for_snr(double snr, const CrlbInput& in) {
  const double beta = in.background_e + in.read_noise_e * in.read_noise_e;
  const double a = 4.0 * std::numbers::pi * in.psf_sigma_px * in.psf_sigma_px * beta;
  const double s2 = snr * snr;
  return 0.5 * (s2 + std::sqrt(s2 * s2 + 4.0 * s2 * a));
}

}  // namespace starfix::starid
