#pragma once
// Conversions between Python values and the engine's types, with the checks the module promises: a bad argument
// raises a Python exception that names it (ValueError, FileNotFoundError, OSError), never a crash.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <cstdint>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <utility>
#include <vector>

#include "starfix/core/rotation.hpp"
#include "starfix/core/time.hpp"

namespace starfix::python {

namespace py = pybind11;

// Raises ValueError("<what>: <message>").
[[noreturn]] void raise_value_error(const std::string& message);
// Raises FileNotFoundError(ENOENT, message, path) when path does not exist.
void require_file(const std::string& path, const std::string& what);

// A unit quaternion given scalar first (w, x, y, z), as in the CSV files; within 1e-6 of unit norm.
Quat quat_from(const py::handle& q, const char* name);
// A 3-vector (None: zero).
Vec3 vec3_from(const py::handle& v, const char* name);
// A UTC time: ISO-8601 text, or a datetime.datetime (naive ones are UTC).
Epoch epoch_from(const py::handle& t, const char* name);

// {"detector.read_noise_e": 3} -> {"detector.read_noise_e=3"}: the overrides of a sensor or scenario file, as `--set`
// gives them on the command line (None: none).
std::vector<std::string> override_list(const py::handle& overrides);

// The pixels of a (height, width) array (uint16, uint8, float32 or float64 DN) as an OpenCV image of the same type,
// read in place (a non-contiguous array is copied once). `keep` holds what the image points into; keep it alive
// while the image is used.
cv::Mat image_from(const py::handle& image, int width, int height, py::object& keep);
// The float32 image the pipeline works on (no copy when it is one already). Needs no GIL.
cv::Mat as_float(const cv::Mat& dn);

// A numpy array that takes over a vector's storage (no copy); shape defaults to its length.
template <class T>
py::array_t<T> to_numpy(std::vector<T>&& v, std::vector<py::ssize_t> shape = {}) {
  auto* owner = new std::vector<T>(std::move(v));
  py::capsule free_when_done(owner, [](void* p) { delete static_cast<std::vector<T>*>(p); });
  if (shape.empty()) shape = {static_cast<py::ssize_t>(owner->size())};
  return py::array_t<T>(shape, owner->data(), free_when_done);
}

// A numpy copy of a small fixed-size Eigen object (quaternion scalar first, vectors, matrices row by row).
py::array_t<double> quat_to_numpy(const Quat& q);
py::array_t<double> vec3_to_numpy(const Vec3& v);
py::array_t<double> mat3_to_numpy(const Eigen::Matrix3d& m);

}  // namespace starfix::python
