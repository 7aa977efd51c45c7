// The truth trajectory: the solved burnout meets its targets, the free flight conserves the J2 energy, the ideal
// IMU increments reproduce the attitude and the trajectory's velocity, windows hold a limb-pointing attitude.
#include "starfix/nav/trajectory.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <numbers>

#include "starfix/core/limb.hpp"

namespace starfix::nav {
namespace {

const CameraModel& camera() {
  static const CameraModel c{CameraConfig{}};
  return c;
}

const Trajectory& paper_trajectory() {
  static const Trajectory tr = generate_trajectory(TrajectorySpec::paper(), camera());
  return tr;
}

TEST(Trajectory, BurnoutSolutionMeetsTheRangeAndReentryTargets) {
  const Trajectory& tr = paper_trajectory();
  EXPECT_NEAR(tr.burnout.range_km, 10000.0, 5.0);
  EXPECT_NEAR(tr.burnout.end_altitude_km, 100.0, 1.0);
  // A lofted shot (models.md section 9): apogee well above the minimum-energy 1300 km, out of the air by ~100 s.
  EXPECT_GT(tr.burnout.apogee_km, 1800.0);
  EXPECT_GT(tr.burnout.altitude_at_100s_km, 60.0);
  EXPECT_LT(tr.burnout.altitude_at_100s_km, 140.0);
  // Free flight stays above the atmosphere until the end.
  for (std::size_t k = tr.index(180.0); k < tr.samples.size(); k += 200)
    EXPECT_GT(tr.samples[k].r_i.norm() - wgs84::kA, 90e3) << tr.samples[k].t;
}

TEST(Trajectory, FreeFlightConservesEnergyInTheRotatingJ2Field) {
  // J2 about a pole is axially symmetric: the energy 1/2 v^2 + U(r) is conserved in i (U: J2 potential).
  const Trajectory& tr = paper_trajectory();
  const GravityModel& g = tr.gravity;
  auto energy = [&](const TruthSample& s) {
    const double r = s.r_i.norm(), z = g.pole_i.dot(s.r_i) / r;
    const double U = -g.mu / r * (1.0 - g.j2 * std::pow(g.r_e_m / r, 2) * (1.5 * z * z - 0.5));
    return 0.5 * s.v_i.squaredNorm() + U;
  };
  const double e0 = energy(tr.at(200.0));
  EXPECT_NEAR(energy(tr.at(1500.0)), e0, 1e-6 * std::abs(e0));
  EXPECT_NEAR(energy(tr.at(2700.0)), e0, 1e-6 * std::abs(e0));
}

TEST(Trajectory, IncrementsReproduceAttitudeAndVelocity) {
  const Trajectory& tr = paper_trajectory();
  Mat3 C = tr.samples[0].q_i_b.toRotationMatrix();
  Vec3 v = tr.samples[0].v_i;
  for (std::size_t k = 1; k < tr.samples.size(); ++k) {
    const auto& inc = tr.increments[k];
    const Vec3 r_mid = 0.5 * (tr.samples[k - 1].r_i + tr.samples[k].r_i);
    // Velocity from the body increments (small-step rotation correction) plus gravity at the midpoint.
    v += C * (inc.dv_b + 0.5 * inc.dtheta_b.cross(inc.dv_b)) + tr.gravity.acceleration(r_mid) * tr.dt;
    C = C * dcm_from_rotvec(inc.dtheta_b);
  }
  EXPECT_LT(rotation_angle_between(quat_from_dcm(C), tr.samples.back().q_i_b), 1e-9);
  EXPECT_LT((v - tr.samples.back().v_i).norm(), 0.05);
}

TEST(Trajectory, WindowsHoldTheLimbPointingAttitude) {
  const Trajectory& tr = paper_trajectory();
  ASSERT_EQ(tr.window_q_i_s.size(), 6u);
  for (std::size_t w = 0; w < 6; ++w) {
    const auto& win = tr.spec.windows[w];
    const Quat q_start = tr.at(win.start_s).q_i_b, q_end = tr.at(win.end_s).q_i_b;
    EXPECT_LT(rotation_angle_between(q_start, q_end), 1e-12);
    EXPECT_LT(tr.at(win.start_s + 5.0).w_ib_b.norm(), 1e-12);
    // The ray limb_offset_px below the centre grazes the Earth at the chosen tangent height at mid-window.
    const double alpha = std::atan(win.limb_offset_px / camera().focal_px());
    const Vec3 u = tr.window_q_i_s[w] * Vec3(0.0, std::sin(alpha), std::cos(alpha));
    const auto& mid = tr.at(0.5 * (win.start_s + win.end_s));
    const double h = tangent_point(mid.r_i, u, tr.C_e_i(mid.t)).height_m;
    EXPECT_NEAR(h, win.tangent_height_km * 1e3, 2e3) << "window " << w + 1;
  }
}

TEST(Trajectory, AzimuthSearchTakesTheBestScoredView) {
  // The target: the view of window 1 pointed 36 deg left of its nominal azimuth. Scored by the angle to that view's
  // boresight, the search over +-90 deg must find it.
  TrajectorySpec aimed = TrajectorySpec::paper();
  aimed.windows.resize(1);
  aimed.windows[0].azimuth_deg -= 36.0;
  aimed.windows[0].azimuth_search_deg = 0.0;
  const Vec3 target = generate_trajectory(aimed, camera()).window_q_i_s[0] * Vec3::UnitZ();
  TrajectorySpec searched = TrajectorySpec::paper();
  searched.windows.resize(1);
  searched.windows[0].azimuth_search_deg = 90.0;
  const Trajectory tr = generate_trajectory(searched, camera(), [&](const Vec3&, const Mat3&, const Mat3& C_i_s) {
    return -std::acos(std::clamp(C_i_s.col(2).dot(target), -1.0, 1.0));
  });
  ASSERT_EQ(tr.window_azimuth_deg.size(), 1u);
  EXPECT_DOUBLE_EQ(tr.window_azimuth_deg[0], searched.windows[0].azimuth_deg - 36.0);
  EXPECT_LT(std::acos(std::min(1.0, (tr.window_q_i_s[0] * Vec3::UnitZ()).dot(target))), 1e-9);
}

TEST(Trajectory, RejectsWindowsOutsideTheFreeFlight) {
  TrajectorySpec s = TrajectorySpec::paper();
  s.windows[0].start_s = 100.0;
  EXPECT_THROW(
      {
        try {
          generate_trajectory(s, camera());
        } catch (const std::invalid_argument& e) {
          EXPECT_NE(std::string(e.what()).find("window 1"), std::string::npos) << e.what();
          throw;
        }
      },
      std::invalid_argument);
}

}  // namespace
}  // namespace starfix::nav
