#include "starfix/render/frame_renderer.hpp"

#include <cmath>
#include <numbers>

#include "random.hpp"
#include "starfix/catalog/apparent.hpp"

namespace starfix::render {

namespace {
constexpr double kRadToDeg = 180.0 / std::numbers::pi;
}

FrameRenderer::FrameRenderer(const SensorConfig& sensor, const catalog::SkyIndex& index,
                             std::unique_ptr<StarRasterizer> rasterizer)
    : sensor_(sensor), camera_(sensor.camera), index_(index), rasterizer_(std::move(rasterizer)), noise_(sensor) {}

std::vector<TruthStar> FrameRenderer::sources(const Pose& pose, const RenderOptions& o, std::uint64_t frame_seed,
                                              std::vector<StarSpot>* spots) const {
  const double sigma = sensor_.optics.psf_sigma_px;
  const int radius = stamp_radius_px(sigma);
  const Mat3 C_s_i = pose.q_i_s.normalized().toRotationMatrix().transpose();
  const catalog::ApparentPlace ap(pose.t, pose.v_i, pose.r_i);
  // Half the exposure's rotation, to place the start and end of each star's track.
  const Vec3 half_turn = pose.w_is_s * (0.5 * sensor_.detector.exposure_s);
  const Mat3 C_end_mid = dcm_from_rotvec(-half_turn);  // s(end) <- s(mid): C_s_i(t) = exp(-[w t]) C_s_i(mid)
  const Mat3 C_start_mid = dcm_from_rotvec(half_turn);
  const bool smear = o.smear && pose.w_is_s.norm() > 0.0;

  catalog::FieldOfView fov{
      pose.q_i_s, camera_.fov_x_rad(), camera_.fov_y_rad(),
      (radius + 1.0 + (smear ? pose.w_is_s.norm() * sensor_.detector.exposure_s * camera_.focal_px() : 0.0)) /
          camera_.focal_px()};
  std::vector<TruthStar> truth;
  for (const catalog::FoundStar& f : index_.field(fov, o.mag_max, ap)) {
    const Vec3 u_s = C_s_i * f.u_i;
    const auto p = camera_.project(u_s);
    if (!p || !camera_.inside(*p, radius)) continue;
    TruthStar t;
    t.id = f.id;
    t.x_px = p->x;
    t.y_px = p->y;
    t.vmag = f.vmag;
    t.flux_e = electrons_from_vmag(sensor_, f.vmag);
    t.ra_deg = std::fmod(std::atan2(f.u_i.y(), f.u_i.x()) * kRadToDeg + 360.0, 360.0);
    t.dec_deg = std::asin(f.u_i.z()) * kRadToDeg;
    if (!camera_.inside(*p, -radius)) t.flags |= kTruthPartlyOutside;
    StarSpot spot{p->x, p->y, t.flux_e, 0.0, 0.0};
    if (smear) {
      const auto p0 = camera_.project(C_start_mid * u_s), p1 = camera_.project(C_end_mid * u_s);
      if (p0 && p1) {
        spot.dx_px = p1->x - p0->x;
        spot.dy_px = p1->y - p0->y;
      }
    }
    truth.push_back(t);
    if (spots) spots->push_back(spot);
  }
  // False stars: uniform over the image, magnitudes uniform in the configured range, from the frame seed.
  detail::Xoshiro256 rng(detail::mix_seed(frame_seed, 0xfa15e));
  for (int k = 0; k < o.false_stars; ++k) {
    TruthStar t;
    t.id = -(k + 1);
    t.x_px = -0.5 + rng.uniform() * camera_.width();
    t.y_px = -0.5 + rng.uniform() * camera_.height();
    t.vmag = o.false_mag_min + (o.false_mag_max - o.false_mag_min) * rng.uniform();
    t.flux_e = electrons_from_vmag(sensor_, t.vmag);
    t.flags = kTruthFalseStar;
    if (!camera_.inside({t.x_px, t.y_px}, -radius)) t.flags |= kTruthPartlyOutside;
    const Vec3 u_i = C_s_i.transpose() * camera_.unproject({t.x_px, t.y_px});
    t.ra_deg = std::fmod(std::atan2(u_i.y(), u_i.x()) * kRadToDeg + 360.0, 360.0);
    t.dec_deg = std::asin(u_i.z()) * kRadToDeg;
    truth.push_back(t);
    if (spots) spots->push_back({t.x_px, t.y_px, t.flux_e, 0.0, 0.0});
  }
  return truth;
}

RenderedFrame FrameRenderer::render(const Pose& pose, std::uint64_t frame_seed, const RenderOptions& o) {
  RenderedFrame f;
  f.pose = pose;
  f.frame_seed = frame_seed;
  std::vector<StarSpot> spots;
  f.truth = sources(pose, o, frame_seed, &spots);
  f.signal = rasterizer_->draw(expand_smear(spots, sensor_.optics.psf_sigma_px));
  if (o.noise) {
    f.image = noise_.apply(f.signal, frame_seed, o.noise_options, &f.noise);
  } else {
    NoiseOptions none;
    none.shot_noise = none.dark = none.fixed_patterns = none.read_noise = none.cosmic_rays = false;
    f.image = noise_.apply(f.signal, frame_seed, none, &f.noise);
  }
  // Saturation flag: the star's nearest pixel at the ADC limit.
  for (TruthStar& t : f.truth) {
    const int x = static_cast<int>(std::lround(t.x_px)), y = static_cast<int>(std::lround(t.y_px));
    if (x >= 0 && x < f.image.width && y >= 0 && y < f.image.height && f.image.at(x, y) >= noise_.max_dn()) {
      t.flags |= kTruthSaturated;
    }
  }
  return f;
}

FrameHeader frame_header(const RenderedFrame& f, const SensorConfig& sensor, std::uint64_t sensor_seed) {
  FrameHeader h;
  h.t_mid = f.pose.t;
  h.exposure_s = sensor.detector.exposure_s;
  h.q_i_s = f.pose.q_i_s.normalized();
  h.r_i = f.pose.r_i;
  h.v_i = f.pose.v_i;
  h.sensor_seed = sensor_seed;
  h.frame_seed = f.frame_seed;
  h.psf_sigma_px = sensor.optics.psf_sigma_px;
  h.cosmic_ray_hits = f.noise.cosmic_ray_hits;
  return h;
}

}  // namespace starfix::render
