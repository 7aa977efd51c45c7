#pragma once
// Star-sensor measurements without images (the paper's own setting): at each epoch, the true sensor attitude
// perturbed with the default sensor's covariance, and for every catalogue star in the field whose ray grazes the
// atmosphere within the band, its ray-traced refraction angle plus noise. The filter models refraction with the
// fitted atmosphere, so the difference between the two atmospheres is a real model error.
#include <functional>
#include <memory>
#include <mutex>
#include <random>
#include <unordered_map>
#include <vector>

#include "starfix/core/limb.hpp"
#include "starfix/nav/navigator.hpp"

namespace starfix::nav {

struct SimulatedSensorConfig {
  double fov_deg = 12.0;             // square field
  double sigma_cross_arcsec = 0.23;  // per axis, per frame (limb frames of the default sensor, docs/nav.md)
  double sigma_roll_arcsec = 2.8;
  double refraction_sigma_arcsec = 0.6;  // per star, when refraction_sigma is not given
  // The centroid sigma (rad) of a refracted star of V magnitude dimmed by `attenuation` (dilution x transmission),
  // seen where its apparent ray passes apparent_height_m above the ellipsoid (the limb glow under it): the sensor's
  // photometry and CRLB, given by the caller (nav does not know the detector).
  std::function<double(double vmag, double attenuation, double apparent_height_m)> refraction_sigma;
  double min_tangent_km = 20.0, max_tangent_km = 50.0;
  // A part c sigma of each refraction star's error is common to its frames in a window (measured on images: the
  // scene is static there, docs/e2e.md), drawn once per star and window and reported with the observation, which the
  // filter weighs (RefractionObservation::common_fraction).
  double correlated_refraction_fraction = 0.0;
};

// A catalogue star whose refracted image is in the field, at a true pose (no noise).
struct GrazingStar {
  Vec3 u_star_i;
  RefractedStar refracted;
  double vmag = 0.0;
  std::size_t index = 0;  // in stars_i
};
// The stars of stars_i (magnitudes vmag, may be null) whose rays from r_i graze [min_km, max_km] (ray-traced) and
// whose refracted images fall in the square field fov_deg of C_i_s.
std::vector<GrazingStar> grazing_stars_in_view(const Vec3& r_i, const Mat3& C_e_i, const Mat3& C_i_s, double fov_deg,
                                               const std::vector<Vec3>& stars_i, const std::vector<double>* vmag,
                                               const RefractionTable& atmosphere, double min_km, double max_km);

// The grazing stars at a truth epoch depend on the true pose only, so they are the same in every trial of a Monte
// Carlo: ray-traced once per epoch and shared by the trials' sensors (thread-safe). Most of a CNS or RCNS trial's
// time was this ray tracing.
class GrazingStarCache {
 public:
  // The entry of truth sample `sample`, computed with `compute` the first time.
  const std::vector<GrazingStar>& at(std::size_t sample, const std::function<std::vector<GrazingStar>()>& compute);

 private:
  std::mutex mutex_;
  std::unordered_map<std::size_t, std::vector<GrazingStar>> entries_;  // node-based: references stay valid
};

class SimulatedStarSensor {
 public:
  // vmag: the stars' magnitudes (parallel to stars_i; may be null when cfg.refraction_sigma is not set). cache: shared
  // by sensors of the same truth, stars and configuration (may be null).
  SimulatedStarSensor(const Trajectory& truth, std::shared_ptr<const std::vector<Vec3>> stars_i,
                      std::shared_ptr<const RefractionTable> atmosphere, const SimulatedSensorConfig& cfg,
                      std::uint64_t seed, std::shared_ptr<const std::vector<double>> vmag = nullptr,
                      std::shared_ptr<GrazingStarCache> cache = nullptr);
  std::optional<StarEpoch> operator()(const TruthSample& truth, const NavSolution& predicted, std::size_t window);

  // The refraction stars in the field at a true pose (no noise): for tests and reports.
  std::vector<GrazingStar> grazing_stars(const TruthSample& truth) const;

 private:
  const Trajectory* truth_;
  std::shared_ptr<const std::vector<Vec3>> stars_;
  std::shared_ptr<const std::vector<double>> vmag_;
  std::shared_ptr<const RefractionTable> atmosphere_;
  SimulatedSensorConfig cfg_;
  std::shared_ptr<GrazingStarCache> cache_;
  std::uint64_t seed_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_;
};

}  // namespace starfix::nav
