#include "starfix/render/frame_renderer.hpp"

#include <algorithm>
#include <cmath>
#include <exception>
#include <numbers>
#include <opencv2/core.hpp>
#include <thread>

#include "random.hpp"
#include "starfix/catalog/apparent.hpp"
#include "starfix/core/earth.hpp"
#include "starfix/core/earth_radiance.hpp"
#include "starfix/core/row_loop.hpp"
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

// The Earth's disk and limb glow from the closest approach of each pixel's ray. A ray from the observer at p along d
// (both scaled to a sphere of radius a: z times a/b; d of any length) comes nearest the centre at the squared
// distance |p|^2 - (p.d)^2/|d|^2 where it comes nearer at all (p.d < 0); the height h above the sphere gives the
// disk's radiance at h <= 0 and the glow's at 0 < h < 150 km (core/earth_radiance.hpp).
// A ray that points away from the centre: as if it passed far above the glow.
constexpr double kFarSquared = (wgs84::kA + 2.0 * kLimbGlowTop_m) * (wgs84::kA + 2.0 * kLimbGlowTop_m);

// The squared closest distances along n rays d0 + k dd, as plain arrays for the vectoriser (the division was most
// of it).
// The run loops below are STARFIX_ROW_LOOPs (core/row_loop.hpp: AVX2 and the baseline).
STARFIX_ROW_LOOP void closest_squared_distances(const Vec3& p, const Vec3& d0, const Vec3& dd, int n,
                                                double* __restrict q) {
  // Every input in a local (read through the references, each store to q might have changed them) and the clip a
  // select of its own (nested in the other, GCC kept it a branch): otherwise the loop stays scalar.
  const double px = p.x(), py = p.y(), pz = p.z(), pp = p.squaredNorm();
  const double x0 = d0.x(), y0 = d0.y(), z0 = d0.z(), ddx = dd.x(), ddy = dd.y(), ddz = dd.z();
  for (int k = 0; k < n; ++k) {
    const double dx = x0 + k * ddx, dy = y0 + k * ddy, dz = z0 + k * ddz;
    const double pd = px * dx + py * dy + pz * dz, d2 = dx * dx + dy * dy + dz * dz;
    const double near = pp - pd * pd / d2, clipped = near > 0.0 ? near : 0.0;
    q[k] = pd < 0.0 ? clipped : kFarSquared;
  }
}

double closest_squared_distance(const Vec3& p, const Vec3& d) {
  double q = 0.0;
  closest_squared_distances(p, d, Vec3::Zero(), 1, &q);
  return q;
}

// The radiance of n pixels whose squared closest distances are in q[0, n): EarthSignal::at_height a run at a time;
// g holds n doubles of scratch. The square root and the exponential of the whole run through OpenCV (vectorised):
// per pixel they were most of a limb frame's disk and glow.
STARFIX_ROW_LOOP void earth_run(float* __restrict out, int n, double* __restrict q, double* __restrict g,
                                const EarthSignal& earth) {
  cv::Mat qm(1, n, CV_64F, q), gm(1, n, CV_64F, g);
  cv::sqrt(qm, qm);
  // The loops vectorise only where a select picks among values already computed (GCC keeps a multiply or a
  // division that it could sink into a select's arm conditional, and the loop scalar): the glow's -h / H (0 on the
  // disk) divided before its select, its radiance multiplied in a loop of its own.
  for (int k = 0; k < n; ++k) {
    const double minus_h_over_H = (wgs84::kA - q[k]) / kLimbGlowScaleHeight_m;
    g[k] = minus_h_over_H > 0.0 ? 0.0 : minus_h_over_H;
  }
  cv::exp(gm, gm);
  const double disk_e = earth.disk_e, glow_e = earth.glow_e;  // locals: through `earth` a store might change them
  for (int k = 0; k < n; ++k) g[k] = glow_e * g[k];
  for (int k = 0; k < n; ++k) {
    const double h = q[k] - wgs84::kA, glow = g[k];
    const double above = h < kLimbGlowTop_m ? glow : 0.0;
    out[k] = static_cast<float>(h <= 0.0 ? disk_e : above);
  }
}

}  // namespace

bool FrameRenderer::earth_in_view(const Pose& pose) const {
  if (pose.r_i.norm() <= wgs84::kA) return false;  // an observer at the geocentre (or below the surface): no Earth
  // The angle from the boresight to the Earth's centre within the Earth's angular radius (glow included) plus the
  // half diagonal.
  const Vec3 boresight = pose.q_i_s.normalized().toRotationMatrix().col(2);
  const double earth_radius_angle = std::asin(std::min(1.0, (wgs84::kA + kLimbGlowTop_m) / pose.r_i.norm()));
  const double half_diag = std::atan(std::hypot(camera_.width(), camera_.height()) / (2.0 * camera_.focal_px()));
  return std::acos(std::clamp(boresight.dot(-pose.r_i.normalized()), -1.0, 1.0)) < earth_radius_angle + half_diag;
}

void FrameRenderer::earth_layer(EarthLayer& layer, const Pose& pose, const RenderOptions& o) const {
  layer.runs.clear();
  const Mat3 C_i_s = pose.q_i_s.normalized().toRotationMatrix();
  layer.e.resize(static_cast<std::size_t>(camera_.width()) * camera_.height());
  // Everything in the sphere-scaled Earth frame: z times a/b makes the ellipsoid a sphere of radius a.
  const Vec3 scale(1.0, 1.0, wgs84::kA / wgs84::kB);
  const Mat3 C_e_i_now = C_e_i(pose.t);  // once: ERFA's Earth orientation is ~40 us
  const Mat3 C_e_s = C_e_i_now * C_i_s;
  const Vec3 p = (C_e_i_now * pose.r_i).cwiseProduct(scale);
  // Without distortion the pixel ray is linear in (x, y): d0 + x dx + y dy; with it, each ray is unprojected.
  const bool linear = !camera_.has_distortion();
  const Vec3 dx = C_e_s.col(0).cwiseProduct(scale), dy = C_e_s.col(1).cwiseProduct(scale);
  const Vec3 d0 = (C_e_s * Vec3(-camera_.cx(), -camera_.cy(), camera_.focal_px())).cwiseProduct(scale);
  auto ray = [&](int x, int y) -> Vec3 {
    return linear ? Vec3(d0 + x * dx + y * dy)
                  : Vec3((C_e_s * camera_.unproject({double(x), double(y)})).cwiseProduct(scale));
  };
  // 8 x 8 blocks whose corners are all well clear of the glow (or all well inside the disk) are uniform: the height
  // changes by < 6 km across a block and has no interior minimum away from the disk.
  constexpr int kBlock = 8;
  constexpr double kMargin = 10e3;
  const int w = camera_.width(), blocks_y = (camera_.height() + kBlock - 1) / kBlock;
  // Through this sensor's photometry, as its stars (the vignetting follows over the whole image).
  const EarthSignal earth = earth_signal(sensor_, camera_.focal_px(), o.earth_radiance);
  const auto disk = static_cast<float>(earth.disk_e);
  const int blocks_x = (w + kBlock - 1) / kBlock;
  std::vector<double> q(w), g(w);
  // The heights at a row's block corners: its blocks' first and last columns. By runs of rays as the pixels' (the
  // same rays to rounding: a block near a limit has the same pixels whichever side it is put, the margin sees to it).
  std::vector<double> corner[4];
  for (auto& c : corner) c.resize(static_cast<std::size_t>(blocks_x));
  auto corner_heights = [&](int y, double* first, double* last) {
    if (linear) {
      closest_squared_distances(p, ray(0, y), Vec3(kBlock * dx), blocks_x, first);
      closest_squared_distances(p, ray(kBlock - 1, y), Vec3(kBlock * dx), blocks_x, last);
      if (w % kBlock) last[blocks_x - 1] = closest_squared_distance(p, ray(w - 1, y));  // a narrower last block
    } else {
      for (int b = 0; b < blocks_x; ++b) {
        first[b] = closest_squared_distance(p, ray(b * kBlock, y));
        last[b] = closest_squared_distance(p, ray(std::min((b + 1) * kBlock, w) - 1, y));
      }
    }
    for (int b = 0; b < blocks_x; ++b) first[b] = std::sqrt(first[b]) - wgs84::kA;
    for (int b = 0; b < blocks_x; ++b) last[b] = std::sqrt(last[b]) - wgs84::kA;
  };
  std::vector<std::uint8_t> kind;  // of a row of blocks: 0 sky, 1 disk, 2 the glow or the disk's edge
  for (int bi = 0; bi < blocks_y; ++bi) {
    const int by = bi * kBlock, y1 = std::min(by + kBlock, camera_.height()) - 1;
    corner_heights(by, corner[0].data(), corner[1].data());
    corner_heights(y1, corner[2].data(), corner[3].data());
    kind.clear();
    for (int b = 0; b < blocks_x; ++b) {
      const double h00 = corner[0][b], h10 = corner[1][b], h01 = corner[2][b], h11 = corner[3][b];
      const double lo = std::min({h00, h10, h01, h11}), hi = std::max({h00, h10, h01, h11});
      kind.push_back(lo > kLimbGlowTop_m + kMargin ? 0 : hi < -kMargin ? 1 : 2);
    }
    for (int y = by; y <= y1; ++y) {
      float* row = layer.e.data() + static_cast<std::size_t>(y) * w;
      for (std::size_t b = 0; b < kind.size();) {
        const std::size_t b0 = b;
        while (b < kind.size() && kind[b] == kind[b0]) ++b;
        const int x0 = static_cast<int>(b0) * kBlock, x1 = std::min(static_cast<int>(b) * kBlock, w);
        if (kind[b0] == 0) continue;
        if (kind[b0] == 1) {
          std::fill(row + x0, row + x1, disk);
        } else if (linear) {
          closest_squared_distances(p, ray(x0, y), dx, x1 - x0, q.data());
          earth_run(row + x0, x1 - x0, q.data(), g.data(), earth);
        } else {
          for (int x = x0; x < x1; ++x) q[x - x0] = closest_squared_distance(p, ray(x, y));
          earth_run(row + x0, x1 - x0, q.data(), g.data(), earth);
        }
        layer.runs.push_back({y, x0, x1});
      }
    }
  }
}

void FrameRenderer::add_layer(const EarthLayer& layer, ElectronImage& signal) {
  // The same sum per pixel as adding the radiance in place: signal + float(radiance).
  for (const EarthLayer::Run& r : layer.runs) {
    const std::size_t k0 = static_cast<std::size_t>(r.y) * signal.width;
    float* __restrict out = signal.e.data() + k0;
    const float* __restrict in = layer.e.data() + k0;
    for (int x = r.x0; x < r.x1; ++x) out[x] += in[x];
  }
}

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
  // The Earth on a thread of its own while the stars are placed and drawn (neither needs the other); none for a
  // frame without it (most of a study's frames look at the sky alone).
  std::thread earth_worker;
  std::exception_ptr earth_failed;
  if (o.earth && earth_in_view(pose)) {
    earth_worker = std::thread([&] {
      try {
        earth_layer(earth_, pose, o);
      } catch (...) {
        earth_failed = std::current_exception();
      }
    });
  }
  struct Join {
    std::thread& t;
    ~Join() {
      if (t.joinable()) t.join();
    }
  } join{earth_worker};  // also when the stars' draw throws: the thread holds references to this frame
  f.truth = sources(pose, o, frame_seed, &spots);
  f.signal = rasterizer_->draw(expand_smear(spots, sensor_.optics.psf_sigma_px));
  if (earth_worker.joinable()) {
    earth_worker.join();
    if (earth_failed) std::rethrow_exception(earth_failed);
    add_layer(earth_, f.signal);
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
