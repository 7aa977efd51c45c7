#include "starfix/nav/simulated_sensor.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "starfix/core/units.hpp"

namespace starfix::nav {
namespace {

std::uint64_t mix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

// A standard normal deviate that depends only on (seed, star, window): the same in every frame of the window, and
// drawn without touching the per-frame stream.
double common_normal(std::uint64_t seed, std::size_t star, std::size_t window) {
  const std::uint64_t h = mix(mix(seed ^ 0xc0ffee) ^ mix(star + 1) ^ (static_cast<std::uint64_t>(window) << 56));
  const double u1 = (static_cast<double>(h >> 11) + 0.5) * 0x1.0p-53;
  const double u2 = (static_cast<double>(mix(h) >> 11) + 0.5) * 0x1.0p-53;
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
}
}  // namespace

SimulatedStarSensor::SimulatedStarSensor(const Trajectory& truth, std::shared_ptr<const std::vector<Vec3>> stars_i,
                                         std::shared_ptr<const RefractionTable> atmosphere,
                                         const SimulatedSensorConfig& cfg, std::uint64_t seed,
                                         std::shared_ptr<const std::vector<double>> vmag,
                                         std::shared_ptr<GrazingStarCache> cache)
    : truth_(&truth),
      stars_(std::move(stars_i)),
      vmag_(std::move(vmag)),
      atmosphere_(std::move(atmosphere)),
      cfg_(cfg),
      cache_(std::move(cache)),
      seed_(seed),
      rng_(seed) {
  if (cfg_.refraction_sigma && (!vmag_ || vmag_->size() != stars_->size()))
    throw std::invalid_argument("SimulatedStarSensor: a per-star refraction sigma needs the stars' magnitudes");
}

std::vector<GrazingStar> grazing_stars_in_view(const Vec3& r_i, const Mat3& C_e_i, const Mat3& C_i_s, double fov_deg,
                                               const std::vector<Vec3>& stars_i, const std::vector<double>* vmag,
                                               const RefractionTable& atmosphere, double min_km, double max_km) {
  std::vector<GrazingStar> out;
  const Vec3 boresight = C_i_s.col(2);
  const double half = 0.5 * fov_deg * std::numbers::pi / 180.0, tan_half = std::tan(half);
  const double cos_cone = std::cos(1.5 * half);
  const double r = r_i.norm();
  for (std::size_t i = 0; i < stars_i.size(); ++i) {
    const Vec3& u = stars_i[i];
    if (u.dot(boresight) < cos_cone) continue;
    // Straight-line tangent height on a sphere: only rays that pass below ~120 km can be refracted into the band.
    const double along = r_i.dot(u);
    if (along > 0.0) continue;
    const double rho = std::sqrt(std::max(0.0, r * r - along * along));
    if (rho > wgs84::kA + 120e3) continue;
    const RefractedStar rs = refract_star(r_i, u, C_e_i, atmosphere);
    if (!rs.grazing || !rs.visible) continue;
    if (rs.tangent_height_m < min_km * 1e3 || rs.tangent_height_m > max_km * 1e3) continue;
    const Vec3 u_s = C_i_s.transpose() * rs.u_obs_i;
    if (u_s.z() <= 0.0 || std::abs(u_s.x() / u_s.z()) > tan_half || std::abs(u_s.y() / u_s.z()) > tan_half) continue;
    out.push_back({u, rs, vmag ? (*vmag)[i] : 0.0, i});
  }
  return out;
}

const std::vector<GrazingStar>& GrazingStarCache::at(std::size_t sample,
                                                     const std::function<std::vector<GrazingStar>()>& compute) {
  {
    std::lock_guard lock(mutex_);
    if (const auto it = entries_.find(sample); it != entries_.end()) return it->second;
  }
  // Traced outside the lock; two trials that race to the same epoch compute the same stars, and the first one stays.
  std::vector<GrazingStar> stars = compute();
  std::lock_guard lock(mutex_);
  return entries_.try_emplace(sample, std::move(stars)).first->second;
}

std::vector<GrazingStar> SimulatedStarSensor::grazing_stars(const TruthSample& s) const {
  return grazing_stars_in_view(s.r_i, truth_->C_e_i(s.t), s.q_i_b.toRotationMatrix() * truth_->C_b_s, cfg_.fov_deg,
                               *stars_, vmag_.get(), *atmosphere_, cfg_.min_tangent_km, cfg_.max_tangent_km);
}

std::optional<StarEpoch> SimulatedStarSensor::operator()(const TruthSample& s, const NavSolution&, std::size_t window) {
  StarEpoch ep;
  const Mat3 C_i_s = s.q_i_b.toRotationMatrix() * truth_->C_b_s;
  const Vec3 sd(cfg_.sigma_cross_arcsec * kArcsec, cfg_.sigma_cross_arcsec * kArcsec, cfg_.sigma_roll_arcsec * kArcsec);
  const Vec3 d(sd.x() * normal_(rng_), sd.y() * normal_(rng_), sd.z() * normal_(rng_));
  ep.attitude_valid = true;
  ep.q_i_s = quat_from_dcm(C_i_s * dcm_from_rotvec(d));
  ep.cov_s = sd.array().square().matrix().asDiagonal();
  // The refracted star's centroid, displaced along the vertical by its noise, seen in the true sensor frame: the
  // filter forms R with its own attitude (as from images), so this noise is independent of the attitude's.
  std::vector<GrazingStar> traced;
  const std::vector<GrazingStar>& in_view =
      cache_ ? cache_->at(static_cast<std::size_t>(std::llround(s.t / truth_->dt)), [&] { return grazing_stars(s); })
             : (traced = grazing_stars(s));
  for (const GrazingStar& g : in_view) {
    const double sigma = cfg_.refraction_sigma
                             ? cfg_.refraction_sigma(g.vmag, g.refracted.attenuation, g.refracted.apparent_height_m)
                             : cfg_.refraction_sigma_arcsec * kArcsec;
    const double c = cfg_.correlated_refraction_fraction;
    const double common = c > 0.0 ? c * sigma * common_normal(seed_, g.index, window) : 0.0;
    const double R = g.refracted.bending_rad + sigma * normal_(rng_) + common;
    RefractionObservation o{g.u_star_i, R, std::hypot(sigma, sd.x())};
    o.has_sensor_direction = true;
    o.u_obs_s = C_i_s.transpose() * raised_direction(s.r_i, g.u_star_i, R);
    o.sigma_centroid_rad = sigma;
    o.common_fraction = c;
    ep.refraction.push_back(o);
  }
  return ep;
}

}  // namespace starfix::nav
