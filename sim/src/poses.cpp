#include "starfix/sim/poses.hpp"

#include <cmath>
#include <fstream>
#include <map>
#include <numbers>
#include <random>
#include <sstream>
#include <stdexcept>

#include "starfix/core/csv.hpp"
#include "starfix/core/earth.hpp"

namespace starfix::sim {

std::vector<PoseRow> read_pose_csv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open pose file");
  if (in.peek() == std::ifstream::traits_type::eof())
    throw std::runtime_error(path + ":1: empty pose file (expected a header line)");
  CsvReader csv(in, path);
  std::map<std::string, std::size_t> col;
  for (std::size_t k = 0; k < csv.header().size(); ++k) col.emplace(csv.header()[k], k);
  const char* required[] = {"time_utc", "qw", "qx", "qy", "qz", "rx_m", "ry_m", "rz_m", "vx_mps", "vy_mps", "vz_mps"};
  for (const char* r : required) {
    if (!col.count(r)) throw std::runtime_error(path + ":1: pose file header lacks column '" + std::string(r) + "'");
  }
  const bool has_rate = col.count("wx_rad_s") && col.count("wy_rad_s") && col.count("wz_rad_s");

  std::vector<PoseRow> rows;
  std::vector<std::string> f;
  while (csv.next(f)) {
    PoseRow row;
    row.line = csv.line();
    auto num = [&](const char* name, double& v) {
      const std::size_t c = col.at(name);
      const auto x = c < f.size() ? parse_finite(f[c]) : std::nullopt;
      if (!x) {
        row.error = std::string("column '") + name + "': '" + (c < f.size() ? f[c] : "") + "' is not a finite number";
        return false;
      }
      v = *x;
      return true;
    };
    render::Pose p;
    double q[4];
    bool ok = num("qw", q[0]) && num("qx", q[1]) && num("qy", q[2]) && num("qz", q[3]) && num("rx_m", p.r_i.x()) &&
              num("ry_m", p.r_i.y()) && num("rz_m", p.r_i.z()) && num("vx_mps", p.v_i.x()) &&
              num("vy_mps", p.v_i.y()) && num("vz_mps", p.v_i.z());
    if (ok && has_rate)
      ok = num("wx_rad_s", p.w_is_s.x()) && num("wy_rad_s", p.w_is_s.y()) && num("wz_rad_s", p.w_is_s.z());
    if (ok) {
      const double norm = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
      if (std::abs(norm - 1.0) > 1e-6) {
        std::ostringstream os;
        os << "quaternion (qw,qx,qy,qz) has norm " << norm << ", not 1 (tolerance 1e-6)";
        row.error = os.str();
        ok = false;
      }
      p.q_i_s = Quat(q[0], q[1], q[2], q[3]).normalized();
    }
    if (ok) {
      if (const std::string bad = observer_state_problem(p.r_i, p.v_i); !bad.empty()) {
        row.error = "columns rx_m..vz_mps: " + bad;
        ok = false;
      }
    }
    if (ok) {
      const std::size_t c = col.at("time_utc");
      try {
        p.t = Epoch::parse_utc(c < f.size() ? f[c] : "");
      } catch (const std::invalid_argument& e) {
        row.error = std::string("column 'time_utc': ") + e.what();
        ok = false;
      }
    }
    if (ok) row.pose = p;
    rows.push_back(row);
  }
  return rows;
}

namespace {

// The generator of frame k of a batch: seed_seq spreads (seed, k, stream) over the whole state, so neighbouring
// frames and seeds give unrelated draws.
std::mt19937_64 frame_rng(std::uint64_t seed, std::size_t k, std::uint32_t stream) {
  const auto kk = static_cast<std::uint64_t>(k);
  std::seed_seq seq{static_cast<std::uint32_t>(seed), static_cast<std::uint32_t>(seed >> 32),
                    static_cast<std::uint32_t>(kk), static_cast<std::uint32_t>(kk >> 32), stream};
  return std::mt19937_64(seq);
}

double u01(std::mt19937_64& rng) {
  return static_cast<double>(rng() >> 11) * 0x1.0p-53;
}

}  // namespace

render::Pose random_pose(std::uint64_t seed, std::size_t k, const Epoch& t) {
  std::mt19937_64 rng = frame_rng(seed, k, 1);
  const double u1 = u01(rng), u2 = u01(rng), u3 = u01(rng);
  const double a = std::sqrt(1.0 - u1), b = std::sqrt(u1);
  const double t2 = 2.0 * std::numbers::pi * u2, t3 = 2.0 * std::numbers::pi * u3;
  render::Pose p;
  p.t = t;
  p.q_i_s = Quat(b * std::cos(t3), a * std::sin(t2), a * std::cos(t2), b * std::sin(t3));
  return p;
}

std::vector<render::Pose> random_poses(int n, std::uint64_t seed, const Epoch& t) {
  std::vector<render::Pose> poses;
  for (int k = 0; k < n; ++k) poses.push_back(random_pose(seed, static_cast<std::size_t>(k), t));
  return poses;
}

namespace {

// Limb pose k with the Earth's orientation at t given (one ERFA evaluation for a whole batch at one epoch).
render::Pose limb_pose_at(std::uint64_t seed, std::size_t k, const Epoch& t, const Mat3& C_e_i_t, double altitude_m,
                          double tangent_height_m, double offset_px, const CameraModel& camera) {
  std::mt19937_64 rng = frame_rng(seed, k, 2);
  render::Pose p;
  p.t = t;
  const double z = 2.0 * u01(rng) - 1.0, phi = 2.0 * std::numbers::pi * u01(rng);
  const Vec3 up(std::sqrt(1 - z * z) * std::cos(phi), std::sqrt(1 - z * z) * std::sin(phi), z);
  p.r_i = up * (wgs84::kA + altitude_m);
  const double v = std::sqrt(kMuEarth / p.r_i.norm());
  const Vec3 a = up.unitOrthogonal(), b = up.cross(a);
  const double psi = 2.0 * std::numbers::pi * u01(rng);
  p.v_i = v * (std::cos(psi) * a + std::sin(psi) * b);
  p.q_i_s = limb_pointing(p.r_i, C_e_i_t, 2.0 * std::numbers::pi * u01(rng), tangent_height_m, offset_px, camera);
  return p;
}

}  // namespace

render::Pose limb_pose(std::uint64_t seed, std::size_t k, const Epoch& t, double altitude_m, double tangent_height_m,
                       double offset_px, const CameraModel& camera) {
  return limb_pose_at(seed, k, t, C_e_i(t), altitude_m, tangent_height_m, offset_px, camera);
}

std::vector<render::Pose> limb_poses(int n, std::uint64_t seed, const Epoch& t, double altitude_m,
                                     double tangent_height_m, double offset_px, const CameraModel& camera) {
  const Mat3 C = C_e_i(t);
  std::vector<render::Pose> poses;
  for (int k = 0; k < n; ++k)
    poses.push_back(
        limb_pose_at(seed, static_cast<std::size_t>(k), t, C, altitude_m, tangent_height_m, offset_px, camera));
  return poses;
}

}  // namespace starfix::sim
