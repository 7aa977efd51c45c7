#pragma once
// The atmosphere for stellar refraction (models.md section 4): US Standard Atmosphere 1976 density, refractivity
// (Gladstone-Dale with Edlen's dispersion), the bending angle of a grazing ray by numerical integration, the
// refractive dilution and the Rayleigh + ozone extinction along the ray, the apparent height; and the estimator's
// empirical model (h_g = 57.08 - 6.441 ln R["], scale height 6.366 km).
#include <functional>
#include <utility>

namespace starfix {

// US Standard Atmosphere 1976: density (kg/m^3) at geometric altitude z (m); exponential above 86 km.
double us76_density(double z_m);

// A density and its vertical gradient at one altitude.
struct DensitySample {
  double rho_kg_m3 = 0.0;
  double drho_dz_kg_m4 = 0.0;
};
// The US76 density with its analytic gradient: hydrostatic pressure over the layer's lapse rate,
// d ln rho / dh = -(g0 M / R* + L) / T, and dh/dz = (R0 / (R0 + z))^2 for the geopotential height h.
DensitySample us76_density_and_gradient(double z_m);
// Number density of air molecules (1/m^3).
double us76_number_density(double z_m);

// Gladstone-Dale constant k(lambda) (m^3/kg), from Edlen's dispersion of standard air (15 C, 101325 Pa).
double gladstone_dale(double wavelength_um = 0.55);

// A spherically symmetric atmosphere above a local radius r0 (the Earth's radius at the tangent point).
struct RefractionAtmosphere {
  std::function<double(double z_m)> density;  // kg/m^3
  // The density with its gradient in one evaluation (the ray trace needs both at each of its steps); empty: the
  // density's central differences over 1 m (three evaluations).
  std::function<DensitySample(double z_m)> density_and_gradient;
  double k_m3_kg = 2.268e-4;
  double ozone_scale = 1.0;  // 0 turns the ozone term off
  static RefractionAtmosphere us76(double wavelength_um = 0.55);
  static RefractionAtmosphere exponential(double rho0_kg_m3, double scale_height_m, double wavelength_um = 0.55);
  double refractivity(double z_m) const { return k_m3_kg * density(z_m); }  // n - 1
  // n - 1 and dn/dz (1/m).
  std::pair<double, double> refractivity_and_gradient(double z_m) const;
};

struct GrazingRay {
  double tangent_height_m = 0.0;   // h_g, of the real (bent) ray's perigee
  double bending_rad = 0.0;        // R, total
  double apparent_height_m = 0.0;  // h_a = n_g (r0 + h_g) - r0: perigee of the straight asymptote
  double dR_dh = 0.0;              // d R / d h_g (rad/m), negative
  double transmission = 1.0;       // exp(-tau) along the ray, Rayleigh + ozone at 550 nm
};

// Ray tracing: the bending R(h_g) = -2 a int_{r_g}^inf (dn/dr)/n / sqrt(n^2 r^2 - a^2) dr, a = n_g r_g (exact for a
// spherically symmetric atmosphere), integrated with r = r_g + t^2 to remove the endpoint singularity.
GrazingRay trace_grazing_ray(const RefractionAtmosphere& atm, double tangent_height_m, double r0_m);

// Refractive dilution of a star seen at distance L_m from the tangent point: phi = 1 / (1 + L |dR/dh|).
inline double refractive_dilution(const GrazingRay& ray, double L_m) {
  return 1.0 / (1.0 + L_m * -ray.dR_dh);
}

// The estimator's model (the paper's empirical fit for 20-50 km): h_g[km] = 57.08 - 6.441 ln R["], and the
// apparent height h_a = h_g + R sqrt(H (r0 + h_g) / (2 pi)) with H = 6.366 km.
struct RefractionFitModel {
  double a_km = 57.08;
  double b_km = 6.441;
  double scale_height_m = 6366.0;
  double tangent_height_m(double R_rad) const;
  double bending_rad(double h_g_m) const;
  double apparent_height_m(double R_rad, double r0_m) const;
};

}  // namespace starfix
