#include "starfix/core/atmosphere.hpp"

#include <array>
#include <cmath>
#include <numbers>

#include "starfix/core/units.hpp"

namespace starfix {

namespace {

constexpr double kR0Geopotential = 6356766.0;    // m, US76 effective Earth radius for geopotential height
constexpr double kG0MOverR = 0.0341631947;       // g0 M / R* in K/m
constexpr double kMOverR = 0.0289644 / 8.31432;  // M / R*, kg K / J
constexpr double kBoltzmann = 1.380649e-23;

struct Layer {
  double h_base_m, t_base_k, lapse_k_m, p_base_pa;
};
// US76 layers in geopotential height.
constexpr std::array<Layer, 7> kLayers{{{0.0, 288.15, -0.0065, 101325.0},
                                        {11000.0, 216.65, 0.0, 22632.06},
                                        {20000.0, 216.65, 0.001, 5474.889},
                                        {32000.0, 228.65, 0.0028, 868.0187},
                                        {47000.0, 270.65, 0.0, 110.9063},
                                        {51000.0, 270.65, -0.0028, 66.93887},
                                        {71000.0, 214.65, -0.002, 3.956420}}};

// Temperature, pressure and the index of the layer at geopotential height h.
int layer_state(double h, double& T, double& P) {
  int i = 0;
  while (i + 1 < static_cast<int>(kLayers.size()) && h >= kLayers[i + 1].h_base_m) ++i;
  const Layer& L = kLayers[i];
  const double dh = h - L.h_base_m;
  T = L.t_base_k + L.lapse_k_m * dh;
  P = L.lapse_k_m == 0.0 ? L.p_base_pa * std::exp(-kG0MOverR * dh / L.t_base_k)
                         : L.p_base_pa * std::pow(L.t_base_k / T, kG0MOverR / L.lapse_k_m);
  return i;
}

void temperature_pressure(double z_m, double& T, double& P) {
  layer_state(kR0Geopotential * z_m / (kR0Geopotential + z_m), T, P);
}

// Ozone number density: a Gaussian layer peaking at 22 km holding 300 Dobson units (8.07e22 molecules/m^2).
double ozone_number_density(double z_m) {
  constexpr double kColumn = 8.07e22, kPeak = 22000.0, kWidth = 6000.0;
  return kColumn / (std::sqrt(2.0 * std::numbers::pi) * kWidth) * std::exp(-0.5 * std::pow((z_m - kPeak) / kWidth, 2));
}

constexpr double kRayleighCrossSection = 4.53e-31;  // m^2 per molecule at 550 nm (vertical tau 0.097)
constexpr double kOzoneCrossSection = 2.0e-25;      // m^2, Chappuis band averaged over 400-700 nm (peak 4.7e-25)

constexpr double kTop = 86000.0;  // the top of the tabulated layers

// Above them: exponential with the scale height at the top (refraction there is < 0.1").
struct Exosphere {
  double rho_top, inv_scale_height_m;
};
const Exosphere& exosphere() {
  static const Exosphere e = [] {
    double T = 0.0, P = 0.0;
    temperature_pressure(kTop, T, P);
    const double rho_top = P * kMOverR / T;
    temperature_pressure(kTop - 1000.0, T, P);
    return Exosphere{rho_top, std::log(P * kMOverR / T / rho_top) / 1000.0};
  }();
  return e;
}

}  // namespace

double us76_density(double z_m) {
  if (z_m > kTop) return exosphere().rho_top * std::exp(-(z_m - kTop) * exosphere().inv_scale_height_m);
  double T = 0.0, P = 0.0;
  temperature_pressure(std::max(z_m, -5000.0), T, P);
  return P * kMOverR / T;
}

DensitySample us76_density_and_gradient(double z_m) {
  if (z_m > kTop) {
    const double rho = us76_density(z_m);
    return {rho, -rho * exosphere().inv_scale_height_m};
  }
  if (z_m < -5000.0) return {us76_density(z_m), 0.0};  // held at the bottom of the model
  const double s = kR0Geopotential / (kR0Geopotential + z_m);
  double T = 0.0, P = 0.0;
  const int i = layer_state(z_m * s, T, P);
  const double rho = P * kMOverR / T;
  return {rho, -rho * (kG0MOverR + kLayers[i].lapse_k_m) / T * s * s};
}

double us76_number_density(double z_m) {
  if (z_m > 86000.0) return us76_density(z_m) / (0.0289644 / 6.02214076e23);
  double T = 0.0, P = 0.0;
  temperature_pressure(std::max(z_m, -5000.0), T, P);
  return P / (kBoltzmann * T);
}

double gladstone_dale(double wavelength_um) {
  const double s2 = 1.0 / (wavelength_um * wavelength_um);
  const double n_minus_1 = 1e-8 * (8342.54 + 2406147.0 / (130.0 - s2) + 15998.0 / (38.9 - s2));
  return n_minus_1 / 1.2250;  // standard air density at 15 C, 101325 Pa
}

RefractionAtmosphere RefractionAtmosphere::us76(double wavelength_um) {
  RefractionAtmosphere a;
  a.density = us76_density;
  a.density_and_gradient = us76_density_and_gradient;
  a.k_m3_kg = gladstone_dale(wavelength_um);
  return a;
}

std::pair<double, double> RefractionAtmosphere::refractivity_and_gradient(double z_m) const {
  if (density_and_gradient) {
    const DensitySample d = density_and_gradient(z_m);
    return {k_m3_kg * d.rho_kg_m3, k_m3_kg * d.drho_dz_kg_m4};
  }
  constexpr double dz = 1.0;
  return {refractivity(z_m), (refractivity(z_m + dz) - refractivity(z_m - dz)) / (2.0 * dz)};
}

RefractionAtmosphere RefractionAtmosphere::exponential(double rho0, double H, double wavelength_um) {
  RefractionAtmosphere a;
  a.density = [rho0, H](double z) { return rho0 * std::exp(-z / H); };
  a.density_and_gradient = [rho0, H](double z) {
    const double rho = rho0 * std::exp(-z / H);
    return DensitySample{rho, -rho / H};
  };
  a.k_m3_kg = gladstone_dale(wavelength_um);
  a.ozone_scale = 0.0;
  return a;
}

namespace {

// Bending and (with_column) column integrals for one tangent height (without the derivative).
void integrate(const RefractionAtmosphere& atm, double h_g, double r0, bool with_column, double& R, double& tau,
               double& n_g) {
  const double r_g = r0 + h_g;
  n_g = 1.0 + atm.refractivity(h_g);
  const double a = n_g * r_g;
  // r = r_g + t^2, t in [0, sqrt(150 km)]: midpoint rule on a graded grid (denser near the perigee).
  constexpr int kSteps = 3000;
  const double t_max = std::sqrt(150000.0);
  R = 0.0;
  tau = 0.0;
  for (int i = 0; i < kSteps; ++i) {
    const double u = (i + 0.5) / kSteps;
    const double t = t_max * u * u;  // grading: t = t_max u^2
    const double dt = t_max * 2.0 * u / kSteps;
    const double r = r_g + t * t;
    const double z = r - r0;
    const auto [n_minus_1, dn_dr] = atm.refractivity_and_gradient(z);
    const double n = 1.0 + n_minus_1;
    // n^2 r^2 - a^2 = (n r - a)(n r + a) with n r - a = (n - n_g) r + n_g t^2 (no cancellation near the
    // perigee), and dr = 2 t dt, so the 1/t of the integrand cancels analytically.
    const double nr_minus_a = (n - n_g) * r + n_g * t * t;
    if (nr_minus_a <= 0.0) continue;
    const double sq = std::sqrt(nr_minus_a * (n * r + a));
    R += -2.0 * a * dn_dr / n / sq * 2.0 * t * dt;
    if (!with_column) continue;
    // Column along the ray (straight-line geometry): 2 int N r / sqrt(r^2 - r_g^2) dr, r^2 - r_g^2 = t^2 (r + r_g).
    const double column =
        us76_number_density(z) * kRayleighCrossSection + atm.ozone_scale * ozone_number_density(z) * kOzoneCrossSection;
    tau += 2.0 * column * r / std::sqrt(r + r_g) * 2.0 * dt;
  }
}

}  // namespace

GrazingRay trace_grazing_ray(const RefractionAtmosphere& atm, double h_g, double r0) {
  GrazingRay g;
  g.tangent_height_m = h_g;
  double tau = 0.0, n_g = 1.0;
  integrate(atm, h_g, r0, true, g.bending_rad, tau, n_g);
  g.apparent_height_m = n_g * (r0 + h_g) - r0;
  g.transmission = std::exp(-tau);
  constexpr double dh = 50.0;
  double Rp = 0.0, Rm = 0.0, tp = 0.0, np = 0.0;
  integrate(atm, h_g + dh, r0, false, Rp, tp, np);  // the bending alone: its derivative is all that is wanted
  integrate(atm, h_g - dh, r0, false, Rm, tp, np);
  g.dR_dh = (Rp - Rm) / (2.0 * dh);
  return g;
}

double RefractionFitModel::tangent_height_m(double R_rad) const {
  return 1000.0 * (a_km - b_km * std::log(R_rad * kArcsecPerRad));
}
double RefractionFitModel::bending_rad(double h_g_m) const {
  return std::exp((a_km - h_g_m / 1000.0) / b_km) / kArcsecPerRad;
}
double RefractionFitModel::apparent_height_m(double R_rad, double r0_m) const {
  const double h_g = tangent_height_m(R_rad);
  return h_g + R_rad * std::sqrt(scale_height_m * (r0_m + h_g) / (2.0 * std::numbers::pi));
}

}  // namespace starfix
