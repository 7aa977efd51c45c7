#pragma once
// The truth of a ballistic flight (models.md section 9): a powered ascent with a prescribed pitch program, engine
// cut-off, then free flight under J2 gravity, integrated in the inertial frame i; the attitude is thrust-aligned
// while powered and, in free flight, slews to and holds a limb-pointing star-gazing attitude in each observation
// window. The burnout conditions (thrust level and final pitch) are solved so that the flight reaches a chosen
// ground range and altitude at the end time: the default is a lofted 10,000 km shot that re-enters at 2700 s.
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "starfix/core/camera.hpp"
#include "starfix/core/time.hpp"
#include "starfix/nav/gravity.hpp"

namespace starfix::nav {

struct ObservationWindow {
  double start_s = 0.0, end_s = 0.0;
  double azimuth_deg = 90.0;        // view direction from the ground-track heading (90: to the right)
  double tangent_height_km = 35.0;  // limb tangent height at the offset below the image centre
  double limb_offset_px = 0.0;      // where that tangent height crosses the field (rows grow towards the Earth)
  // > 0: search azimuth_deg +- this (2 deg steps) for the best view by the generator's ViewScore (as a mission
  // planner would), when it is given one.
  double azimuth_search_deg = 0.0;
};

struct TrajectorySpec {
  std::string launch_utc = "2015-01-01T00:00:00";
  double lat_deg = 40.0, lon_deg = 116.0, height_m = 0.0;
  double launch_azimuth_deg = 60.0;  // of the launch plane, from north
  double vertical_rise_s = 10.0;     // before the pitch-over
  double burnout_s = 180.0;
  double end_s = 2700.0;
  double mass_ratio = 4.0;                // lift-off / burnout mass (thrust acceleration grows as the mass drops)
  double ballistic_coeff_kg_m2 = 3000.0;  // m / (C_D A), for drag while in the atmosphere
  double target_range_km = 10000.0;       // great-circle ground range at end_s (sphere of 6371 km)
  double target_end_altitude_km = 100.0;  // altitude at end_s: re-entry at the end of the free flight
  double rate_hz = 200.0;                 // truth and IMU rate
  double max_slew_s = 60.0;               // slews between windows take at most this, then the attitude holds
  Euler321 mounting_b_s;                  // C_b_s, the star sensor's mounting
  std::vector<ObservationWindow> windows;
  static TrajectorySpec paper();  // the paper's six windows, refraction at the limb in every one
};

struct BurnoutSolution {
  double thrust_accel0_mps2 = 0.0;     // at lift-off
  double burnout_elevation_deg = 0.0;  // of the thrust direction over the launch-point horizontal
  double range_km = 0.0, end_altitude_km = 0.0, apogee_km = 0.0;
  double altitude_at_100s_km = 0.0, burnout_altitude_km = 0.0, burnout_speed_mps = 0.0;
  int iterations = 0;
};

struct TruthSample {
  double t = 0.0;
  Vec3 r_i = Vec3::Zero(), v_i = Vec3::Zero();
  Quat q_i_b = Quat::Identity();
  Vec3 w_ib_b = Vec3::Zero(), f_ib_b = Vec3::Zero();
  bool powered = false;
};

// Ideal IMU output over (t_{k-1}, t_k]: the exact rotation vector and the integral of the specific force in the
// body frame (raw, as an integrating accelerometer delivers it; the SINS applies rotation/sculling corrections).
struct ImuIncrement {
  Vec3 dtheta_b = Vec3::Zero();
  Vec3 dv_b = Vec3::Zero();
  bool powered = false;  // the engine burns in this interval
};

struct Trajectory {
  TrajectorySpec spec;
  Epoch launch;
  GravityModel gravity;            // J2 about the pole of date at launch
  Mat3 C_e_i0 = Mat3::Identity();  // Earth-fixed <- inertial at launch; later epochs rotate about the pole
  Mat3 C_b_s = Mat3::Identity();
  BurnoutSolution burnout;
  double dt = 0.005;
  std::vector<TruthSample> samples;        // at t_k = k dt, k = 0..N
  std::vector<ImuIncrement> increments;    // increments[k] covers (t_{k-1}, t_k]; increments[0] is empty
  std::vector<Quat> window_q_i_s;          // the star sensor attitude held in each window
  std::vector<double> window_azimuth_deg;  // chosen view azimuths from the heading

  Mat3 C_e_i(double t) const;             // Earth rotation about the pole from launch
  const TruthSample& at(double t) const;  // sample nearest t
  std::size_t index(double t) const;
};

// Scores a candidate star-gazing attitude C_i_s seen from r_i for a window's azimuth search (higher is better). A
// mission planner's choice: apps scores the refraction information the view is expected to give.
using ViewScore = std::function<double(const Vec3& r_i, const Mat3& C_e_i, const Mat3& C_i_s)>;

// Solves the burnout conditions and integrates the truth at spec.rate_hz. camera: the star sensor's (for the limb
// offset in pixels and the field); score: for the windows' azimuth search (empty: the nominal azimuths).
// Throws std::invalid_argument for an inconsistent spec (windows outside the free flight, overlapping, a target the
// thrust program cannot reach).
Trajectory generate_trajectory(const TrajectorySpec& spec, const CameraModel& camera, const ViewScore& score = {});

// Catalogue stars whose straight line of sight from r_i grazes [min_km, max_km] inside the field of C_i_s.
int count_grazing_stars(const Vec3& r_i, const Mat3& C_e_i, const Mat3& C_i_s, const CameraModel& camera,
                        const std::vector<Vec3>& stars_i, double min_km, double max_km);
// That count as a ViewScore (the stars are shared, not copied).
ViewScore grazing_star_count(const CameraModel& camera, std::shared_ptr<const std::vector<Vec3>> stars_i,
                             double min_km = 25.0, double max_km = 45.0);

// Great-circle distance (m) on a 6371 km sphere between two geodetic points.
double ground_range_m(const Geodetic& a, const Geodetic& b);

}  // namespace starfix::nav
