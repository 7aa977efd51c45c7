#pragma once
// The Cramer-Rao lower bound on the position of a pixel-integrated Gaussian star (models.md section 7).
// Pixel model (electrons): lambda_ij = N E_x(i) E_y(j) + b; noise: Poisson with the read noise as extra Poisson
// variance, var_ij = lambda_ij + sigma_r^2. Parameters (x0, y0, N, b).

namespace starfix::starid {

struct CrlbInput {
  double flux_e = 1000.0;      // N
  double background_e = 12.5;  // b per pixel (dark, sky)
  double read_noise_e = 5.0;   // sigma_r (extra Poisson variance sigma_r^2; add quantisation/DSNU here if present)
  double psf_sigma_px = 0.8;
};

// Exact Fisher sum over a (2r+1)^2 window for a star at sub-pixel phase (fx, fy) in [-0.5, 0.5]: sqrt((I^-1)_00).
double crlb_x_exact(const CrlbInput& in, double fx, double fy, int radius_px = 8);
// The same averaged over sub-pixel phase (n x n grid): the root of the mean variance.
double crlb_x_phase_averaged(const CrlbInput& in, int n_phase = 8, int radius_px = 8);
// Mortensen et al. (2010) closed form: var = (s_a^2 / N) [1 + int_0^1 ln t / (1 + t/tau) dt]^-1,
// s_a^2 = sigma^2 + 1/12, tau = 2 pi s_a^2 beta / N, beta = b + sigma_r^2.
double crlb_x_mortensen(const CrlbInput& in);

// SNR = N / sqrt(N + 4 pi sigma^2 beta) (the noise of an optimal aperture), and its inverse for N.
double star_snr(const CrlbInput& in);
double flux_for_snr(double snr, const CrlbInput& in);

}  // namespace starfix::starid
