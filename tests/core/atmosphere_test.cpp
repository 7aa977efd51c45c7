#include "starfix/core/atmosphere.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "starfix/core/units.hpp"

namespace starfix {
namespace {

constexpr double kR0 = 6371000.0;

TEST(Atmosphere, Us76DensityTable) {
  // US Standard Atmosphere 1976 published densities (kg/m^3) at geometric altitudes.
  EXPECT_NEAR(us76_density(0.0), 1.2250, 1e-4);
  EXPECT_NEAR(us76_density(11000.0) / 0.36480, 1.0, 2e-3);
  EXPECT_NEAR(us76_density(20000.0) / 0.088910, 1.0, 2e-3);
  EXPECT_NEAR(us76_density(32000.0) / 0.013555, 1.0, 3e-3);
  EXPECT_NEAR(us76_density(50000.0) / 1.0269e-3, 1.0, 3e-3);
  EXPECT_NEAR(us76_density(80000.0) / 1.8458e-5, 1.0, 5e-3);
  EXPECT_LT(us76_density(100000.0), us76_density(86000.0));
}

TEST(Atmosphere, Us76GradientIsTheDensitysDerivative) {
  // Against Richardson-extrapolated central differences (error O(h^4)) inside every layer and above 86 km.
  auto numeric = [](double z) {
    auto d = [z](double h) { return (us76_density(z + h) - us76_density(z - h)) / (2.0 * h); };
    return (4.0 * d(5.0) - d(10.0)) / 3.0;
  };
  for (const double z :
       {-3000.0, 0.0, 5000.0, 15000.0, 25000.0, 40000.0, 49000.0, 60000.0, 75000.0, 84000.0, 95000.0, 120000.0}) {
    const DensitySample s = us76_density_and_gradient(z);
    EXPECT_NEAR(s.rho_kg_m3 / us76_density(z), 1.0, 1e-14) << z;
    EXPECT_NEAR(s.drho_dz_kg_m4 / numeric(z), 1.0, 1e-7) << z;
  }
  EXPECT_EQ(us76_density_and_gradient(-6000.0).drho_dz_kg_m4, 0.0);  // held at the model's bottom
}

TEST(Atmosphere, EdlenRefractivity) {
  // Standard air at 550 nm: n - 1 = 2.778e-4.
  EXPECT_NEAR(gladstone_dale(0.55) * 1.225, 2.778e-4, 0.002e-4);
  EXPECT_GT(gladstone_dale(0.45), gladstone_dale(0.65));  // normal dispersion
}

TEST(Atmosphere, RayTracingMatchesTheExponentialClosedForm) {
  // Exponential atmosphere: R = k rho_g sqrt(2 pi r_g / H) to first order in (n - 1) and H / r.
  const double rho0 = 1.225, H = 7000.0;
  const auto atm = RefractionAtmosphere::exponential(rho0, H);
  for (double h : {20e3, 30e3, 40e3}) {
    const GrazingRay g = trace_grazing_ray(atm, h, kR0);
    const double closed = atm.k_m3_kg * rho0 * std::exp(-h / H) * std::sqrt(2.0 * std::numbers::pi * (kR0 + h) / H);
    EXPECT_NEAR(g.bending_rad / closed, 1.0, 0.01) << h;
    // dR/dh = -R / H for an exponential atmosphere; Rayleigh depth sigma N_g sqrt(2 pi r_g H) (ozone off).
    EXPECT_NEAR(g.dR_dh / (-g.bending_rad / H), 1.0, 0.01) << h;
    // Bouguer: h_a - h_g = (n_g - 1)(r0 + h_g).
    EXPECT_NEAR(g.apparent_height_m - h, atm.refractivity(h) * (kR0 + h), 1e-3);
  }
}

TEST(Atmosphere, Us76BendingMatchesPublishedValues) {
  // models.md section 4: 330" at 20 km, 148" at 25, 67" at 30, 14.1" at 40, 3.34" at 50 km (within 2 %).
  const auto atm = RefractionAtmosphere::us76();
  const std::pair<double, double> published[] = {
      {20e3, 330.0}, {25e3, 148.0}, {30e3, 67.0}, {40e3, 14.1}, {50e3, 3.34}};
  for (const auto& [h, R] : published) {
    EXPECT_NEAR(trace_grazing_ray(atm, h, kR0).bending_rad / kArcsec / R, 1.0, 0.02) << h;
  }
}

TEST(Atmosphere, DilutionMatchesANumericalDerivative) {
  const auto atm = RefractionAtmosphere::us76();
  for (double h : {22e3, 28e3, 35e3}) {
    const GrazingRay g = trace_grazing_ray(atm, h, kR0);
    const double numeric =
        (trace_grazing_ray(atm, h + 500.0, kR0).bending_rad - trace_grazing_ray(atm, h - 500.0, kR0).bending_rad) /
        1000.0;
    EXPECT_NEAR(g.dR_dh / numeric, 1.0, 0.01);
    EXPECT_NEAR(refractive_dilution(g, 3.0e6), 1.0 / (1.0 + 3.0e6 * -numeric), 0.01);
  }
  // models.md: dilution ~0.6 at 20 km, ~0.8 at 25 km, ~0.9 at 30 km (L ~ 3000 km).
  EXPECT_NEAR(refractive_dilution(trace_grazing_ray(atm, 20e3, kR0), 3.0e6), 0.61, 0.05);
  EXPECT_NEAR(refractive_dilution(trace_grazing_ray(atm, 30e3, kR0), 3.0e6), 0.89, 0.05);
}

TEST(Atmosphere, RayleighDepthOfTheGrazingPath) {
  // Rayleigh only (ozone off): tau = sigma N_g sqrt(2 pi r_g H_local), models.md: 0.42 at 20 km, 0.09 at 30 km.
  auto atm = RefractionAtmosphere::us76();
  atm.ozone_scale = 0.0;
  EXPECT_NEAR(-std::log(trace_grazing_ray(atm, 20e3, kR0).transmission), 0.42, 0.06);
  EXPECT_NEAR(-std::log(trace_grazing_ray(atm, 30e3, kR0).transmission), 0.09, 0.015);
  // Ozone adds absorption near its 22 km peak.
  EXPECT_LT(trace_grazing_ray(RefractionAtmosphere::us76(), 25e3, kR0).transmission,
            trace_grazing_ray(atm, 25e3, kR0).transmission);
}

TEST(Atmosphere, FitModelIsItsPublishedForm) {
  const RefractionFitModel fit;
  EXPECT_NEAR(fit.tangent_height_m(148.0 * kArcsec), 1000.0 * (57.08 - 6.441 * std::log(148.0)), 1e-6);
  for (double h : {20e3, 30e3, 45e3}) EXPECT_NEAR(fit.tangent_height_m(fit.bending_rad(h)), h, 1e-6);
  // h_a - h_g = R sqrt(H (r0 + h) / 2 pi): 0.39 m per arcsec at H = 6.366 km.
  const double R = 100.0 * kArcsec;
  EXPECT_NEAR((fit.apparent_height_m(R, kR0) - fit.tangent_height_m(R)) / 100.0, 0.39, 0.01);
  // Against the ray-traced truth, within 3 km over 20-50 km (the model error the filter must live with).
  const auto atm = RefractionAtmosphere::us76();
  for (double h = 20e3; h <= 50e3; h += 5e3) {
    EXPECT_NEAR(fit.tangent_height_m(trace_grazing_ray(atm, h, kR0).bending_rad), h, 3000.0) << h;
  }
}

}  // namespace
}  // namespace starfix
