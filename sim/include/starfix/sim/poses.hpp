#pragma once
// Pose files for `starfix render`: CSV with the header
//   time_utc,qw,qx,qy,qz,rx_m,ry_m,rz_m,vx_mps,vy_mps,vz_mps
// (ISO-8601 UTC mid-exposure; q_i_s scalar first; sensor position and velocity, inertial frame) and optional
// wx_rad_s,wy_rad_s,wz_rad_s (angular rate w_is_s, for smear). Extra columns are ignored. A bad row does not stop
// the file: it comes back with its line number and the reason.
#include <optional>
#include <string>
#include <vector>

#include "starfix/render/frame_renderer.hpp"

namespace starfix::sim {

struct PoseRow {
  std::size_t line = 0;              // 1-based line number in the file
  std::optional<render::Pose> pose;  // empty when the row is bad
  std::string error;                 // why it is bad
};

// Throws std::runtime_error naming the file for an unreadable file or a header without a required column.
std::vector<PoseRow> read_pose_csv(const std::string& path);

// Pose k of a batch at attitudes uniform over SO(3) (Shoemake's method), at epoch t, for a geocentric observer at
// rest. Its draws come from a std::mt19937_64 seeded by (seed, k) alone: any frame is made without the others, so a
// batch of 10^7 frames holds none of them and the frames do not depend on how a job is spread.
render::Pose random_pose(std::uint64_t seed, std::size_t k, const Epoch& t);
std::vector<render::Pose> random_poses(int n, std::uint64_t seed, const Epoch& t);  // poses 0..n-1

// Pose k of a batch looking at the limb: a position uniform over the sphere at the altitude, a circular-orbit
// velocity in a random direction, a random azimuth; the image centre grazes at tangent_height_m (the limb offset_px
// rows below it). Seeded by (seed, k) as random_pose.
render::Pose limb_pose(std::uint64_t seed, std::size_t k, const Epoch& t, double altitude_m, double tangent_height_m,
                       double offset_px, const CameraModel& camera);
std::vector<render::Pose> limb_poses(int n, std::uint64_t seed, const Epoch& t, double altitude_m,
                                     double tangent_height_m, double offset_px, const CameraModel& camera);

}  // namespace starfix::sim
