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

// N poses at attitudes uniform over SO(3) (Shoemake's method on a seeded std::mt19937_64), all at epoch t,
// for a geocentric observer at rest.
std::vector<render::Pose> random_poses(int n, std::uint64_t seed, const Epoch& t);

// N limb-viewing poses: positions uniform over the sphere at the altitude, circular-orbit velocities in a random
// direction, random azimuths; the image centre grazes at tangent_height_m (limb offset_px rows below it).
std::vector<render::Pose> limb_poses(int n, std::uint64_t seed, const Epoch& t, double altitude_m,
                                     double tangent_height_m, double offset_px, const CameraModel& camera);

}  // namespace starfix::sim
