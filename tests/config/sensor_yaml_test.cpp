#include "starfix/config/sensor_yaml.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "starfix/config/error.hpp"
#include "support/default_files.hpp"

namespace starfix::config {
namespace {

class SensorConfigFile : public ::testing::Test {
 protected:
  // The default sensor file with the line that starts with `key:` (after indentation) replaced by `line`
  // (an empty line deletes it), or with `line` appended when no such key exists.
  std::string variant(const std::string& name, const std::string& key, const std::string& line) {
    std::ifstream in(test::default_sensor_file());
    std::string text, l;
    bool replaced = false;
    while (std::getline(in, l)) {
      const auto first = l.find_first_not_of(' ');
      if (!replaced && first != std::string::npos && l.compare(first, key.size() + 1, key + ":") == 0) {
        if (!line.empty()) text += l.substr(0, first) + line + "\n";
        replaced = true;
      } else {
        text += l + "\n";
      }
    }
    if (!replaced) text += line + "\n";
    return write(name, text);
  }
  // Line number (1-based) of `key:` in a file.
  static int line_of(const std::string& path, const std::string& key) {
    std::ifstream in(path);
    std::string l;
    for (int n = 1; std::getline(in, l); ++n)
      if (l.find(key + ":") != std::string::npos) return n;
    return -1;
  }
  std::string write(const std::string& name, const std::string& text) {
    const auto path = std::filesystem::temp_directory_path() / ("starfix_config_test_" + name + ".yaml");
    std::ofstream(path) << text;
    return path.string();
  }
  // Loads and returns the error message ("" when it loaded).
  std::string error_of(const std::string& path, const std::vector<std::string>& sets = {}) {
    try {
      load_sensor_config(path, sets);
    } catch (const ConfigError& e) {
      return e.what();
    }
    return "";
  }
};

TEST_F(SensorConfigFile, DefaultAssetIsTheDesignPoint) {
  // models.md section 6, except the read noise (13 e- there; docs/refraction.md says why 5).
  const SensorConfig c = config::load_sensor_config(test::default_sensor_file());
  const SensorConfig d;
  EXPECT_EQ(c.camera.width_px, 1024);
  EXPECT_DOUBLE_EQ(c.camera.fov_x_deg, 12.0);
  EXPECT_DOUBLE_EQ(c.optics.psf_sigma_px, 0.8);
  EXPECT_DOUBLE_EQ(c.detector.read_noise_e, 5.0);
  EXPECT_DOUBLE_EQ(c.detector.adc_gain_dn_per_e, 0.30);
  // The asset and the struct defaults agree, so a partial file means "the design point, except ...".
  EXPECT_EQ(to_yaml(c), to_yaml(d));
}

TEST_F(SensorConfigFile, LowNoiseAssetIsTheDefaultButForThreeKeys) {
  // docs/e2e.md compares it with the default sensor: the read noise, the dark current and the aperture alone differ.
  SensorConfig c = config::load_sensor_config(std::string(STARFIX_SOURCE_DIR) + "/assets/sensors/low_noise_f1.yaml");
  EXPECT_DOUBLE_EQ(c.detector.read_noise_e, 1.0);
  EXPECT_DOUBLE_EQ(c.detector.dark_current_e_s, 1.0);
  EXPECT_DOUBLE_EQ(c.optics.aperture_cm2, 5.76);
  const SensorConfig d;
  c.detector.read_noise_e = d.detector.read_noise_e;
  c.detector.dark_current_e_s = d.detector.dark_current_e_s;
  c.optics.aperture_cm2 = d.optics.aperture_cm2;
  EXPECT_EQ(to_yaml(c), to_yaml(d));
}

TEST_F(SensorConfigFile, MissingFileIsNamed) {
  const std::string msg = error_of("/nonexistent/sensor.yaml");
  EXPECT_NE(msg.find("/nonexistent/sensor.yaml"), std::string::npos) << msg;
  EXPECT_NE(msg.find("no such"), std::string::npos) << msg;
}

TEST_F(SensorConfigFile, WrongTypeNamesFileLineAndKey) {
  const std::string path = variant("type", "fov_x_deg", "fov_x_deg: wide");
  const std::string msg = error_of(path);
  EXPECT_NE(msg.find(path + ":" + std::to_string(line_of(path, "fov_x_deg"))), std::string::npos) << msg;
  EXPECT_NE(msg.find("camera.fov_x_deg"), std::string::npos) << msg;
  EXPECT_NE(msg.find("'wide'"), std::string::npos) << msg;
}

TEST_F(SensorConfigFile, OutOfRangeNamesKeyAndRange) {
  const std::string path = variant("range", "quantum_efficiency", "quantum_efficiency: 1.5");
  const std::string msg = error_of(path);
  EXPECT_NE(msg.find(path + ":" + std::to_string(line_of(path, "quantum_efficiency"))), std::string::npos) << msg;
  EXPECT_NE(msg.find("detector.quantum_efficiency"), std::string::npos) << msg;
  EXPECT_NE(msg.find("out of range [0, 1]"), std::string::npos) << msg;
}

TEST_F(SensorConfigFile, UnknownKeyIsAnError) {
  const std::string path = variant("unknown", "psf_sigma_px", "psf_sigma_px: 0.8\n  focal_mm: 26.8");
  const std::string msg = error_of(path);
  EXPECT_NE(msg.find(path + ":" + std::to_string(line_of(path, "focal_mm"))), std::string::npos) << msg;
  EXPECT_NE(msg.find("unknown key 'optics.focal_mm'"), std::string::npos) << msg;
  const std::string top = variant("unknown_top", "sensor_sed", "sensor_sed: 3");
  EXPECT_NE(error_of(top).find("unknown key 'sensor_sed'"), std::string::npos);
}

TEST_F(SensorConfigFile, IntegerKeysRejectFractions) {
  const std::string path = variant("int", "adc_bits", "adc_bits: 12.5");
  EXPECT_NE(error_of(path).find("detector.adc_bits"), std::string::npos);
}

TEST_F(SensorConfigFile, SyntaxErrorGivesLine) {
  const std::string path = write("syntax", "camera:\n  width_px: 1024\n   height_px: [1\n");
  const std::string msg = error_of(path);
  EXPECT_NE(msg.find(path + ":"), std::string::npos) << msg;
  EXPECT_NE(msg.find("syntax"), std::string::npos) << msg;
}

TEST_F(SensorConfigFile, CrossFieldValidation) {
  const std::string path = variant("cross", "hot_pixel_min_factor", "hot_pixel_min_factor: 200");
  EXPECT_NE(error_of(path).find("hot_pixel_min_factor"), std::string::npos);
}

TEST_F(SensorConfigFile, MissingKeyIsNamed) {
  const std::string path = variant("missing", "read_noise_e", "");
  const std::string msg = error_of(path);
  EXPECT_NE(msg.find(path + ": missing key 'detector.read_noise_e'"), std::string::npos) << msg;
  const std::string no_section = write("no_section", "camera:\n  width_px: 1024\n");
  EXPECT_NE(error_of(no_section).find("missing key 'camera.height_px'"), std::string::npos);
}

TEST_F(SensorConfigFile, SetOverridesAValue) {
  const SensorConfig c =
      config::load_sensor_config(test::default_sensor_file(), {"detector.read_noise_e=7.5", "optics.psf_sigma_px=0.6"});
  EXPECT_DOUBLE_EQ(c.detector.read_noise_e, 7.5);
  EXPECT_DOUBLE_EQ(c.optics.psf_sigma_px, 0.6);
  EXPECT_NE(error_of(test::default_sensor_file(), {"detector.readnoise=7"}).find("unknown key 'detector.readnoise'"),
            std::string::npos);
  EXPECT_NE(error_of(test::default_sensor_file(), {"detector.read_noise_e"}).find("expected key=value"),
            std::string::npos);
  EXPECT_NE(error_of(test::default_sensor_file(), {"detector.read_noise_e=-1"}).find("out of range"),
            std::string::npos);
}

TEST_F(SensorConfigFile, GeometryOnlyFileIsASensor) {
  // A real camera's user knows its size and roughly its field of view: that alone is a sensor.
  const std::string path = write("geometry",
                                 "camera:\n  width_px: 1280\n  height_px: 960\n  fov_x_deg: 13.5\n"
                                 "  fov_tolerance: 0.1\n  k1: 0.05\n");
  const SensorConfig c = load_sensor_config(path);
  EXPECT_TRUE(c.geometry_only);
  EXPECT_EQ(c.camera.width_px, 1280);
  EXPECT_EQ(c.camera.height_px, 960);
  EXPECT_DOUBLE_EQ(c.camera.fov_tolerance, 0.1);
  EXPECT_DOUBLE_EQ(c.camera.k1, 0.05);
  EXPECT_DOUBLE_EQ(c.camera.cx_px, -1.0);  // the image centre
  // Written back, it stays geometry-only and reads the same.
  const SensorConfig d = load_sensor_config(write("geometry_back", to_yaml(c)));
  EXPECT_TRUE(d.geometry_only);
  EXPECT_EQ(to_yaml(c), to_yaml(d));
  EXPECT_EQ(to_yaml(c).find("detector"), std::string::npos);
  // The default file is a whole device.
  EXPECT_FALSE(load_sensor_config(test::default_sensor_file()).geometry_only);
}

TEST_F(SensorConfigFile, PartlyGivenDeviceNamesWhatIsMissing) {
  // Once any device section is given, all are: a file with optics but no detector would misdescribe the device.
  const std::string path = write("partial",
                                 "camera:\n  width_px: 1024\n  height_px: 768\n  fov_x_deg: 11\n"
                                 "  cx_px: -1\n  cy_px: -1\n  k1: 0\n  k2: 0\n  p1: 0\n  p2: 0\n"
                                 "optics:\n  aperture_cm2: 3\n  transmission: 0.7\n  psf_sigma_px: 1\n");
  const std::string msg = error_of(path);
  EXPECT_NE(msg.find("missing section 'photometry'"), std::string::npos) << msg;
  // The geometry-only file still needs the field of view.
  EXPECT_NE(error_of(write("no_fov", "camera:\n  width_px: 1024\n  height_px: 768\n")).find("camera.fov_x_deg"),
            std::string::npos);
}

TEST_F(SensorConfigFile, VignettingIsOptional) {
  EXPECT_DOUBLE_EQ(load_sensor_config(test::default_sensor_file()).optics.vignetting_exponent, 0.0);
  const SensorConfig c = load_sensor_config(test::default_sensor_file(), {"optics.vignetting_exponent=4"});
  EXPECT_DOUBLE_EQ(c.optics.vignetting_exponent, 4.0);
  EXPECT_NE(to_yaml(c).find("vignetting_exponent: 4"), std::string::npos);
}

}  // namespace
}  // namespace starfix::config
