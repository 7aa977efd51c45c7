// The _starfix extension: sensor, catalogue, frames (render, read, detect), the attitude pipeline and, as the
// submodule nav, the navigation Monte Carlo. The package starfix/__init__.py re-exports it.
#include <pybind11/pybind11.h>

#include "objects.hpp"
#include "starfix/catalog/io.hpp"
#include "starfix/config/error.hpp"
#include "starfix/core/frame_file.hpp"

namespace starfix::python {

std::string default_path(const char* which) {
  return py::module_::import("starfix._paths").attr(which)().cast<std::string>();
}

}  // namespace starfix::python

PYBIND11_MODULE(_starfix, m) {
  namespace py = pybind11;
  using namespace starfix::python;
  m.doc() = "starfix: star-sensor images rendered, solved and navigated (the C++ engine's Python binding).";

  // Files and configuration at fault are the user's input: OSError and ValueError, with the engine's message
  // (which names the file, line and key).
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const starfix::config::ConfigError& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    } catch (const starfix::FrameFileError& e) {
      PyErr_SetString(PyExc_OSError, e.what());
    } catch (const starfix::catalog::CatalogError& e) {
      PyErr_SetString(PyExc_OSError, e.what());
    }
  });

  bind_sensor_catalog(m);
  bind_frames(m);
  bind_pipeline(m);
  py::module_ nav = m.def_submodule("nav", "The navigation Monte Carlo (the `starfix nav` study) from Python.");
  bind_nav(nav);
}
