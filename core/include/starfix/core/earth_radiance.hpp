#pragma once
// The Earth's night side as a star sensor sees it: the disk and the limb glow above it as surface brightness in V
// magnitudes per square arcsecond, the stars' photometric scale (electrons_from_vmag), so that every sensor gets
// them through its own aperture, transmission, quantum efficiency and exposure, as it gets the stars. The glow
// falls as exp(-h / H) with the height h of the ray's closest approach to the ellipsoid, to nothing at its top.
#include "starfix/core/sensor_config.hpp"

namespace starfix {

constexpr double kLimbGlowScaleHeight_m = 8000.0;
constexpr double kLimbGlowTop_m = 150e3;

struct EarthRadiance {
  // A cloud deck under a full moon is ~15.6 (albedo 0.8, Lambertian, 0.25 lux: 0.064 cd/m^2, with 1 cd/m^2 at
  // 12.58 V mag/arcsec^2), a moonless night side ~6 magnitudes fainter (the airglow): a bright night, the stress
  // case. The default sensor gets 301.6 and 151.2 e- per pixel, the renderer's fixed 300 and 150 e- before it
  // took each sensor's photometry.
  double disk_mag_arcsec2 = 15.6;
  double glow_mag_arcsec2 = 16.35;  // the glow at h = 0
};

// Electrons per pixel per exposure from a surface of brightness mag_arcsec2, for the pixel at the principal point:
// a V = mag_arcsec2 star's electrons times the pixel's solid angle in arcsec^2 (focal_px from the camera).
double electrons_per_pixel(const SensorConfig& sensor, double focal_px, double mag_arcsec2);

// The Earth in one sensor's electrons.
struct EarthSignal {
  double disk_e = 0.0;  // per pixel per exposure, where the ray meets the ellipsoid
  double glow_e = 0.0;  // at the limb (h -> 0+)
  // Along a ray whose closest approach is h_m above the ellipsoid (<= 0: it meets the disk).
  double at_height(double h_m) const;
};
EarthSignal earth_signal(const SensorConfig& sensor, double focal_px, const EarthRadiance& radiance);

}  // namespace starfix
