#include "starfix/render/frame_renderer.hpp"

#include <cmath>
#include <numbers>
#include <thread>

#include "random.hpp"
#include "starfix/catalog/apparent.hpp"
#include "starfix/core/earth.hpp"
#include "starfix/core/sky_direction.hpp"
#include "starfix/core/units.hpp"

namespace starfix::render {

FrameRenderer::FrameRenderer(const SensorConfig& sensor, const catalog::SkyIndex& index,
                             std::unique_ptr<StarRasterizer> rasterizer)
    : sensor_(sensor), camera_(sensor.camera), index_(index), rasterizer_(std::move(rasterizer)), noise_(sensor) {
  if (sensor_.optics.vignetting_exponent > 0.0) {
    vignetting_.resize(static_cast<std::size_t>(camera_.width()) * camera_.height());
    for (int y = 0; y < camera_.height(); ++y)
      for (int x = 0; x < camera_.width(); ++x)
        vignetting_[static_cast<std::size_t>(y) * camera_.width() + x] =
            static_cast<float>(vignetting({double(x), double(y)}));
  }
}

double FrameRenderer::vignetting(const Pixel& p) const {
  const double n = sensor_.optics.vignetting_exponent;
  // The field angle through the lens (distortion included): cos = the z of the unit ray.
  return n > 0.0 ? std::pow(camera_.unproject(p).z(), n) : 1.0;
}

namespace {

// Height above the ellipsoid (scaled to a sphere of radius a: z times a/b) of the closest approach of the ray
// from r_e along u_e (any length); +inf when the ray points away. <= 0: the ray meets the Earth.
double closest_height(const Vec3& r_e, const Vec3& u_e) {
  const double k = wgs84::kA / wgs84::kB;
  const Vec3 p(r_e.x(), r_e.y(), r_e.z() * k), d = Vec3(u_e.x(), u_e.y(), u_e.z() * k);
  const double s = -p.dot(d) / d.squaredNorm();
  if (s <= 0.0) return std::numeric_limits<double>::infinity();
  return (p + s * d).norm() - wgs84::kA;
}

// The night-side disk, or the limb glow above it.
double earth_radiance(double h, const RenderOptions& o) {
  if (h <= 0.0) return o.earth_disk_e;
  return h < 150e3 ? o.limb_glow_e * std::exp(-h / 8000.0) : 0.0;
}

}  // namespace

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

  // The Earth matters for an observer away from the geocentre: refraction can raise stars from below the field.
  const bool earth = o.earth && pose.r_i.norm() > wgs84::kA;
  const Mat3 C_e_i_now = earth ? C_e_i(pose.t) : Mat3::Identity();
  // The process's one ray-traced table (built on first use), fetched once for the field rather than per star.
  const RefractionTable* atmosphere = earth ? RefractionTable::us76().get() : nullptr;
  const double refraction_margin = earth ? 0.6 * std::numbers::pi / 180.0 : 0.0;
  catalog::FieldOfView fov{
      pose.q_i_s, camera_.fov_x_rad(), camera_.fov_y_rad(),
      (radius + 1.0 + (smear ? pose.w_is_s.norm() * sensor_.detector.exposure_s * camera_.focal_px() : 0.0)) /
              camera_.focal_px() +
          refraction_margin};
  std::vector<TruthStar> truth;
  for (const catalog::FoundStar& f : index_.field(fov, o.mag_max, ap)) {
    Vec3 u_i = f.u_i;
    double attenuation = 1.0;
    TruthStar t;
    if (earth) {
      const RefractedStar rs = refract_star(pose.r_i, u_i, C_e_i_now, *atmosphere, o.min_tangent_height_km * 1e3);
      if (rs.grazing) {
        if (!rs.visible) continue;  // occulted by the Earth, or grazing too low
        u_i = rs.u_obs_i;
        attenuation = rs.attenuation;
        t.refracted = true;
        t.h_g_km = rs.tangent_height_m / 1000.0;
        t.refraction_arcsec = rs.bending_rad * kRadToDeg * 3600.0;
      }
    }
    const Vec3 u_s = C_s_i * u_i;
    const auto p = camera_.project(u_s);
    if (!p || !camera_.inside(*p, radius)) continue;
    t.id = f.id;
    t.x_px = p->x;
    t.y_px = p->y;
    t.vmag = f.vmag;
    // The truth holds what reaches the detector (vignetted); the spot is drawn unvignetted and the whole image
    // takes the illumination map at the end (constant across a spot to ~1e-4).
    const double flux_e = electrons_from_vmag(sensor_, f.vmag) * attenuation;
    t.flux_e = flux_e * vignetting(*p);
    // The catalogue's apparent direction (before refraction): what the identifier predicts.
    t.ra_deg = ra_deg_of(f.u_i);
    t.dec_deg = dec_deg_of(f.u_i);
    if (!camera_.inside(*p, -radius)) t.flags |= kTruthPartlyOutside;
    StarSpot spot{p->x, p->y, flux_e, 0.0, 0.0};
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
    const double flux_e = electrons_from_vmag(sensor_, t.vmag);
    t.flux_e = flux_e * vignetting({t.x_px, t.y_px});
    t.flags = kTruthFalseStar;
    if (!camera_.inside({t.x_px, t.y_px}, -radius)) t.flags |= kTruthPartlyOutside;
    const Vec3 u_i = C_s_i.transpose() * camera_.unproject({t.x_px, t.y_px});
    t.ra_deg = ra_deg_of(u_i);
    t.dec_deg = dec_deg_of(u_i);
    truth.push_back(t);
    if (spots) spots->push_back({t.x_px, t.y_px, flux_e, 0.0, 0.0});
  }
  return truth;
}

void FrameRenderer::add_sky_and_vignetting(ElectronImage& signal, const RenderOptions& o,
                                           std::uint64_t frame_seed) const {
  if (o.sky_background_e > 0.0 || o.sky_gradient_e != 0.0) {
    detail::Xoshiro256 rng(detail::mix_seed(frame_seed, 0x5c1e5));
    const double angle = 2.0 * std::numbers::pi * rng.uniform();
    const double gx = o.sky_gradient_e / camera_.width() * std::cos(angle);
    const double gy = o.sky_gradient_e / camera_.width() * std::sin(angle);
    for (int y = 0; y < signal.height; ++y)
      for (int x = 0; x < signal.width; ++x)
        signal.at(x, y) +=
            static_cast<float>(std::max(0.0, o.sky_background_e + gx * (x - camera_.cx()) + gy * (y - camera_.cy())));
  }
  // Vignetting dims everything the lens passes: stars, sky and Earth alike (the dark current is added later).
  if (!vignetting_.empty())
    for (std::size_t k = 0; k < signal.e.size(); ++k) signal.e[k] *= vignetting_[k];
}

RenderedFrame FrameRenderer::render(const Pose& pose, std::uint64_t frame_seed, const RenderOptions& o) {
  RenderedFrame f;
  f.pose = pose;
  f.frame_seed = frame_seed;
  std::vector<StarSpot> spots;
  f.truth = sources(pose, o, frame_seed, &spots);
  f.signal = rasterizer_->draw(expand_smear(spots, sensor_.optics.psf_sigma_px));
  if (o.earth && pose.r_i.norm() > wgs84::kA) {
    // The Earth's disk and limb: only when the Earth can be in the field (angle from the boresight to the Earth's
    // centre within the Earth's angular radius plus the half diagonal).
    const Mat3 C_i_s = pose.q_i_s.normalized().toRotationMatrix();
    const Vec3 boresight = C_i_s.col(2);
    const double earth_radius_angle = std::asin(std::min(1.0, (wgs84::kA + 150e3) / pose.r_i.norm()));
    const double half_diag = std::atan(std::hypot(camera_.width(), camera_.height()) / (2.0 * camera_.focal_px()));
    if (std::acos(std::clamp(boresight.dot(-pose.r_i.normalized()), -1.0, 1.0)) < earth_radius_angle + half_diag) {
      const Mat3 C_e_s = C_e_i(pose.t) * C_i_s;
      const Vec3 r_e = C_e_i(pose.t) * pose.r_i;
      // Without distortion the pixel ray is linear in (x, y): step it instead of unprojecting every pixel
      // (the closest approach does not need a unit vector).
      const bool linear = !camera_.has_distortion();
      const Vec3 dx = C_e_s.col(0), dy = C_e_s.col(1);
      const Vec3 d0 = C_e_s * Vec3(-camera_.cx(), -camera_.cy(), camera_.focal_px());
      auto height = [&](int x, int y) {
        return closest_height(
            r_e, linear ? Vec3(d0 + x * dx + y * dy) : Vec3(C_e_s * camera_.unproject({double(x), double(y)})));
      };
      // 8 x 8 blocks whose corners are all well clear of the glow (or all well inside the disk) are uniform: the
      // height changes by < 6 km across a block and has no interior minimum away from the disk.
      constexpr int kBlock = 8;
      constexpr double kMargin = 10e3;
      const int blocks_y = (camera_.height() + kBlock - 1) / kBlock;
      auto block_rows = [&](int first, int step) {
        for (int bi = first; bi < blocks_y; bi += step) {
          const int by = bi * kBlock;
          for (int bx = 0; bx < camera_.width(); bx += kBlock) {
            const int x1 = std::min(bx + kBlock, camera_.width()) - 1, y1 = std::min(by + kBlock, camera_.height()) - 1;
            const double h00 = height(bx, by), h10 = height(x1, by), h01 = height(bx, y1), h11 = height(x1, y1);
            const double lo = std::min({h00, h10, h01, h11}), hi = std::max({h00, h10, h01, h11});
            if (lo > 150e3 + kMargin) continue;  // sky
            const bool disk = hi < -kMargin;
            for (int y = by; y <= y1; ++y)
              for (int x = bx; x <= x1; ++x) {
                const double e = disk ? o.earth_disk_e : earth_radiance(height(x, y), o);
                if (e > 0.0) f.signal.at(x, y) += static_cast<float>(e);
              }
          }
        }
      };
      // Two threads on interleaved block rows (each pixel is written by one of them), as the noise does.
      std::thread worker(block_rows, 1, 2);
      block_rows(0, 2);
      worker.join();
    }
  }
  add_sky_and_vignetting(f.signal, o, frame_seed);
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
