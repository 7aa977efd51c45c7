#include "convert.hpp"

#include <cerrno>
#include <cmath>
#include <filesystem>
#include <sstream>

namespace starfix::python {

void raise_value_error(const std::string& message) {
  throw py::value_error(message);
}

void require_file(const std::string& path, const std::string& what) {
  if (std::filesystem::exists(path)) return;
  py::object error = py::module_::import("builtins").attr("FileNotFoundError")(ENOENT, what + ": no such file", path);
  PyErr_SetObject(reinterpret_cast<PyObject*>(Py_TYPE(error.ptr())), error.ptr());
  throw py::error_already_set();
}

namespace {
// A float64 copy of a sequence or array, checked to have n finite elements.
std::vector<double> numbers(const py::handle& v, std::size_t n, const char* name) {
  py::array_t<double> a;
  try {
    a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(v);
  } catch (const py::error_already_set&) {
  }
  if (!a || a.ndim() != 1 || static_cast<std::size_t>(a.size()) != n) {
    std::ostringstream msg;
    msg << name << ": expected " << n << " numbers, got " << std::string(py::repr(v));
    raise_value_error(msg.str());
  }
  std::vector<double> out(a.data(), a.data() + n);
  for (double x : out)
    if (!std::isfinite(x)) raise_value_error(std::string(name) + ": not finite: " + std::string(py::repr(v)));
  return out;
}
}  // namespace

Quat quat_from(const py::handle& q, const char* name) {
  const std::vector<double> c = numbers(q, 4, name);
  const Quat out(c[0], c[1], c[2], c[3]);
  if (std::abs(out.norm() - 1.0) > 1e-6) {
    std::ostringstream msg;
    msg << name << ": not a unit quaternion (norm " << out.norm() << "); give (w, x, y, z), scalar first";
    raise_value_error(msg.str());
  }
  return out.normalized();
}

Vec3 vec3_from(const py::handle& v, const char* name) {
  if (v.is_none()) return Vec3::Zero();
  const std::vector<double> c = numbers(v, 3, name);
  return Vec3(c[0], c[1], c[2]);
}

Epoch epoch_from(const py::handle& t, const char* name) {
  std::string text;
  if (py::isinstance<py::str>(t)) {
    text = t.cast<std::string>();
  } else {
    const py::object datetime = py::module_::import("datetime");
    if (!py::isinstance(t, datetime.attr("datetime")))
      raise_value_error(std::string(name) + ": expected ISO-8601 UTC text or a datetime, got " +
                        std::string(py::repr(t)));
    py::object dt = py::reinterpret_borrow<py::object>(t);
    if (!dt.attr("tzinfo").is_none())
      dt = dt.attr("astimezone")(datetime.attr("timezone").attr("utc")).attr("replace")(py::arg("tzinfo") = py::none());
    text = dt.attr("isoformat")().cast<std::string>();
  }
  try {
    return Epoch::parse_utc(text);
  } catch (const std::exception& e) {
    raise_value_error(std::string(name) + ": " + e.what());
  }
}

// {"detector.read_noise_e": 3} -> {"detector.read_noise_e=3"}: the same overrides as `--set` on the command line.
std::vector<std::string> override_list(const py::handle& overrides) {
  std::vector<std::string> out;
  if (overrides.is_none()) return out;
  if (!py::isinstance<py::dict>(overrides))
    raise_value_error("overrides: expected a dict of {\"section.key\": value}, got " +
                      std::string(py::repr(overrides)));
  for (const auto& [key, value] : py::reinterpret_borrow<py::dict>(overrides)) {
    if (!py::isinstance<py::str>(key))
      raise_value_error("overrides: keys are dotted names such as \"detector.read_noise_e\", got " +
                        std::string(py::repr(key)));
    std::string text;
    if (py::isinstance<py::bool_>(value))
      text = value.cast<bool>() ? "true" : "false";
    else if (py::isinstance<py::str>(value))
      text = value.cast<std::string>();
    else
      text = std::string(py::repr(value));  // shortest text that reads back to the same number
    out.push_back(key.cast<std::string>() + "=" + text);
  }
  return out;
}

cv::Mat image_from(const py::handle& image, int width, int height, py::object& keep) {
  if (!py::isinstance<py::array>(image))
    raise_value_error("image: expected a numpy array of shape (height, width), got " + std::string(py::repr(image)));
  const auto a = py::reinterpret_borrow<py::array>(image);
  const char kind = a.dtype().kind();
  const auto item = a.dtype().itemsize();
  const bool unsigned_int = kind == 'u' && (item == 1 || item == 2), floating = kind == 'f' && (item == 4 || item == 8);
  if (!unsigned_int && !floating)
    raise_value_error("image: dtype " + std::string(py::str(a.dtype())) +
                      "; expected uint16 (or uint8, float32, float64) DN");
  if (a.ndim() != 2 || a.shape(0) != height || a.shape(1) != width) {
    std::ostringstream msg;
    msg << "image: shape (";
    for (py::ssize_t k = 0; k < a.ndim(); ++k) msg << (k ? ", " : "") << a.shape(k);
    msg << "); the sensor's is (" << height << ", " << width << ") (rows, columns)";
    raise_value_error(msg.str());
  }
  // Read in place when C-contiguous; the conversion to the pipeline's float32 is the caller's, without the GIL.
  const auto c = py::array::ensure(a, py::array::c_style);
  keep = c;
  const int type = kind == 'f' ? (item == 4 ? CV_32F : CV_64F) : (item == 2 ? CV_16U : CV_8U);
  return cv::Mat(height, width, type, const_cast<void*>(c.data()));
}

cv::Mat as_float(const cv::Mat& dn) {
  if (dn.type() == CV_32F) return dn;
  cv::Mat f;
  dn.convertTo(f, CV_32F);
  return f;
}

py::array_t<double> quat_to_numpy(const Quat& q) {
  return to_numpy(std::vector<double>{q.w(), q.x(), q.y(), q.z()});
}

py::array_t<double> vec3_to_numpy(const Vec3& v) {
  return to_numpy(std::vector<double>{v.x(), v.y(), v.z()});
}

py::array_t<double> mat3_to_numpy(const Eigen::Matrix3d& m) {
  std::vector<double> v(9);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) v[static_cast<std::size_t>(3 * r + c)] = m(r, c);
  return to_numpy(std::move(v), {3, 3});
}

}  // namespace starfix::python
