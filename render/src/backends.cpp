// Which rasteriser: the build's GL backends (STARFIX_WITH_OSMESA, STARFIX_WITH_EGL from render/CMakeLists.txt) and
// the auto order. GPU first (fastest, and the point of EGL), then OSMesa (what every earlier figure was measured
// with), then EGL on the CPU (where OSMesa is gone), then the double-precision reference.
#include "backends.hpp"

#include <stdexcept>
#include <tuple>

namespace starfix::render {

#if !STARFIX_WITH_OSMESA
std::unique_ptr<StarRasterizer> make_osmesa_backend(int, int, double) {
  throw std::runtime_error("osmesa: not in this build (libOSMesa was not found when starfix was configured)");
}
#endif
#if !STARFIX_WITH_EGL
std::unique_ptr<StarRasterizer> make_egl_backend(int, int, double, EglPlatform) {
  throw std::runtime_error("egl: not in this build (libEGL was not found when starfix was configured)");
}
#endif

std::unique_ptr<StarRasterizer> make_osmesa_rasterizer(int width, int height, double sigma_px) {
  return make_osmesa_backend(width, height, sigma_px);
}

std::unique_ptr<StarRasterizer> make_egl_rasterizer(int width, int height, double sigma_px, EglPlatform platform) {
  return make_egl_backend(width, height, sigma_px, platform);
}

const std::vector<std::string>& rasterizer_names() {
  static const std::vector<std::string> names{"auto", "egl", "osmesa", "cpu"};
  return names;
}

bool rasterizer_built(const std::string& name) {
  if (name == "cpu") return true;
  if (name == "osmesa") return STARFIX_WITH_OSMESA;
  if (name == "egl") return STARFIX_WITH_EGL;
  return false;
}

RasterizerChoice make_rasterizer(const std::string& name, int width, int height, double sigma_px) {
  RasterizerChoice c;
  if (name == "cpu") {
    c.rasterizer = make_cpu_rasterizer(width, height, sigma_px);
  } else if (name == "osmesa") {
    c.rasterizer = make_osmesa_rasterizer(width, height, sigma_px);
  } else if (name == "egl") {
    c.rasterizer = make_egl_rasterizer(width, height, sigma_px, EglPlatform::any);
  } else if (name == "auto") {
    using Make = std::unique_ptr<StarRasterizer> (*)(int, int, double);
    const std::pair<bool, Make> order[] = {
        {STARFIX_WITH_EGL, [](int w, int h, double s) { return make_egl_backend(w, h, s, EglPlatform::gpu_device); }},
        {STARFIX_WITH_OSMESA, [](int w, int h, double s) { return make_osmesa_backend(w, h, s); }},
        {STARFIX_WITH_EGL, [](int w, int h, double s) { return make_egl_backend(w, h, s, EglPlatform::surfaceless); }},
    };
    for (const auto& [built, make] : order) {
      if (!built) continue;
      try {
        c.rasterizer = make(width, height, sigma_px);
        return c;
      } catch (const std::runtime_error& e) {
        c.passed_over.emplace_back(e.what());
      }
    }
    if (!STARFIX_WITH_OSMESA && !STARFIX_WITH_EGL) {
      c.passed_over.emplace_back(
          "no GL rasteriser in this build (OSMesa and EGL were off or not found when starfix was configured): "
          "stars are drawn by the CPU reference");
    }
    c.rasterizer = make_cpu_rasterizer(width, height, sigma_px);
  } else {
    throw std::invalid_argument("rasterizer '" + name + "': expected auto, egl, osmesa or cpu");
  }
  return c;
}

std::vector<RasterizerProbe> probe_rasterizers() {
  constexpr int kSide = 16;  // a small framebuffer: the probe is about the context
  using Make = std::unique_ptr<StarRasterizer> (*)();
  const std::tuple<const char*, const char*, Make> backends[] = {
      {"egl", "egl (GPU device)", [] { return make_egl_rasterizer(kSide, kSide, 0.8, EglPlatform::gpu_device); }},
      {"osmesa", "osmesa", [] { return make_osmesa_rasterizer(kSide, kSide, 0.8); }},
      {"egl", "egl (surfaceless)", [] { return make_egl_rasterizer(kSide, kSide, 0.8, EglPlatform::surfaceless); }},
      {"cpu", "cpu", [] { return make_cpu_rasterizer(kSide, kSide, 0.8); }},
  };
  std::vector<RasterizerProbe> out;
  for (const auto& [name, label, make] : backends) {
    RasterizerProbe p;
    p.name = name;
    p.label = label;
    p.built = rasterizer_built(name);
    try {
      p.description = make()->description();
    } catch (const std::exception& e) {
      p.error = e.what();
    }
    out.push_back(p);
  }
  return out;
}

}  // namespace starfix::render
