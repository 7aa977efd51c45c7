#pragma once
// The objects the module hands to Python, and the functions that bind each group of them (one source file each).
#include <pybind11/pybind11.h>

#include <memory>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "starfix/catalog/catalog.hpp"
#include "starfix/catalog/sky_index.hpp"
#include "starfix/core/camera.hpp"
#include "starfix/core/frame_file.hpp"
#include "starfix/core/sensor_config.hpp"

namespace starfix::python {

namespace py = pybind11;

// A sensor description and the file it came from.
struct Sensor {
  SensorConfig config;
  std::string path;
};

// A catalogue read once and its sky index, shared by the renderers and pipelines made from it.
struct Catalog {
  std::shared_ptr<const catalog::Catalog> stars;
  std::shared_ptr<const catalog::SkyIndex> index;
  std::string path;
};

// One frame: pixels (shared with the numpy arrays handed out), the starfix header when known, the truth and the
// primary header's keywords. camera: the geometry write_fits needs for the WCS (known for rendered frames, or
// given when reading).
struct Frame {
  std::shared_ptr<std::vector<std::uint16_t>> dn;
  int width = 0, height = 0;
  std::optional<FrameHeader> header;
  std::vector<TruthStar> truth;
  std::vector<FitsKeyword> keywords;
  std::optional<CameraModel> camera;
  std::string path;  // the file it was read from (empty for rendered frames)
};

// The pixels of a Frame or of a numpy array, checked against the sensor, in their own type (as_float gives the
// pipeline's float32); `keep` holds what they live in.
cv::Mat frame_pixels(const py::handle& image, const SensorConfig& s, py::object& keep);

// The default files, as the Python side finds them (starfix/_paths.py).
std::string default_path(const char* which);

void bind_sensor_catalog(py::module_& m);
void bind_frames(py::module_& m);
void bind_pipeline(py::module_& m);
void bind_nav(py::module_& nav);

}  // namespace starfix::python
