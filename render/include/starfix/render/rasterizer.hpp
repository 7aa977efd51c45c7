#pragma once
// Rasterisers turn star spots into an image of expected electrons (float, row-major, width x height).
// The CPU reference works in double precision; the OSMesa one draws the same pixel integrals with OpenGL.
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
  virtual std::string name() const = 0;
};

// Double-precision reference (each pixel of each stamp from std::erfc).
std::unique_ptr<StarRasterizer> make_cpu_rasterizer(int width, int height, double sigma_px);

// OSMesa GL 3.3+ core context with a float (GL_R32F) framebuffer. Throws std::runtime_error when OSMesa cannot
// create the context.
std::unique_ptr<StarRasterizer> make_osmesa_rasterizer(int width, int height, double sigma_px);

}  // namespace starfix::render
