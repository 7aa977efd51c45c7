#include "starfix/config/sensor_yaml.hpp"

#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <limits>

#include "yaml_section.hpp"

namespace starfix::config {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
}

SensorConfig load_sensor_config(const std::string& path, const std::vector<std::string>& overrides) {
  if (path.empty()) throw ConfigError("no sensor file given");
  const YAML::Node root = load_yaml_with_overrides(path, overrides);
  // A sensor file describes either a whole device, every key given (a silently defaulted read noise would
  // misdescribe it), or a camera's geometry alone (a real camera without a photometric data sheet: the pipeline
  // then measures what it needs from the images). --set overrides any key.
  ConfigSection top(root, std::make_shared<const std::string>(path), "", /*required=*/true);
  SensorConfig c;
  const bool device = top.has("optics") || top.has("photometry") || top.has("detector");
  c.geometry_only = !device;

  ConfigSection cam = top.section("camera");
  cam.read("width_px", c.camera.width_px, 8, 16384);
  cam.read("height_px", c.camera.height_px, 8, 16384);
  cam.read("fov_x_deg", c.camera.fov_x_deg, 0.1, 120.0);
  // The principal point and distortion default to the centre and none when a geometry-only file leaves them out.
  cam.set_required(device);
  cam.read("cx_px", c.camera.cx_px, -1.0, 16384.0);
  cam.read("cy_px", c.camera.cy_px, -1.0, 16384.0);
  cam.read("k1", c.camera.k1, -1.0, 1.0);
  cam.read("k2", c.camera.k2, -1.0, 1.0);
  cam.read("p1", c.camera.p1, -0.1, 0.1);
  cam.read("p2", c.camera.p2, -0.1, 0.1);
  cam.set_required(false);
  cam.read("fov_tolerance", c.camera.fov_tolerance, 0.0, 0.3);
  cam.read("bayer", c.camera.bayer);
  cam.finish();

  if (device) {
    ConfigSection opt = top.section("optics");
    opt.read("aperture_cm2", c.optics.aperture_cm2, 1e-3, 1e4);
    opt.read("transmission", c.optics.transmission, 0.0, 1.0);
    opt.read("psf_sigma_px", c.optics.psf_sigma_px, 0.2, 10.0);
    opt.set_required(false);
    opt.read("vignetting_exponent", c.optics.vignetting_exponent, 0.0, 20.0);
    opt.finish();

    ConfigSection ph = top.section("photometry");
    ph.read("v0_photon_flux_s_cm2", c.photometry.v0_photon_flux_s_cm2, 1.0, 1e9);
    ph.finish();

    ConfigSection det = top.section("detector");
    auto& d = c.detector;
    det.read("exposure_s", d.exposure_s, 1e-6, 100.0);
    det.read("quantum_efficiency", d.quantum_efficiency, 0.0, 1.0);
    det.read("full_well_e", d.full_well_e, 1.0, 1e7);
    det.read("read_noise_e", d.read_noise_e, 0.0, 1e4);
    det.read("dark_current_e_s", d.dark_current_e_s, 0.0, 1e7);
    det.read("dsnu_e", d.dsnu_e, 0.0, 1e4);
    det.read("prnu", d.prnu, 0.0, 0.5);
    det.read("hot_pixel_fraction", d.hot_pixel_fraction, 0.0, 0.1);
    det.read("hot_pixel_min_factor", d.hot_pixel_min_factor, 1.0, 1e6);
    det.read("hot_pixel_max_factor", d.hot_pixel_max_factor, 1.0, 1e6);
    det.read("adc_gain_dn_per_e", d.adc_gain_dn_per_e, 1e-4, 1e3);
    det.read("adc_offset_dn", d.adc_offset_dn, 0.0, 65535.0);
    det.read("adc_bits", d.adc_bits, 1, 16);
    det.read("cosmic_ray_rate_cm2_s", d.cosmic_ray_rate_cm2_s, 0.0, kInf);
    det.read("pixel_pitch_um", d.pixel_pitch_um, 0.1, 1000.0);
    det.finish();
  }

  top.set_required(device);
  top.read("sensor_seed", c.sensor_seed);
  top.finish();

  if (const std::string err = c.validate(); !err.empty()) throw ConfigError(path + ": " + err);
  return c;
}

std::string to_yaml(const SensorConfig& c) {
  YAML::Emitter out;
  out.SetDoublePrecision(15);  // 12.2 prints as 12.2, not 12.199999999999999; 15 digits keep any fitted value
  out << YAML::BeginMap;
  out << YAML::Key << "camera" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "width_px" << YAML::Value << c.camera.width_px;
  out << YAML::Key << "height_px" << YAML::Value << c.camera.height_px;
  out << YAML::Key << "fov_x_deg" << YAML::Value << c.camera.fov_x_deg;
  out << YAML::Key << "cx_px" << YAML::Value << c.camera.cx_px;
  out << YAML::Key << "cy_px" << YAML::Value << c.camera.cy_px;
  out << YAML::Key << "k1" << YAML::Value << c.camera.k1 << YAML::Key << "k2" << YAML::Value << c.camera.k2;
  out << YAML::Key << "p1" << YAML::Value << c.camera.p1 << YAML::Key << "p2" << YAML::Value << c.camera.p2;
  if (c.camera.fov_tolerance > 0.0) out << YAML::Key << "fov_tolerance" << YAML::Value << c.camera.fov_tolerance;
  if (c.camera.bayer) out << YAML::Key << "bayer" << YAML::Value << true;
  out << YAML::EndMap;
  if (c.geometry_only) {
    out << YAML::EndMap;
    return std::string(out.c_str()) + "\n";
  }
  out << YAML::Key << "optics" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "aperture_cm2" << YAML::Value << c.optics.aperture_cm2;
  out << YAML::Key << "transmission" << YAML::Value << c.optics.transmission;
  out << YAML::Key << "psf_sigma_px" << YAML::Value << c.optics.psf_sigma_px;
  if (c.optics.vignetting_exponent > 0.0)
    out << YAML::Key << "vignetting_exponent" << YAML::Value << c.optics.vignetting_exponent;
  out << YAML::EndMap;
  out << YAML::Key << "photometry" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "v0_photon_flux_s_cm2" << YAML::Value << c.photometry.v0_photon_flux_s_cm2;
  out << YAML::EndMap;
  const auto& d = c.detector;
  out << YAML::Key << "detector" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "exposure_s" << YAML::Value << d.exposure_s;
  out << YAML::Key << "quantum_efficiency" << YAML::Value << d.quantum_efficiency;
  out << YAML::Key << "full_well_e" << YAML::Value << d.full_well_e;
  out << YAML::Key << "read_noise_e" << YAML::Value << d.read_noise_e;
  out << YAML::Key << "dark_current_e_s" << YAML::Value << d.dark_current_e_s;
  out << YAML::Key << "dsnu_e" << YAML::Value << d.dsnu_e;
  out << YAML::Key << "prnu" << YAML::Value << d.prnu;
  out << YAML::Key << "hot_pixel_fraction" << YAML::Value << d.hot_pixel_fraction;
  out << YAML::Key << "hot_pixel_min_factor" << YAML::Value << d.hot_pixel_min_factor;
  out << YAML::Key << "hot_pixel_max_factor" << YAML::Value << d.hot_pixel_max_factor;
  out << YAML::Key << "adc_gain_dn_per_e" << YAML::Value << d.adc_gain_dn_per_e;
  out << YAML::Key << "adc_offset_dn" << YAML::Value << d.adc_offset_dn;
  out << YAML::Key << "adc_bits" << YAML::Value << d.adc_bits;
  out << YAML::Key << "cosmic_ray_rate_cm2_s" << YAML::Value << d.cosmic_ray_rate_cm2_s;
  out << YAML::Key << "pixel_pitch_um" << YAML::Value << d.pixel_pitch_um;
  out << YAML::EndMap;
  out << YAML::Key << "sensor_seed" << YAML::Value << c.sensor_seed;
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

}  // namespace starfix::config
