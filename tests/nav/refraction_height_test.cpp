// The apparent-height observation: at the true position with the ray-traced R its geometric side equals the
// ray tracer's h_a (the same geometry from the other end), H_r matches finite differences of z, and dz/dR is the
// lever arm L plus the model's slope (models.md: sigma(h_a) ~ (H/R + L) sigma_R). The predicted R (what the filter
// fuses against) is the ray tracer's R at the true position, and its derivatives match finite differences.
#include "starfix/nav/refraction_height.hpp"

#include <gtest/gtest.h>

#include <numbers>

#include "starfix/core/earth.hpp"

namespace starfix::nav {
namespace {

struct Scene {
  Vec3 r_s;
  Mat3 C_e_i;
  Vec3 u_star;  // whose straight line grazes ~28 km
};

Scene scene() {
  Scene s;
  s.C_e_i = dcm_from_rotvec(Vec3(0.0, 0.0, 0.3));
  s.r_s = Vec3(0.2, 0.5, 0.84).normalized() * (wgs84::kA + 1.2e6);
  // Dip below the horizontal to a 28 km straight-line tangent height on the local sphere, then refine on WGS84.
  const Vec3 up = s.r_s.normalized(), side = up.unitOrthogonal();
  auto dir = [&](double dip) { return Vec3(std::cos(dip) * side - std::sin(dip) * up); };
  double lo = 0.0, hi = 0.8;
  for (int i = 0; i < 80; ++i) {
    const double mid = 0.5 * (lo + hi);
    (tangent_point(s.r_s, dir(mid), s.C_e_i).height_m > 28e3 ? lo : hi) = mid;
  }
  s.u_star = dir(0.5 * (lo + hi));
  return s;
}

TEST(ApparentHeight, GeometricSideIsTheRayTracersApparentHeight) {
  const Scene s = scene();
  const auto table = RefractionTable::us76();  // the truth and the model from one table, traced once
  const RefractedStar rs = refract_star(s.r_s, s.u_star, s.C_e_i, *table);
  ASSERT_TRUE(rs.grazing && rs.visible);
  const RayTracedHeightModel exact(table);
  const HeightMeasurement m = apparent_height_measurement(s.r_s, s.C_e_i, {s.u_star, rs.bending_rad, 1e-6}, exact, 0.0);
  EXPECT_NEAR(m.h_a_geometric_m, rs.apparent_height_m, 2.0);
  EXPECT_NEAR(m.z_m, 0.0, 3.0);  // the ray-traced model has no model error
  // The paper's fit differs by its model error (docs/refraction.md table: tens to hundreds of metres).
  const HeightMeasurement fit =
      apparent_height_measurement(s.r_s, s.C_e_i, {s.u_star, rs.bending_rad, 1e-6}, FittedHeightModel(), 0.0);
  EXPECT_GT(std::abs(fit.z_m), 5.0);
  EXPECT_LT(std::abs(fit.z_m), 400.0);
}

TEST(ApparentHeight, JacobianMatchesFiniteDifferences) {
  const Scene s = scene();
  const FittedHeightModel model;
  const RefractionObservation obs{s.u_star, 60.0 * std::numbers::pi / 180.0 / 3600.0, 1e-6};
  const HeightMeasurement m = apparent_height_measurement(s.r_s, s.C_e_i, obs, model, 0.0);
  for (int j = 0; j < 3; ++j) {
    Vec3 d = Vec3::Zero();
    d(j) = 200.0;
    const double zp = apparent_height_measurement(s.r_s + d, s.C_e_i, obs, model, 0.0).z_m;
    const double zm = apparent_height_measurement(s.r_s - d, s.C_e_i, obs, model, 0.0).z_m;
    EXPECT_NEAR(m.H_r(j), (zp - zm) / 400.0, 2e-3) << "axis " << j;
  }
  EXPECT_NEAR(m.H_r.norm(), 1.0, 1e-12);
}

TEST(ApparentHeight, SensitivityToRIsTheLeverArmPlusTheModelSlope) {
  const Scene s = scene();
  const double R = 60.0 * std::numbers::pi / 180.0 / 3600.0;
  const RefractionFitModel fit;
  const HeightMeasurement m =
      apparent_height_measurement(s.r_s, s.C_e_i, {s.u_star, R, 1e-6}, FittedHeightModel(), 0.0);
  const TangentPoint tp = tangent_point(s.r_s, raised_direction(s.r_s, s.u_star, R), s.C_e_i);
  const double dh_model =
      (fit.apparent_height_m(R * 1.001, tp.local_radius_m) - fit.apparent_height_m(R * 0.999, tp.local_radius_m)) /
      (0.002 * R);
  EXPECT_NEAR(m.dz_dR_m, tp.s_m - dh_model, 0.01 * tp.s_m);
}

TEST(PredictedRefraction, RayTracedModelPredictsTheRayTracersBending) {
  const Scene s = scene();
  const auto table = RefractionTable::us76();
  const RefractedStar rs = refract_star(s.r_s, s.u_star, s.C_e_i, *table);
  ASSERT_TRUE(rs.grazing && rs.visible);
  const RefractionPrediction p = predict_refraction(s.r_s, s.C_e_i, s.u_star, RayTracedHeightModel(table), 0.0);
  ASSERT_TRUE(p.valid);
  constexpr double arcsec = std::numbers::pi / 180.0 / 3600.0;
  EXPECT_NEAR(p.R_rad / arcsec, rs.bending_rad / arcsec, 0.01 * rs.bending_rad / arcsec);
  EXPECT_NEAR(p.h_g_model_m, rs.tangent_height_m, 50.0);
  // The fit's root differs by its model error: its h_g within a few hundred metres, and the same sign of R.
  const RefractionPrediction fit = predict_refraction(s.r_s, s.C_e_i, s.u_star, FittedHeightModel(), 0.0);
  ASSERT_TRUE(fit.valid);
  EXPECT_NEAR(fit.h_g_model_m, rs.tangent_height_m, 500.0);
}

TEST(PredictedRefraction, DerivativesMatchFiniteDifferences) {
  const Scene s = scene();
  const FittedHeightModel model;
  const RefractionPrediction p = predict_refraction(s.r_s, s.C_e_i, s.u_star, model, 30.0);
  ASSERT_TRUE(p.valid);
  for (int j = 0; j < 3; ++j) {
    Vec3 d = Vec3::Zero();
    d(j) = 100.0;
    const double Rp = predict_refraction(s.r_s + d, s.C_e_i, s.u_star, model, 30.0).R_rad;
    const double Rm = predict_refraction(s.r_s - d, s.C_e_i, s.u_star, model, 30.0).R_rad;
    EXPECT_NEAR(p.dR_dr(j), (Rp - Rm) / 200.0, 1e-3 * p.dR_dr.norm()) << "axis " << j;
  }
  const double Rb = predict_refraction(s.r_s, s.C_e_i, s.u_star, model, 40.0).R_rad;
  const double Ra = predict_refraction(s.r_s, s.C_e_i, s.u_star, model, 20.0).R_rad;
  EXPECT_NEAR(p.dR_dbias, (Rb - Ra) / 20.0, 1e-3 * std::abs(p.dR_dbias));
  // f' is the height-domain sensitivity at the same R: the lever arm plus the fit's slope.
  const HeightMeasurement m = apparent_height_measurement(s.r_s, s.C_e_i, {s.u_star, p.R_rad, 1e-6}, model, 0.0);
  EXPECT_NEAR(p.df_dR_m, m.dz_dR_m, 1e-4 * m.dz_dR_m);
  EXPECT_NEAR(m.z_m - 30.0, 0.0, 1e-3);  // at the root the height residual is the bias
}

TEST(PredictedRefraction, AStarWhoseLineHitsTheEarthHasNoPrediction) {
  const Scene s = scene();
  const Vec3 down = -s.r_s.normalized();
  EXPECT_FALSE(predict_refraction(s.r_s, s.C_e_i, down, FittedHeightModel(), 0.0).valid);
}

}  // namespace
}  // namespace starfix::nav
