// starfix.Pipeline and starfix.Solution: one image in, an attitude with covariance and refraction stars out.
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <cmath>
#include <mutex>
#include <numbers>
#include <sstream>
#include <type_traits>

#include "convert.hpp"
#include "objects.hpp"
#include "starfix/core/units.hpp"
#include "starfix/pipeline/attitude_pipeline.hpp"
#include "starfix/pipeline/calibration_file.hpp"
#include "starfix/pipeline/sensor_options.hpp"
#include "starfix/pipeline/sequence.hpp"

namespace starfix::python {

namespace {

struct Solution {
  pipeline::FrameResult result;
  Epoch t;
  bool fallback_epoch = false;
  int width_px = 0;
  bool ok() const { return result.solution.status == starid::SolveStatus::kOk; }
};

// The read-only resources once, and an AttitudePipeline (scratch images, per-sensor state) per concurrent caller:
// process() takes an idle one or makes another, so Python threads share one Pipeline and run in parallel.
class Pipeline {
 public:
  Pipeline(const Sensor& sensor, const Catalog& catalog, const std::string& pattern_db, const std::string& calibration,
           starid::IdentifyOptions identify)
      : sensor_(sensor.config), identify_(identify) {
    resources_ = pipeline::load_pipeline_resources(sensor_, catalog.stars, catalog.index, catalog.path, pattern_db);
    if (!calibration.empty()) {
      calibration_ = std::make_shared<const starid::DetectorCalibration>(pipeline::read_calibration_fits(calibration));
      if (calibration_->dark_dn.cols != sensor_.camera.width_px ||
          calibration_->dark_dn.rows != sensor_.camera.height_px)
        throw std::invalid_argument(calibration + ": calibration of " + std::to_string(calibration_->dark_dn.cols) +
                                    "x" + std::to_string(calibration_->dark_dn.rows) + " for a sensor of " +
                                    std::to_string(sensor_.camera.width_px) + "x" +
                                    std::to_string(sensor_.camera.height_px));
    }
    idle_.push_back(make());  // the first one now: a bad option fails here, not at the first frame
  }

  pipeline::FrameResult process(const cv::Mat& dn, const Epoch& t, const Vec3& v_i, const Vec3& r_i,
                                pipeline::SolveMode mode, const std::optional<Quat>& prior, double prior_sigma_rad,
                                double prior_focal_px) {
    std::unique_ptr<pipeline::AttitudePipeline> p;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (!idle_.empty()) {
        p = std::move(idle_.back());
        idle_.pop_back();
      }
    }
    if (!p) p = make();
    pipeline::FrameResult r = p->process(dn, t, v_i, r_i, mode, prior, prior_sigma_rad, prior_focal_px);
    std::lock_guard<std::mutex> lock(mutex_);
    idle_.push_back(std::move(p));
    return r;
  }
  const SensorConfig& sensor() const { return sensor_; }

 private:
  std::unique_ptr<pipeline::AttitudePipeline> make() const {
    auto p = std::make_unique<pipeline::AttitudePipeline>(sensor_, resources_, identify_);
    if (calibration_) p->set_calibration(calibration_);
    return p;
  }
  SensorConfig sensor_;
  starid::IdentifyOptions identify_;
  pipeline::PipelineResources resources_;
  std::shared_ptr<const starid::DetectorCalibration> calibration_;
  std::mutex mutex_;
  std::vector<std::unique_ptr<pipeline::AttitudePipeline>> idle_;
};

Solution process(Pipeline& p, const py::object& image, const py::object& time_utc, const py::object& r_i,
                 const py::object& v_i, const std::string& mode_name, const py::object& prior, double track_sigma_deg) {
  const pipeline::SolveMode mode = pipeline::parse_solve_mode(mode_name);
  // A Frame brings its own date and observer state; what is given explicitly wins.
  const Frame* frame = py::isinstance<Frame>(image) ? &image.cast<const Frame&>() : nullptr;
  const std::optional<FrameHeader> header = frame ? frame->header : std::nullopt;
  py::object keep;
  const cv::Mat dn = frame_pixels(image, p.sensor(), keep);
  Solution s;
  s.width_px = p.sensor().camera.width_px;
  if (!time_utc.is_none()) {
    s.t = epoch_from(time_utc, "time_utc");
  } else if (header) {
    s.t = header->t_mid;
  } else {
    s.t = Epoch::parse_utc(pipeline::kFallbackEpochUtc);
    s.fallback_epoch = true;
    PyErr_WarnEx(PyExc_UserWarning,
                 (std::string("process: no time_utc: apparent places use ") + pipeline::kFallbackEpochUtc +
                  " UTC, which can put the attitude off by up to 41\" (annual aberration)")
                     .c_str(),
                 1);
  }
  const Vec3 r = !r_i.is_none() ? vec3_from(r_i, "r_i") : header ? header->r_i : Vec3::Zero();
  const Vec3 v = !v_i.is_none() ? vec3_from(v_i, "v_i") : header ? header->v_i : Vec3::Zero();
  std::optional<Quat> q_prior;
  double focal_prior = 0.0;
  if (!prior.is_none()) {
    if (!py::isinstance<Solution>(prior))
      raise_value_error("prior: expected the previous frame's Solution, got " + std::string(py::repr(prior)));
    const Solution& ps = prior.cast<const Solution&>();
    if (ps.ok()) {
      q_prior = ps.result.solution.q_i_s;
      focal_prior = ps.result.solution.focal_px;
    }
  }
  if (!(track_sigma_deg > 0.0 && track_sigma_deg <= 30.0))
    raise_value_error("track_sigma_deg: " + std::to_string(track_sigma_deg) + " (expected 0 < sigma <= 30)");
  py::gil_scoped_release release;
  s.result = p.process(as_float(dn), s.t, v, r, mode, q_prior, track_sigma_deg * std::numbers::pi / 180.0, focal_prior);
  return s;
}

template <class T>
py::object if_ok(const Solution& s, T value) {
  if (!s.ok()) return py::none();
  if constexpr (std::is_base_of_v<py::object, T>)
    return value;
  else
    return py::cast(value);
}

}  // namespace

void bind_pipeline(py::module_& m) {
  py::class_<Solution> sol(m, "Solution", R"doc(What Pipeline.process made of one image.

status is "ok", "too_few_stars" or "no_match"; q_i_s, covariance and the fov attributes are None unless ok.)doc");
  sol.def_property_readonly(
      "status", [](const Solution& s) { return std::string(starid::to_string(s.result.solution.status)); },
      "ok, too_few_stars or no_match.");
  sol.def_property_readonly("ok", &Solution::ok, "True when the frame was solved.");
  sol.def_property_readonly(
      "mode", [](const Solution& s) { return s.result.solution.mode; },
      "How it was solved: lis (lost in space) or track (from the prior).");
  sol.def_property_readonly(
      "q_i_s", [](const Solution& s) { return if_ok(s, quat_to_numpy(s.result.solution.q_i_s)); },
      "Attitude q_i_s (w, x, y, z), numpy float64 (4,).");
  sol.def_property_readonly(
      "covariance", [](const Solution& s) { return if_ok(s, mat3_to_numpy(s.result.solution.P)); },
      "Attitude error covariance (rad^2, 3 x 3, sensor frame: x, y across the boresight, z roll), as `starfix "
      "process` writes it (in arcsec^2 there): the covariance of attitude_error_arcsec(q_i_s, q_true) * 1 arcsec.");
  sol.def_property_readonly(
      "sigma_cross_arcsec",
      [](const Solution& s) {
        const auto& P = s.result.solution.P;
        return if_ok(s, std::sqrt(0.5 * (P(0, 0) + P(1, 1))) / kArcsec);
      },
      "RMS of the two cross-boresight sigmas (arcsec).");
  sol.def_property_readonly(
      "sigma_roll_arcsec", [](const Solution& s) { return if_ok(s, std::sqrt(s.result.solution.P(2, 2)) / kArcsec); },
      "Roll sigma (arcsec).");
  sol.def_property_readonly(
      "n_detected", [](const Solution& s) { return s.result.n_detected; }, "Detections in the image.");
  sol.def_property_readonly(
      "n_matched", [](const Solution& s) { return s.result.solution.matches.size(); },
      "Detections matched to catalogue stars.");
  sol.def_property_readonly(
      "false_probability", [](const Solution& s) { return s.result.solution.false_probability; },
      "Probability that the match is a chance alignment.");
  sol.def_property_readonly(
      "candidates", [](const Solution& s) { return s.result.solution.candidates_tried; }, "Patterns tried.");
  sol.def_property_readonly(
      "fov_x_deg",
      [](const Solution& s) {
        const double W = s.width_px, f = s.result.solution.focal_px;
        return if_ok(s, 2.0 * std::atan(0.5 * W / f) / kDeg);
      },
      "The field of view the solution holds for (fitted when the sensor's fov_tolerance > 0).");
  sol.def_property_readonly(
      "fov_x_sigma_deg",
      [](const Solution& s) {
        const double W = s.width_px, f = s.result.solution.focal_px;
        return if_ok(s, s.result.solution.focal_sigma_px * W / (f * f + 0.25 * W * W) / kDeg);
      },
      "1 sigma of fov_x_deg (0 when the field of view is known).");
  sol.def_property_readonly(
      "time_utc", [](const Solution& s) { return s.t.iso8601_utc(6); },
      "The epoch the frame was processed for (its apparent places).");
  sol.def_readonly("fallback_epoch", &Solution::fallback_epoch,
                   "True when no time was known and the fallback epoch was used.");
  sol.def_property_readonly(
      "detect_ms", [](const Solution& s) { return s.result.detect_ms; }, "Extraction time (ms).");
  sol.def_property_readonly(
      "solve_ms", [](const Solution& s) { return s.result.solve_ms; }, "Identification and attitude time (ms).");
  sol.def_property_readonly(
      "matches",
      [](const Solution& s) {
        const auto& so = s.result.solution;
        std::vector<std::int64_t> id;
        std::vector<double> x, y, rx, ry;
        for (std::size_t k = 0; k < so.matches.size(); ++k) {
          id.push_back(so.matches[k].id);
          x.push_back(so.matches[k].p.x);
          y.push_back(so.matches[k].p.y);
          rx.push_back(so.residuals_px[k].x());
          ry.push_back(so.residuals_px[k].y());
        }
        py::dict d;
        d["id"] = to_numpy(std::move(id));
        d["x"] = to_numpy(std::move(x));
        d["y"] = to_numpy(std::move(y));
        d["residual_x_px"] = to_numpy(std::move(rx));
        d["residual_y_px"] = to_numpy(std::move(ry));
        return d;
      },
      "The matched stars (the `process --stars-out` columns): id, x, y (px), residual_x_px, residual_y_px.");
  sol.def_property_readonly(
      "refraction",
      [](const Solution& s) {
        std::vector<std::int64_t> id;
        std::vector<double> R, sig, hg, pred, ha, x, y, u;
        for (const auto& r : s.result.refraction) {
          id.push_back(r.id);
          R.push_back(r.refraction_rad / kArcsec);
          sig.push_back(r.sigma_rad / kArcsec);
          hg.push_back(r.tangent_height_m / 1000.0);
          pred.push_back(r.predicted_rad / kArcsec);
          ha.push_back(r.apparent_height_m / 1000.0);
          x.push_back(r.x_px);
          y.push_back(r.y_px);
          u.insert(u.end(), {r.u_obs_i.x(), r.u_obs_i.y(), r.u_obs_i.z()});
        }
        const auto n = static_cast<py::ssize_t>(id.size());
        py::dict d;
        d["id"] = to_numpy(std::move(id));
        d["refraction_arcsec"] = to_numpy(std::move(R));
        d["sigma_arcsec"] = to_numpy(std::move(sig));
        d["h_g_km"] = to_numpy(std::move(hg));
        d["predicted_arcsec"] = to_numpy(std::move(pred));
        d["h_a_km"] = to_numpy(std::move(ha));
        d["x"] = to_numpy(std::move(x));
        d["y"] = to_numpy(std::move(y));
        d["u_obs_i"] = to_numpy(std::move(u), {n, 3});
        return d;
      },
      "The refraction stars of a limb frame (the `process --refraction-out` columns): id, refraction_arcsec, "
      "sigma_arcsec, h_g_km, predicted_arcsec, h_a_km, x, y, and u_obs_i (n, 3) for ux, uy, uz.");
  sol.def("__repr__", [](const Solution& s) {
    std::ostringstream os;
    os << "Solution(" << starid::to_string(s.result.solution.status);
    if (s.ok())
      os << ", " << s.result.solution.mode << ", " << s.result.solution.matches.size() << " of " << s.result.n_detected
         << " stars matched";
    os << ")";
    return os.str();
  });

  py::class_<Pipeline>(m, "Pipeline", R"doc(The attitude pipeline of `starfix process` for one sensor and catalogue.

Built once (the pattern database is read, or built and saved beside the catalogue when missing); then
process() each image. Safe to share between Python threads: each concurrent call runs on its own scratch
pipeline with the GIL released.)doc")
      .def(py::init([](const Sensor& s, const Catalog& c, const py::object& pattern_db, const py::object& calibration,
                       const py::object& fov_tolerance, const py::object& verify_stars) {
             starid::IdentifyOptions io = pipeline::identify_options_for(s.config);
             if (!fov_tolerance.is_none()) {
               const double tol = fov_tolerance.cast<double>();
               if (!(tol >= 0.0 && tol <= 0.3))
                 raise_value_error("fov_tolerance: " + std::to_string(tol) + " (expected 0 to 0.3)");
               io.scale_tolerance = tol;
             }
             if (!verify_stars.is_none()) {
               const int n = verify_stars.cast<int>();
               if (n < 0) raise_value_error("verify_stars: " + std::to_string(n) + " (expected >= 0; 0: all)");
               io.verify_stars = n;
             }
             const std::string db = pattern_db.is_none() ? "" : pattern_db.cast<std::string>();
             const std::string cal = calibration.is_none() ? "" : calibration.cast<std::string>();
             if (!cal.empty()) require_file(cal, "calibration");
             py::gil_scoped_release release;
             return std::make_unique<Pipeline>(s, c, db, cal, io);
           }),
           py::arg("sensor"), py::arg("catalog"), py::arg("pattern_db") = py::none(),
           py::arg("calibration") = py::none(), py::arg("fov_tolerance") = py::none(),
           py::arg("verify_stars") = py::none(),
           "pattern_db: the pattern database file (None: beside the catalogue). calibration: a dark and flat FITS "
           "(`starfix calibrate`). fov_tolerance: the field of view known within this fraction (None: the "
           "sensor's). verify_stars: brightest detections verified (None/0: all).")
      .def("process", &process, py::arg("image"), py::arg("time_utc") = py::none(), py::arg("r_i") = py::none(),
           py::arg("v_i") = py::none(), py::arg("mode") = "lis", py::arg("prior") = py::none(),
           py::arg("track_sigma_deg") = 0.5,
           R"doc(Solves one image; returns a Solution.

image: numpy uint16 (or uint8, float32, float64: DN) of shape (height, width), or a Frame (whose header gives time_utc, r_i and v_i
when they are not given). time_utc: ISO-8601 UTC or a datetime (None and no header: 2015-01-01, with a warning).
r_i, v_i: observer position (m) and velocity (m/s), geocentric inertial; a position away from the geocentre turns
on Earth occultation and the refraction stars. mode: lis, track or auto. prior: the previous frame's Solution
(track and auto start from it; without one, or when it failed, the frame is solved lost in space).
track_sigma_deg: the prior's uncertainty. Releases the GIL.)doc");
}

}  // namespace starfix::python
