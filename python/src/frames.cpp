// starfix.Frame, starfix.Renderer / starfix.render, starfix.read_frame, starfix.detect and the pose helpers.
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <cmath>
#include <mutex>
#include <sstream>
#include <variant>

#include "convert.hpp"
#include "objects.hpp"
#include "starfix/core/units.hpp"
#include "starfix/pipeline/sensor_options.hpp"
#include "starfix/render/frame_renderer.hpp"
#include "starfix/render/rasterizer.hpp"
#include "starfix/sim/poses.hpp"
#include "starfix/sim/render_batch.hpp"
#include "starfix/starid/extract.hpp"
#include "starfix/starid/image_file.hpp"

namespace starfix::python {

namespace {

// An unknown name is the caller's ValueError; a backend that cannot start stays a RuntimeError (its one line).
std::unique_ptr<render::StarRasterizer> make_rasterizer(const std::string& name, const SensorConfig& s) {
  try {
    return render::make_rasterizer(name, s.camera.width_px, s.camera.height_px, s.optics.psf_sigma_px).rasterizer;
  } catch (const std::invalid_argument& e) {
    raise_value_error(e.what());
  }
}

// A renderer for one sensor and catalogue: the fixed-pattern noise maps and the rasteriser's context are made once.
// One frame at a time (the rasteriser is one context); several Renderers render in parallel.
class Renderer {
 public:
  Renderer(const Sensor& sensor, const Catalog& catalog, const std::string& rasterizer)
      : sensor_(checked(sensor)),
        catalog_(catalog),
        renderer_(sensor.config, *catalog.index, make_rasterizer(rasterizer, sensor.config)) {}

  Frame render(const render::Pose& pose, std::uint64_t seed, const render::RenderOptions& o) {
    std::lock_guard<std::mutex> lock(mutex_);
    render::RenderedFrame f = renderer_.render(pose, seed, o);
    Frame out;
    out.width = f.image.width;
    out.height = f.image.height;
    out.header = render::frame_header(f, sensor_, sensor_.sensor_seed);
    out.camera = renderer_.camera();
    out.keywords = frame_keywords(*out.header, renderer_.camera(), static_cast<int>(f.truth.size()));
    std::erase_if(out.keywords, [](const FitsKeyword& k) { return k.name == "COMMENT"; });
    out.truth = std::move(f.truth);
    out.dn = std::make_shared<std::vector<std::uint16_t>>(std::move(f.image.dn));
    return out;
  }
  const SensorConfig& sensor() const { return sensor_; }
  std::string rasterizer() const { return renderer_.rasterizer().description(); }

 private:
  static const SensorConfig& checked(const Sensor& s) {
    if (s.config.geometry_only)
      raise_value_error("sensor " + s.path + ": geometry only (no optics, photometry or detector): cannot render");
    return s.config;
  }
  SensorConfig sensor_;
  Catalog catalog_;  // holds the sky index the renderer reads
  render::FrameRenderer renderer_;
  std::mutex mutex_;
};

render::Pose pose_from(const py::handle& q_i_s, const py::handle& r_i, const py::handle& v_i,
                       const py::handle& time_utc, const py::handle& w_is_s) {
  render::Pose p;
  p.q_i_s = quat_from(q_i_s, "q_i_s");
  p.r_i = vec3_from(r_i, "r_i");
  p.v_i = vec3_from(v_i, "v_i");
  p.t = epoch_from(time_utc, "time_utc");
  p.w_is_s = vec3_from(w_is_s, "w_is_s");
  if (p.r_i.norm() != 0.0 && p.r_i.norm() < 6.3e6)
    raise_value_error("r_i: " + std::to_string(p.r_i.norm()) +
                      " m from the geocentre, inside the Earth (give metres, inertial axes; None: the geocentre)");
  return p;
}

Frame render_frame(Renderer& r, const py::handle& q_i_s, const py::handle& r_i, const py::handle& v_i,
                   const py::handle& time_utc, std::uint64_t seed, bool noise, bool earth, int false_stars,
                   const py::handle& w_is_s, double mag_max, double sky_e, double sky_gradient_e) {
  const render::Pose pose = pose_from(q_i_s, r_i, v_i, time_utc, w_is_s);
  if (false_stars < 0) raise_value_error("false_stars: " + std::to_string(false_stars) + " (expected >= 0)");
  if (sky_e < 0.0) raise_value_error("sky_e: " + std::to_string(sky_e) + " (expected >= 0)");
  render::RenderOptions o;
  o.noise = noise;
  o.earth = earth;
  o.false_stars = false_stars;
  o.mag_max = mag_max;
  o.sky_background_e = sky_e;
  o.sky_gradient_e = sky_gradient_e;
  py::gil_scoped_release release;
  return r.render(pose, seed, o);
}

py::object keyword_value(const FitsKeyword& k) {
  return std::visit([](const auto& v) { return py::object(py::cast(v)); }, k.value);
}

py::dict truth_dict(const std::vector<TruthStar>& truth) {
  py::dict out;
  std::vector<std::int64_t> id;
  for (const auto& t : truth) id.push_back(t.id);
  out["id"] = to_numpy(std::move(id));
  for (const TruthColumn& c : truth_columns()) {
    std::string name = c.name;
    for (char& ch : name) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
    std::vector<double> v;
    for (const auto& t : truth) v.push_back(c.get(t));
    // Each column in its FITS type (1J int32, 1E float32, 1D float64): a rendered frame's truth is what its file
    // will hold.
    const std::string form = c.form;
    if (form == "1J") {
      std::vector<std::int32_t> iv(v.begin(), v.end());
      out[py::str(name)] = to_numpy(std::move(iv));
    } else if (form == "1E") {
      std::vector<float> fv(v.begin(), v.end());
      out[py::str(name)] = to_numpy(std::move(fv));
    } else {
      out[py::str(name)] = to_numpy(std::move(v));
    }
  }
  return out;
}

// The image of a Frame or of an array, checked against the sensor, in its own pixel type (as_float converts).
cv::Mat pixels_of(const py::handle& image, const SensorConfig& s, py::object& keep) {
  if (py::isinstance<Frame>(image)) {
    const Frame& f = image.cast<const Frame&>();
    if (f.width != s.camera.width_px || f.height != s.camera.height_px) {
      std::ostringstream msg;
      msg << "image: frame of " << f.width << "x" << f.height << ", the sensor " << s.camera.width_px << "x"
          << s.camera.height_px;
      raise_value_error(msg.str());
    }
    keep = py::reinterpret_borrow<py::object>(image);
    return cv::Mat(f.height, f.width, CV_16UC1, f.dn->data());
  }
  return image_from(image, s.camera.width_px, s.camera.height_px, keep);
}

}  // namespace

cv::Mat frame_pixels(const py::handle& image, const SensorConfig& s, py::object& keep) {
  return pixels_of(image, s, keep);
}

void bind_frames(py::module_& m) {
  py::class_<Frame> frame(m, "Frame", R"doc(One star-sensor frame: pixels, pose header, truth and FITS keywords.

Made by render() and read_frame(). frame.image is the frame's own pixel buffer (writable, never copied: every
access is a view of the same memory), frame.write_fits(path) writes it as `starfix render` does.)doc");
  frame.def_property_readonly(
      "image",
      [](py::object self) {
        const Frame& f = self.cast<const Frame&>();
        return py::array_t<std::uint16_t>({f.height, f.width}, f.dn->data(), self);
      },
      "Pixels, numpy uint16 of shape (height, width), row 0 at the top (y down), x along columns.");
  frame.def_readonly("width", &Frame::width, "Columns.");
  frame.def_readonly("height", &Frame::height, "Rows.");
  frame.def_readonly("path", &Frame::path, "The file the frame was read from (empty for a rendered frame).");
  frame.def_property_readonly(
      "truth", [](const Frame& f) { return truth_dict(f.truth); },
      "The TRUTH table as a dict of numpy arrays in the file's column types, keyed by its column names in lower "
      "case: id, x, y (px, 0-based), "
      "flux_e, vmag, flags (1 false star, 2 partly outside, 4 saturated), ra, dec (deg, apparent), refracted, h_g_km, "
      "refraction_arcsec. Empty arrays for a file without truth.");
  frame.def_property_readonly(
      "wcs_header",
      [](const Frame& f) {
        py::dict d;
        for (const auto& k : f.keywords) d[py::str(k.name)] = keyword_value(k);
        return d;
      },
      "The primary header's keywords (TAN WCS, DATE-OBS/DATE-AVG, EXPTIME, pose QW..QZ, POS_*, VEL_*, seeds) as a "
      "dict of int, float, str or bool; structural keywords and comments left out.");
  frame.def_property_readonly(
      "time_utc",
      [](const Frame& f) -> py::object {
        if (!f.header) return py::none();
        return py::str(f.header->t_mid.iso8601_utc(6));
      },
      "Mid-exposure UTC (ISO-8601), None without a starfix header.");
  frame.def_property_readonly(
      "q_i_s",
      [](const Frame& f) -> py::object {
        if (!f.header) return py::none();
        return quat_to_numpy(f.header->q_i_s);
      },
      "Attitude q_i_s (w, x, y, z) of the header (the truth for a rendered frame), None without one.");
  frame.def_property_readonly(
      "r_i",
      [](const Frame& f) -> py::object { return f.header ? py::object(vec3_to_numpy(f.header->r_i)) : py::none(); },
      "Sensor position (m, geocentric inertial), None without a header.");
  frame.def_property_readonly(
      "v_i",
      [](const Frame& f) -> py::object { return f.header ? py::object(vec3_to_numpy(f.header->v_i)) : py::none(); },
      "Sensor velocity (m/s, inertial), None without a header.");
  frame.def(
      "write_fits",
      [](const Frame& f, const std::string& path) {
        if (!f.header || !f.camera)
          raise_value_error("write_fits: this frame has no " + std::string(!f.header ? "starfix header" : "camera") +
                            " (read it with read_frame(path, sensor=...) to give the camera)");
        py::gil_scoped_release release;
        write_frame_fits(path, *f.header, *f.camera, *f.dn, f.truth);
      },
      py::arg("path"),
      "Writes the frame as `starfix render` does (16-bit pixels, TAN WCS, pose keywords, TRUTH table), atomically.");
  frame.def("__repr__", [](const Frame& f) {
    std::ostringstream os;
    os << "Frame(" << f.width << "x" << f.height << ", " << f.truth.size() << " truth rows";
    if (f.header) os << ", " << f.header->t_mid.iso8601_utc(3);
    if (!f.path.empty()) os << ", " << f.path;
    os << ")";
    return os.str();
  });

  py::class_<Renderer>(m, "Renderer", R"doc(Renders frames of one sensor from one catalogue.

The fixed-pattern noise maps and the rasteriser are made once, so a Renderer is the fast way to render many
frames; render() makes a Renderer for one frame. One frame at a time per Renderer (the GIL is released: give each
thread its own Renderer to render in parallel).)doc")
      .def(py::init([](const Sensor& s, const Catalog& c, const std::string& rasterizer) {
             py::gil_scoped_release release;
             return std::make_unique<Renderer>(s, c, rasterizer);
           }),
           py::arg("sensor"), py::arg("catalog"), py::arg("rasterizer") = "auto",
           "rasterizer: 'auto' (as `starfix render`: a GPU through EGL, else OSMesa, else EGL on the CPU, else cpu), "
           "'egl', 'osmesa' or 'cpu'.")
      .def_property_readonly("rasterizer", &Renderer::rasterizer,
                             "The backend drawing the stars and its GL context, e.g. 'osmesa (Mesa/X.org, llvmpipe "
                             "(...), OpenGL 4.5 ...)'.")
      .def("render", &render_frame, py::arg("q_i_s"), py::arg("r_i"), py::arg("v_i"), py::arg("time_utc"),
           py::arg("seed") = 0, py::arg("noise") = true, py::arg("earth") = true, py::arg("false_stars") = 0,
           py::arg("w_is_s") = py::none(), py::arg("mag_max") = 8.0, py::arg("sky_e") = 0.0,
           py::arg("sky_gradient_e") = 0.0, "The same as starfix.render() with this renderer's sensor and catalogue.");

  m.def(
      "render",
      [](const Sensor& s, const Catalog& c, const py::object& q_i_s, const py::object& r_i, const py::object& v_i,
         const py::object& time_utc, std::uint64_t seed, bool noise, bool earth, int false_stars,
         const py::object& w_is_s, double mag_max, double sky_e, double sky_gradient_e, const std::string& rasterizer) {
        std::unique_ptr<Renderer> r;
        {
          py::gil_scoped_release release;
          r = std::make_unique<Renderer>(s, c, rasterizer);
        }
        return render_frame(*r, q_i_s, r_i, v_i, time_utc, seed, noise, earth, false_stars, w_is_s, mag_max, sky_e,
                            sky_gradient_e);
      },
      py::arg("sensor"), py::arg("catalog"), py::arg("q_i_s"), py::arg("r_i"), py::arg("v_i"), py::arg("time_utc"),
      py::arg("seed") = 0, py::arg("noise") = true, py::arg("earth") = true, py::arg("false_stars") = 0,
      py::arg("w_is_s") = py::none(), py::arg("mag_max") = 8.0, py::arg("sky_e") = 0.0, py::arg("sky_gradient_e") = 0.0,
      py::arg("rasterizer") = "auto",
      R"doc(Renders one frame at a pose; returns a Frame.

q_i_s: attitude (w, x, y, z), scalar first, unit norm. r_i, v_i: sensor position (m) and velocity (m/s),
geocentric inertial (GCRS axes); None for the geocentre at rest (no Earth in view). time_utc: mid-exposure,
ISO-8601 UTC text or a datetime. seed: the frame's noise seed (`starfix render --seed S` gives frame k the seed
batch_frame_seed(S, k)). noise False: the expected signal, quantised. earth False: no disk, occultation or
refraction. false_stars: objects not in the catalogue. w_is_s: angular rate (rad/s, sensor frame) for smear.
mag_max: faintest star drawn. sky_e, sky_gradient_e: sky background (e-/px at the centre, change across the
width). Releases the GIL.)doc");

  m.def("batch_frame_seed", &sim::batch_frame_seed, py::arg("seed"), py::arg("k"),
        "The noise seed `starfix render --seed seed` gives its frame k.");

  m.def(
      "read_frame",
      [](const std::string& path, const py::object& sensor) {
        require_file(path, "frame");
        FrameFile file;
        {
          py::gil_scoped_release release;
          file = read_frame_fits(path, true, true);
        }
        Frame f;
        f.width = file.width;
        f.height = file.height;
        f.header = file.header;
        f.truth = std::move(file.truth);
        f.keywords = std::move(file.keywords);
        f.path = path;
        f.dn = std::make_shared<std::vector<std::uint16_t>>(std::move(file.dn));
        if (!sensor.is_none()) {
          const Sensor& s = sensor.cast<const Sensor&>();
          if (s.config.camera.width_px != f.width || s.config.camera.height_px != f.height) {
            std::ostringstream msg;
            msg << path << ": image is " << f.width << "x" << f.height << ", the sensor " << s.config.camera.width_px
                << "x" << s.config.camera.height_px;
            raise_value_error(msg.str());
          }
          f.camera = CameraModel(s.config.camera);
        }
        return f;
      },
      py::arg("path"), py::arg("sensor") = py::none(),
      R"doc(Reads a FITS frame (any BITPIX is converted to uint16); returns a Frame.

Its truth is empty when the file has none, its pose attributes None without starfix's keywords. sensor: the
camera, for write_fits. Raises FileNotFoundError for a missing file and OSError for one that is not a readable
FITS image.)doc");

  m.def(
      "detect",
      [](const py::object& image, const Sensor& s, const std::string& algorithm, double threshold_sigma) {
        py::object keep;
        const cv::Mat img = pixels_of(image, s.config, keep);
        starid::ExtractOptions eo = pipeline::extract_options_for(s.config, algorithm);
        eo.detection.threshold_sigma = threshold_sigma;
        starid::StarExtractor extractor(eo);  // an unknown algorithm is a ValueError naming the known ones
        starid::ExtractResult r;
        {
          py::gil_scoped_release release;
          const cv::Mat dn = as_float(img);
          r = extractor.extract(s.config.camera.bayer ? starid::luminance_from_bayer(dn) : dn);
        }
        std::vector<double> x, y, flux, sx, sy, snr;
        std::vector<std::uint32_t> flags;
        for (const auto& star : r.stars) {
          x.push_back(star.x);
          y.push_back(star.y);
          flux.push_back(star.flux_dn);
          sx.push_back(std::sqrt(star.cov(0, 0)));
          sy.push_back(std::sqrt(star.cov(1, 1)));
          snr.push_back(star.snr);
          flags.push_back(star.flags);
        }
        py::dict out;
        out["x"] = to_numpy(std::move(x));
        out["y"] = to_numpy(std::move(y));
        out["flux"] = to_numpy(std::move(flux));
        out["sigma_x"] = to_numpy(std::move(sx));
        out["sigma_y"] = to_numpy(std::move(sy));
        out["snr"] = to_numpy(std::move(snr));
        out["flags"] = to_numpy(std::move(flags));
        return out;
      },
      py::arg("image"), py::arg("sensor"), py::arg("algorithm") = "gauss", py::arg("threshold_sigma") = 5.0,
      R"doc(Detects and centroids the stars of an image, brightest first.

image: numpy uint16 (or uint8, float32, float64: DN) of shape (height, width), or a Frame. Returns the `starfix detect` CSV columns as a
dict of numpy arrays: x, y (px), flux (DN), sigma_x, sigma_y (px), snr, flags. algorithm: the centroider (gauss,
gauss_level, gauss_plane, gauss_glow, gauss_free, iwc, cog, cog3, cog5, cog7, tcog; as `starfix detect --algorithm`).
Releases the GIL.)doc");

  auto poses_dict = [](const std::vector<render::Pose>& poses) {
    std::vector<double> q, r, v;
    for (const auto& p : poses) {
      q.insert(q.end(), {p.q_i_s.w(), p.q_i_s.x(), p.q_i_s.y(), p.q_i_s.z()});
      r.insert(r.end(), {p.r_i.x(), p.r_i.y(), p.r_i.z()});
      v.insert(v.end(), {p.v_i.x(), p.v_i.y(), p.v_i.z()});
    }
    const auto n = static_cast<py::ssize_t>(poses.size());
    py::dict out;
    out["q_i_s"] = to_numpy(std::move(q), {n, 4});
    out["r_i"] = to_numpy(std::move(r), {n, 3});
    out["v_i"] = to_numpy(std::move(v), {n, 3});
    return out;
  };
  m.def(
      "random_poses",
      [poses_dict](int n, std::uint64_t seed, const py::object& time_utc) {
        if (n < 1) raise_value_error("n: " + std::to_string(n) + " (expected >= 1)");
        return poses_dict(sim::random_poses(n, seed, epoch_from(time_utc, "time_utc")));
      },
      py::arg("n"), py::arg("seed"), py::arg("time_utc"),
      "n attitudes uniform over the sphere for a geocentric observer at rest, as `starfix render --random`: a dict "
      "of numpy arrays q_i_s (n, 4), r_i (n, 3), v_i (n, 3).");
  m.def(
      "limb_poses",
      [poses_dict](int n, std::uint64_t seed, const py::object& time_utc, const Sensor& s, double altitude_km,
                   double limb_height_km, double limb_offset_px) {
        if (n < 1) raise_value_error("n: " + std::to_string(n) + " (expected >= 1)");
        if (!(altitude_km > limb_height_km))
          raise_value_error("altitude_km must exceed limb_height_km (the view grazes below the sensor)");
        return poses_dict(sim::limb_poses(n, seed, epoch_from(time_utc, "time_utc"), altitude_km * 1e3,
                                          limb_height_km * 1e3, limb_offset_px, CameraModel(s.config.camera)));
      },
      py::arg("n"), py::arg("seed"), py::arg("time_utc"), py::arg("sensor"), py::arg("altitude_km") = 1000.0,
      py::arg("limb_height_km") = 35.0, py::arg("limb_offset_px") = 0.0,
      "n poses looking at the Earth's limb from circular orbits at altitude_km, the image centre grazing at "
      "limb_height_km (limb_offset_px rows below it), as `starfix render --random N --limb`: a dict of numpy arrays "
      "q_i_s (n, 4), r_i (n, 3), v_i (n, 3).");

  m.def(
      "set_threads",
      [](int n) {
        if (n < 0) raise_value_error("set_threads: " + std::to_string(n) + " (expected >= 0; 0: all cores)");
        cv::setNumThreads(n == 0 ? -1 : n);
      },
      py::arg("n"),
      "Threads one call may use inside (the image extraction's parallel loops; 0: all cores, the default). With "
      "several Python threads each processing frames, set_threads(1) gives each call one core.");
  m.def(
      "get_threads", [] { return cv::getNumThreads(); }, "Threads one call may use inside (see set_threads).");
  m.def(
      "attitude_error_arcsec",
      [](const py::object& q_est, const py::object& q_true) {
        const Mat3 C_est = quat_from(q_est, "q_est").toRotationMatrix().transpose();
        const Mat3 C_true = quat_from(q_true, "q_true").toRotationMatrix().transpose();
        // C_true = exp(-[theta x]) C_est: theta in the sensor frame, the convention of Solution.covariance.
        return vec3_to_numpy(-rotvec_from_dcm(C_true * C_est.transpose()) / kArcsec);
      },
      py::arg("q_est"), py::arg("q_true"),
      "The attitude error of q_est against q_true (both q_i_s, w first) as a rotation vector in the sensor frame, "
      "arcsec: (x, y) across the boresight, z the roll. Solution.covariance is the covariance of this vector (rad^2).");
}

}  // namespace starfix::python
