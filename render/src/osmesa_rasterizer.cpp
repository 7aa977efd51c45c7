// OSMesa off-screen rasteriser: an OSMesa GL core context around the shared star program (gl_star_program.hpp).
// OSMesa is linked alone, never with libGL/libOpenGL (see gl_star_program.cpp).
#include "gl_star_program.hpp"
// osmesa.h after glcorearb.h: it includes GL/gl.h, which then finds the core types defined.
#include <GL/osmesa.h>

#include <memory>
#include <stdexcept>
#include <string>

#include "backends.hpp"

namespace starfix::render {

namespace {

class OsmesaRasterizer final : public StarRasterizer {
 public:
  OsmesaRasterizer(int w, int h, double sigma) {
    // GL 4.5 core where llvmpipe has it, else 3.3 core (all the star program needs).
    auto create = [](int major, int minor) {
      const int attribs[] = {OSMESA_FORMAT,
                             OSMESA_RGBA,
                             OSMESA_DEPTH_BITS,
                             0,
                             OSMESA_PROFILE,
                             OSMESA_CORE_PROFILE,
                             OSMESA_CONTEXT_MAJOR_VERSION,
                             major,
                             OSMESA_CONTEXT_MINOR_VERSION,
                             minor,
                             0};
      return OSMesaCreateContextAttribs(attribs, nullptr);
    };
    ctx_ = create(4, 5);
    if (!ctx_) ctx_ = create(3, 3);
    if (!ctx_) throw std::runtime_error("osmesa: cannot create a GL 3.3+ core context");
    try {
      make_current();
      program_ = std::make_unique<gl::StarProgram>(reinterpret_cast<gl::ProcLoader>(&OSMesaGetProcAddress), "osmesa", w,
                                                   h, sigma);
      strings_ = program_->strings();
    } catch (...) {
      release();
      throw;
    }
  }

  ~OsmesaRasterizer() override { release(); }

  ElectronImage draw(const std::vector<StarSpot>& spots) override {
    make_current();
    return program_->draw(spots);
  }

  std::string name() const override { return "osmesa"; }
  std::string description() const override {
    return "osmesa (" + strings_.vendor + ", " + strings_.renderer + ", OpenGL " + strings_.version + ")";
  }

 private:
  void make_current() {
    if (!OSMesaMakeCurrent(ctx_, dummy_, GL_UNSIGNED_BYTE, 4, 4)) {
      throw std::runtime_error("osmesa: OSMesaMakeCurrent failed");
    }
  }

  // The GL objects go with their context current; the context is made not current before it is destroyed (a
  // context destroyed while current leaks its 480-byte state under LeakSanitizer).
  void release() {
    if (!ctx_) return;
    OSMesaMakeCurrent(ctx_, dummy_, GL_UNSIGNED_BYTE, 4, 4);
    program_.reset();
    OSMesaMakeCurrent(nullptr, nullptr, GL_UNSIGNED_BYTE, 0, 0);
    OSMesaDestroyContext(ctx_);
    ctx_ = nullptr;
  }

  OSMesaContext ctx_ = nullptr;
  unsigned char dummy_[4 * 4 * 4] = {};  // OSMesa wants a colour buffer; the star program draws into its own FBO
  std::unique_ptr<gl::StarProgram> program_;
  gl::ContextStrings strings_;
};

}  // namespace

std::unique_ptr<StarRasterizer> make_osmesa_backend(int width, int height, double sigma_px) {
  return std::make_unique<OsmesaRasterizer>(width, height, sigma_px);
}

}  // namespace starfix::render
