#pragma once
// Star images on the detector: photometry (V magnitude -> photo-electrons) and the pixel-integrated Gaussian PSF.
// A star at (x0, y0) with N electrons puts N * E(i - x0) * E(j - y0) into pixel (i, j), with E from
// core/psf.hpp (psf_pixel_fraction).
#include <vector>

#include "starfix/core/psf.hpp"
#include "starfix/core/sensor_config.hpp"

namespace starfix::render {

// The sensor's photometry (core/sensor_config.hpp), where the renderer and the pipeline both find it.
using starfix::electrons_from_vmag;

// Half-width (px) of the square stamp that holds all but ~1e-12 of a star's flux.
int stamp_radius_px(double sigma_px);

// One point-like source to rasterise: position (pixel convention), electrons, and its motion during the exposure
// (the source moves uniformly from (x - dx/2, y - dy/2) to (x + dx/2, y + dy/2)).
struct StarSpot {
  double x_px = 0.0;
  double y_px = 0.0;
  double flux_e = 0.0;
  double dx_px = 0.0;
  double dy_px = 0.0;
};

// Replaces each smeared spot by sub-steps along its track (flux shared equally; sub-step spacing <= sigma/4),
// so every rasteriser integrates the moving PSF the same way.
std::vector<StarSpot> expand_smear(const std::vector<StarSpot>& spots, double sigma_px);

}  // namespace starfix::render
