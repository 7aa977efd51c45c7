#pragma once
// The pixel-integrated Gaussian PSF, shared by the renderer (which draws it) and the centroiders (which fit it).
// E(d) = integral of the unit 1-D Gaussian of width sigma over [d - 1/2, d + 1/2], d = pixel centre - star,
// evaluated with one-sided erfc so the tails keep their relative precision.

namespace starfix {

double psf_pixel_fraction(double d_px, double sigma_px);
// dE/dd = g(d + 1/2) - g(d - 1/2), with g the Gaussian density.
double psf_pixel_fraction_dd(double d_px, double sigma_px);
// dE/dsigma.
double psf_pixel_fraction_dsigma(double d_px, double sigma_px);

}  // namespace starfix
