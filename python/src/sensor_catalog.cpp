// starfix.Sensor and starfix.Catalog.
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <sstream>

#include "convert.hpp"
#include "objects.hpp"
#include "starfix/catalog/apparent.hpp"
#include "starfix/catalog/io.hpp"
#include "starfix/config/sensor_yaml.hpp"
#include "starfix/core/sky_direction.hpp"
#include "starfix/core/units.hpp"

namespace starfix::python {

namespace {

Sensor load_sensor(const std::string& path, const py::handle& overrides) {
  require_file(path, "sensor file");
  const std::vector<std::string> sets = override_list(overrides);
  return Sensor{config::load_sensor_config(path, sets), path};
}

Catalog load_catalog(const std::string& path) {
  require_file(path, "catalogue");
  Catalog c;
  c.path = path;
  py::gil_scoped_release release;
  auto stars = std::make_shared<const catalog::Catalog>(catalog::read_catalog_fits(path));
  c.index = std::make_shared<const catalog::SkyIndex>(*stars);
  c.stars = std::move(stars);
  return c;
}

template <class Get>
void sensor_property(py::class_<Sensor>& cls, const char* name, Get get, const char* doc) {
  cls.def_property_readonly(
      name, [get](const Sensor& s) { return get(s.config); }, doc);
}

}  // namespace

void bind_sensor_catalog(py::module_& m) {
  py::class_<Sensor> sensor(m, "Sensor", R"doc(A star sensor: camera geometry, optics, photometry and detector.

Sensor() is the default sensor (assets/sensors/default.yaml: 1024 x 1024 px, 12 deg); Sensor.from_yaml(path,
overrides) reads a sensor file, with overrides as on the command line's --set. Attributes are read-only: make
another sensor with other values.)doc");
  sensor.def(py::init([] { return load_sensor(default_path("default_sensor_path"), py::none()); }),
             "The default sensor (assets/sensors/default.yaml).");
  sensor.def_static(
      "from_yaml", [](const std::string& path, const py::object& overrides) { return load_sensor(path, overrides); },
      py::arg("path"), py::arg("overrides") = py::none(),
      R"doc(Reads a sensor YAML file. overrides: {"detector.read_noise_e": 3, ...}, applied like --set.

Raises FileNotFoundError for a missing file and ValueError for an unknown key, a wrong type or a value out of
range (the message names the file, line and key).)doc");
  sensor.def_readonly("path", &Sensor::path, "The file the sensor was read from.");
  sensor_property(
      sensor, "width_px", [](const SensorConfig& c) { return c.camera.width_px; }, "Image columns.");
  sensor_property(
      sensor, "height_px", [](const SensorConfig& c) { return c.camera.height_px; }, "Image rows.");
  sensor_property(
      sensor, "fov_x_deg", [](const SensorConfig& c) { return c.camera.fov_x_deg; },
      "Full field of view across the columns (deg).");
  sensor_property(
      sensor, "fov_y_deg", [](const SensorConfig& c) { return CameraModel(c.camera).fov_y_rad() / kDeg; },
      "Full field of view across the rows (deg).");
  sensor_property(
      sensor, "focal_px", [](const SensorConfig& c) { return CameraModel(c.camera).focal_px(); },
      "Focal length in pixels (from the field of view).");
  sensor_property(
      sensor, "cx_px", [](const SensorConfig& c) { return CameraModel(c.camera).cx(); },
      "Principal point column (0-based pixel centres).");
  sensor_property(
      sensor, "cy_px", [](const SensorConfig& c) { return CameraModel(c.camera).cy(); },
      "Principal point row (0-based, rows down).");
  sensor_property(
      sensor, "distortion",
      [](const SensorConfig& c) {
        py::dict d;
        d["k1"] = c.camera.k1;
        d["k2"] = c.camera.k2;
        d["p1"] = c.camera.p1;
        d["p2"] = c.camera.p2;
        return d;
      },
      "Brown-Conrady coefficients {k1, k2, p1, p2} on normalised coordinates.");
  sensor_property(
      sensor, "fov_tolerance", [](const SensorConfig& c) { return c.camera.fov_tolerance; },
      "Fraction within which the field of view is known (0: known).");
  sensor_property(
      sensor, "bayer", [](const SensorConfig& c) { return c.camera.bayer; },
      "True for a raw colour mosaic (reduced to luminance before detection).");
  sensor_property(
      sensor, "geometry_only", [](const SensorConfig& c) { return c.geometry_only; },
      "True when the file gives the camera geometry alone (no photometry or detector data).");
  sensor_property(
      sensor, "psf_sigma_px", [](const SensorConfig& c) { return c.optics.psf_sigma_px; }, "Gaussian PSF sigma (px).");
  sensor_property(
      sensor, "exposure_s", [](const SensorConfig& c) { return c.detector.exposure_s; }, "Exposure time (s).");
  sensor_property(
      sensor, "read_noise_e", [](const SensorConfig& c) { return c.detector.read_noise_e; }, "Read noise (e- rms).");
  sensor_property(
      sensor, "full_well_e", [](const SensorConfig& c) { return c.detector.full_well_e; }, "Full-well capacity (e-).");
  sensor_property(
      sensor, "adc_gain_dn_per_e", [](const SensorConfig& c) { return c.detector.adc_gain_dn_per_e; },
      "ADC gain (DN per electron).");
  sensor_property(
      sensor, "adc_offset_dn", [](const SensorConfig& c) { return c.detector.adc_offset_dn; }, "ADC offset (DN).");
  sensor_property(
      sensor, "adc_bits", [](const SensorConfig& c) { return c.detector.adc_bits; }, "ADC bits.");
  sensor_property(
      sensor, "dark_current_e_s", [](const SensorConfig& c) { return c.detector.dark_current_e_s; },
      "Dark current (e-/s per pixel).");
  sensor_property(
      sensor, "pixel_pitch_um", [](const SensorConfig& c) { return c.detector.pixel_pitch_um; }, "Pixel pitch (um).");
  sensor_property(
      sensor, "sensor_seed", [](const SensorConfig& c) { return c.sensor_seed; },
      "Seed of the fixed patterns (DSNU, PRNU, hot pixels).");
  sensor.def(
      "electrons", [](const Sensor& s, double vmag) { return electrons_from_vmag(s.config, vmag); }, py::arg("vmag"),
      "Expected photo-electrons per exposure from a star of V magnitude vmag.");
  sensor.def(
      "to_yaml", [](const Sensor& s) { return config::to_yaml(s.config); },
      "The sensor as YAML text (every key, documented): what the file and overrides amount to.");
  sensor.def("__repr__", [](const Sensor& s) {
    std::ostringstream os;
    os << "Sensor(" << s.config.camera.width_px << "x" << s.config.camera.height_px << " px, fov_x "
       << s.config.camera.fov_x_deg << " deg" << (s.config.geometry_only ? ", geometry only" : "") << ", from "
       << s.path << ")";
    return os.str();
  });

  py::class_<Catalog> cat(m, "Catalog", R"doc(A star catalogue (the project's FITS catalogue) and its sky index.

Catalog() reads the built catalogue (build/data/catalog_v8.fits, or the installed one; $STARFIX_CATALOG
overrides); Catalog(path) reads another. Read once, it is shared by every renderer and pipeline made from it.)doc");
  cat.def(py::init([](const py::object& path) {
            return load_catalog(path.is_none() ? default_path("default_catalog_path") : path.cast<std::string>());
          }),
          py::arg("path") = py::none(), "Reads a catalogue FITS file (None: the default catalogue).");
  cat.def_readonly("path", &Catalog::path, "The file the catalogue was read from.");
  cat.def(
      "__len__", [](const Catalog& c) { return c.stars->stars.size(); }, "Number of stars.");
  cat.def_property_readonly(
      "epoch_jyear", [](const Catalog& c) { return c.stars->epoch_jyear; },
      "Reference epoch of the positions (Julian year).");
  cat.def_property_readonly(
      "mag_limit", [](const Catalog& c) { return c.stars->mag_limit; }, "V limit the catalogue was built to.");
  cat.def_property_readonly(
      "source", [](const Catalog& c) { return c.stars->source; }, "Where the stars came from.");
  cat.def(
      "cone",
      [](const Catalog& c, double ra_deg, double dec_deg, double radius_deg, double mag_max, const py::object& epoch,
         const py::object& v_i) {
        if (!(radius_deg > 0.0 && radius_deg <= 180.0))
          raise_value_error("radius_deg: " + std::to_string(radius_deg) + " (expected 0 < radius_deg <= 180)");
        const Vec3 centre = catalog::unit_vector(ra_deg * kDeg, dec_deg * kDeg);
        std::vector<catalog::FoundStar> found;
        if (epoch.is_none()) {
          if (!v_i.is_none()) raise_value_error("v_i: an observer velocity needs an epoch");
          found = c.index->cone(centre, radius_deg * kDeg, mag_max);
        } else {
          const catalog::ApparentPlace ap(epoch_from(epoch, "epoch"), vec3_from(v_i, "v_i"));
          py::gil_scoped_release release;
          found = c.index->cone(centre, radius_deg * kDeg, mag_max, ap);
        }
        std::vector<std::int64_t> id;
        std::vector<double> ra, dec, vmag;
        for (const auto& s : found) {
          id.push_back(s.id);
          ra.push_back(ra_deg_of(s.u_i));
          dec.push_back(dec_deg_of(s.u_i));
          vmag.push_back(s.vmag);
        }
        py::dict out;
        out["id"] = to_numpy(std::move(id));
        out["ra_deg"] = to_numpy(std::move(ra));
        out["dec_deg"] = to_numpy(std::move(dec));
        out["vmag"] = to_numpy(std::move(vmag));
        return out;
      },
      py::arg("ra_deg"), py::arg("dec_deg"), py::arg("radius_deg"), py::arg("mag_max") = 8.0,
      py::arg("epoch") = py::none(), py::arg("v_i") = py::none(),
      R"doc(The stars within radius_deg of (ra_deg, dec_deg) with V <= mag_max, brightest first.

Returns a dict of numpy arrays: id (int64), ra_deg, dec_deg, vmag. epoch None: the catalogue places (ICRS at the
catalogue's epoch). epoch (ISO-8601 UTC text or a datetime): the apparent places at that epoch for a geocentric
observer (proper motion, parallax, annual aberration), moving with v_i (m/s, inertial) when given: the directions
`render` draws.)doc");
  cat.def("__repr__", [](const Catalog& c) {
    return "Catalog(" + std::to_string(c.stars->stars.size()) + " stars, from " + c.path + ")";
  });
}

}  // namespace starfix::python
