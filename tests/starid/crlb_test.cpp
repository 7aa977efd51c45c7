#include "starfix/starid/crlb.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace starfix::starid {
namespace {

TEST(Crlb, ExactFisherSumAgreesWithMortensenClosedForm) {
  // Mortensen's closed form agrees with the phase-averaged exact bound to < 0.4 % for sigma >= 0.8 px at every
  // SNR (models.md section 7 says 0.3 %). For an undersampled PSF (sigma 0.5 px) at low SNR it is optimistic:
  // measured 3.4 % at SNR 10, 2.0 % at 20, 0.7 % at 50 (confirmed by an independent NumPy evaluation).
  for (double sigma : {0.5, 0.8, 1.0, 1.5}) {
    for (double snr : {10.0, 20.0, 50.0, 100.0, 200.0}) {
      CrlbInput in;
      in.psf_sigma_px = sigma;
      in.flux_e = flux_for_snr(snr, in);
      const double exact = crlb_x_phase_averaged(in, 8, 10);
      const double closed = crlb_x_mortensen(in);
      const double tolerance = sigma >= 0.8 || snr >= 50.0 ? 0.01 : 0.04;
      EXPECT_NEAR(closed / exact, 1.0, tolerance) << "sigma " << sigma << " snr " << snr;
      EXPECT_LE(closed / exact, 1.0 + 1e-3);  // the closed form never exceeds the exact bound here
    }
  }
}

TEST(Crlb, DesignPointV6) {
  // models.md section 7: a V = 6 star (1164 e-) on its design point (13 e- read noise) has SNR ~22 and CRLB
  // ~0.053 px.
  CrlbInput in;
  in.flux_e = 1164.0;
  in.read_noise_e = 13.0;
  EXPECT_NEAR(star_snr(in), 22.7, 0.3);
  EXPECT_NEAR(crlb_x_phase_averaged(in), 0.053, 0.003);
}

TEST(Crlb, ShotNoiseLimitIsSigmaOverSqrtN) {
  // No background, no read noise, bright star: var -> sigma_a^2 / N times a factor near 1 (pixelation).
  CrlbInput in;
  in.flux_e = 1e6;
  in.background_e = 1e-9;
  in.read_noise_e = 0.0;
  const double s = crlb_x_exact(in, 0.0, 0.0);
  EXPECT_NEAR(s, std::sqrt((0.64 + 1.0 / 12.0) / 1e6), 0.05 * s);
}

TEST(Crlb, SnrInverse) {
  CrlbInput in;
  for (double snr : {5.0, 22.0, 300.0}) {
    in.flux_e = flux_for_snr(snr, in);
    EXPECT_NEAR(star_snr(in), snr, 1e-9 * snr);
  }
}

TEST(Crlb, PhaseMatters) {
  // A star centred on a pixel is located worse than one on a pixel edge when the PSF is narrow.
  CrlbInput in;
  in.psf_sigma_px = 0.4;
  in.flux_e = 5000;
  EXPECT_GT(crlb_x_exact(in, 0.0, 0.0), crlb_x_exact(in, 0.5, 0.0));
}

}  // namespace
}  // namespace starfix::starid
