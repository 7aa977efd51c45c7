#pragma once
// One star-sensor frame from a pose: catalogue stars at their apparent places for the frame's epoch and the
// sensor's velocity, projected through the camera, drawn by a rasteriser with the PSF (smeared by the angular
// rate over the exposure), optional false stars, then the detector noise. The frame carries its own truth.
#include <cstdint>
#include <memory>
#include <vector>

#include "starfix/catalog/sky_index.hpp"
#include "starfix/core/camera.hpp"
#include "starfix/core/earth_radiance.hpp"
#include "starfix/core/frame_file.hpp"
#include "starfix/core/limb.hpp"
#include "starfix/core/time.hpp"
#include "starfix/render/noise.hpp"
#include "starfix/render/rasterizer.hpp"

namespace starfix::render {

struct Pose {
  Epoch t;                        // mid-exposure
  Quat q_i_s = Quat::Identity();  // sensor attitude
  Vec3 r_i = Vec3::Zero();        // sensor position, m (geocentric, inertial axes)
  Vec3 v_i = Vec3::Zero();        // sensor velocity, m/s
  Vec3 w_is_s = Vec3::Zero();     // angular rate of s relative to i, resolved in s (rad/s), for smear
};

struct RenderOptions {
  double mag_max = 8.0;  // faintest catalogue star drawn
  int false_stars = 0;   // objects not in the catalogue, per frame
  double false_mag_min = 3.0;
  double false_mag_max = 7.0;
  bool smear = true;  // integrate the PSF along the motion during the exposure
  bool noise = true;  // false: the image is the expected signal, quantised without noise
  NoiseOptions noise_options;
  // The Earth (for an observer away from the geocentre): occultation, refraction of grazing stars, the disk.
  bool earth = true;
  double min_tangent_height_km = 10.0;  // stars whose rays graze lower are hidden (too dim, too refracted)
  EarthRadiance earth_radiance;         // the night-side disk and the limb glow (surface brightness)
  // Sky background (scattered light, airglow, light pollution of a ground camera), electrons per pixel per
  // exposure at the principal point, changing by sky_gradient_e per image width along a direction drawn from the
  // frame seed (never below 0).
  double sky_background_e = 0.0;
  double sky_gradient_e = 0.0;
};

struct RenderedFrame {
  Pose pose;
  std::uint64_t frame_seed = 0;
  ElectronImage signal;  // expected electrons from the sources, sky and Earth (no dark current)
  DigitalImage image;
  std::vector<TruthStar> truth;
  NoiseReport noise;
};

class FrameRenderer {
 public:
  FrameRenderer(const SensorConfig& sensor, const catalog::SkyIndex& index, std::unique_ptr<StarRasterizer> rasterizer);

  // The sources of a frame and their truth (no drawing): what render() draws.
  std::vector<TruthStar> sources(const Pose& pose, const RenderOptions& o, std::uint64_t frame_seed,
                                 std::vector<StarSpot>* spots = nullptr) const;
  RenderedFrame render(const Pose& pose, std::uint64_t frame_seed, const RenderOptions& o = {});

  const CameraModel& camera() const { return camera_; }
  const SensorConfig& sensor() const { return sensor_; }
  const SensorNoise& noise() const { return noise_; }
  // Relative illumination cos^n(field angle) at a pixel (1 without vignetting).
  double vignetting(const Pixel& p) const;
  StarRasterizer& rasterizer() { return *rasterizer_; }
  const StarRasterizer& rasterizer() const { return *rasterizer_; }

 private:
  SensorConfig sensor_;
  CameraModel camera_;
  const catalog::SkyIndex& index_;
  std::unique_ptr<StarRasterizer> rasterizer_;
  SensorNoise noise_;
  // The Earth's night-side disk and limb glow where they are in the field (an observer above the surface), as a
  // layer of its own: it does not depend on the stars, so render() computes it on a thread while they are placed
  // and drawn, then adds it to them. Only the pixels of its runs are written (and read).
  struct EarthLayer {
    struct Run {
      int y = 0, x0 = 0, x1 = 0;
    };
    std::vector<float> e;   // e[y * width + x] within a run
    std::vector<Run> runs;  // the rows' stretches that the disk or the glow may reach
  };
  bool earth_in_view(const Pose& pose) const;  // the disk or the glow may reach the field
  void earth_layer(EarthLayer& layer, const Pose& pose, const RenderOptions& o) const;  // for a pose where it may
  static void add_layer(const EarthLayer& layer, ElectronImage& signal);
  EarthLayer earth_;  // reused from frame to frame
  // The sky background of RenderOptions, then the relative illumination over the whole image.
  void add_sky_and_vignetting(ElectronImage& signal, const RenderOptions& o, std::uint64_t frame_seed) const;
  std::vector<float> vignetting_;  // relative illumination per pixel (optics.vignetting_exponent); empty: flat
};

// The frame file header for a rendered frame (what write_frame_fits stores besides pixels and truth).
FrameHeader frame_header(const RenderedFrame& f, const SensorConfig& sensor, std::uint64_t sensor_seed);

}  // namespace starfix::render
