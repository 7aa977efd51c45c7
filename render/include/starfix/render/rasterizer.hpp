#pragma once
// Rasterisers turn star spots into an image of expected electrons (float, row-major, width x height).
// The CPU reference works in double precision; the GL ones (OSMesa, EGL) draw the same pixel integrals with one
// OpenGL program and a float render target. Which GL backends exist depends on the build (rasterizer_built).
#include <memory>
#include <string>
#include <vector>

#include "starfix/render/psf.hpp"

namespace starfix::render {

struct ElectronImage {
  int width = 0;
  int height = 0;
  std::vector<float> e;  // e[y * width + x], expected electrons
  float& at(int x, int y) { return e[static_cast<std::size_t>(y) * width + x]; }
  float at(int x, int y) const { return e[static_cast<std::size_t>(y) * width + x]; }
};

class StarRasterizer {
 public:
  virtual ~StarRasterizer() = default;
  // Draws the spots (no smear: expand_smear first) into a cleared image of the rasteriser's size.
  virtual ElectronImage draw(const std::vector<StarSpot>& spots) = 0;
  // "cpu", "osmesa" or "egl".
  virtual std::string name() const = 0;
  // The backend and what it runs on: "egl (surfaceless: llvmpipe (LLVM 15.0.6, 256 bits), OpenGL 4.5 ...)".
  virtual std::string description() const { return name(); }
};

// Double-precision reference (each pixel of each stamp from std::erfc).
std::unique_ptr<StarRasterizer> make_cpu_rasterizer(int width, int height, double sigma_px);

// OSMesa GL 3.3+ core context. Throws std::runtime_error (one line naming osmesa) when this build has no OSMesa or
// OSMesa cannot create the context.
std::unique_ptr<StarRasterizer> make_osmesa_rasterizer(int width, int height, double sigma_px);

// Where an EGL context comes from. any: a GPU if device enumeration finds one, else Mesa's surfaceless platform.
enum class EglPlatform { any, gpu_device, surfaceless };

// EGL GL 3.3+ core context without a window (framebuffer objects only). Throws std::runtime_error (one line naming
// egl and the EGL or GL error) when this build has no EGL or no context can be made on the platform asked for.
std::unique_ptr<StarRasterizer> make_egl_rasterizer(int width, int height, double sigma_px,
                                                    EglPlatform platform = EglPlatform::any);

// The names a rasteriser is chosen by: auto, egl, osmesa, cpu.
const std::vector<std::string>& rasterizer_names();
// Whether this build has the backend (cpu always; osmesa and egl where their libraries were found).
bool rasterizer_built(const std::string& name);

struct RasterizerChoice {
  std::unique_ptr<StarRasterizer> rasterizer;
  // For auto: each backend passed over, with why ("egl: no GPU among the 1 EGL device(s) (software only)"); and a
  // line saying so when this build has no GL backend at all.
  std::vector<std::string> passed_over;
};

// By name. auto takes a GPU through EGL, else OSMesa, else EGL's surfaceless platform, else the CPU reference. A
// named backend that cannot start throws std::runtime_error (its one-line error); an unknown name
// std::invalid_argument listing the names.
RasterizerChoice make_rasterizer(const std::string& name, int width, int height, double sigma_px);

// What each backend gives on this machine, in auto's order (EGL on a GPU device, OSMesa, EGL surfaceless, CPU):
// built or not, and the context it gets (description) or why none.
struct RasterizerProbe {
  std::string name;   // the name that chooses it: egl, osmesa, cpu
  std::string label;  // "egl (GPU device)", "egl (surfaceless)", "osmesa", "cpu"
  bool built = false;
  std::string description;  // empty when it could not start
  std::string error;        // why it could not start (or was not built)
};
std::vector<RasterizerProbe> probe_rasterizers();

}  // namespace starfix::render
