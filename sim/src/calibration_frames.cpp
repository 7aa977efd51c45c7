#include "starfix/sim/calibration_frames.hpp"

#include <stdexcept>

#include "starfix/render/noise.hpp"

namespace starfix::sim {

starid::DetectorCalibration take_calibration_frames(const SensorConfig& sensor, const CalibrationPlan& plan) {
  if (plan.dark_frames < 2 || plan.flat_frames < 2)
    throw std::invalid_argument("calibration: at least 2 dark and 2 flat frames are needed");
  if (!(plan.flat_level > 0.0 && plan.flat_level < 1.0))
    throw std::invalid_argument("calibration: the flat level must be a fraction of the full well in (0, 1)");
  const render::SensorNoise detector(sensor);
  const int w = sensor.camera.width_px, h = sensor.camera.height_px;
  render::ElectronImage light;
  light.width = w;
  light.height = h;
  light.e.assign(static_cast<std::size_t>(w) * h, 0.0f);
  render::NoiseOptions o;
  o.cosmic_rays = false;  // a mean keeps every hit: real darks would be median-combined or cleaned first
  starid::CalibrationBuilder b;
  auto add = [&](bool flat, int k) {
    const std::uint64_t frame_seed = plan.seed * 1000003ULL + (flat ? 500000ULL : 0ULL) + static_cast<std::uint64_t>(k);
    render::DigitalImage img = detector.apply(light, frame_seed, o);
    const cv::Mat dn(h, w, CV_16U, img.dn.data());
    flat ? b.add_flat(dn) : b.add_dark(dn);
  };
  for (int k = 0; k < plan.dark_frames; ++k) add(false, k);
  light.e.assign(light.e.size(), static_cast<float>(plan.flat_level * sensor.detector.full_well_e));
  for (int k = 0; k < plan.flat_frames; ++k) add(true, k);
  return b.finish();
}

}  // namespace starfix::sim
