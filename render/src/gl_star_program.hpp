#pragma once
// The star-drawing GL program that the OSMesa and EGL rasterisers share: the same shaders, the same GL_R32F
// framebuffer with its guard band, the same readback. Each backend makes its own context current and hands this
// class the context's proc-address function; nothing here knows which backend it runs on but the name it reports
// errors under. Needs a current GL 3.3+ core context for its whole life (construction, draw, destruction).
#include <GL/glcorearb.h>

#include <memory>
#include <string>
#include <vector>

#include "starfix/render/rasterizer.hpp"

namespace starfix::render::gl {

// OSMesaGetProcAddress and eglGetProcAddress both have this shape.
using Proc = void (*)();
using ProcLoader = Proc (*)(const char*);

// What the context reports (glGetString): "Mesa/X.org", "llvmpipe (LLVM 15.0.6, 256 bits)", "4.5 (Core Profile) ...".
struct ContextStrings {
  std::string vendor, renderer, version;
};

// "GL_OUT_OF_MEMORY (0x505)" for an error code.
std::string gl_error_name(unsigned code);

class StarProgram {
 public:
  // backend names the errors ("egl: GL error GL_OUT_OF_MEMORY (0x505) while drawing"). Throws std::runtime_error.
  StarProgram(ProcLoader load, std::string backend, int width, int height, double sigma_px);
  ~StarProgram();
  StarProgram(const StarProgram&) = delete;
  StarProgram& operator=(const StarProgram&) = delete;

  ElectronImage draw(const std::vector<StarSpot>& spots);
  ContextStrings strings() const;

  struct Api;  // the entry points (defined in the .cpp)

 private:
  GLuint compile(GLenum type, const char* src);
  void setup(double sigma_px);
  void check(const char* during) const;

  std::string backend_;
  int w_, h_, radius_, guard_ = 0, fw_ = 0, fh_ = 0;
  std::unique_ptr<Api> api_;  // the loaded entry points (~50 pointers, kept out of this header)
  GLuint tex_ = 0, fbo_ = 0, program_ = 0, vao_ = 0, vbo_ = 0;
  std::vector<float> vertices_;
};

}  // namespace starfix::render::gl
