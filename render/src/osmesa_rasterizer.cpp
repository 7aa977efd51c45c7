// OSMesa off-screen rasteriser. The pitfalls of shared/design/models.md section 8 shape this file:
// - GL entry points come from OSMesaGetProcAddress (never link libGL/libOpenGL: through glvnd the calls would
//   silently do nothing);
// - point sprites are dropped when their centre leaves the viewport, so the framebuffer has a guard band wider
//   than a stamp and the image is read from its interior;
// - sprite centres are snapped to pixel centres and the exact sub-pixel offset travels as a flat varying (float
//   positions near 1000 px would lose 1e-4 px);
// - GLSL has no erf: a one-sided erfc with 1.2e-7 relative error keeps the PSF tails exact in float.
#include <GL/glcorearb.h>
#include <GL/osmesa.h>

#include <cmath>
#include <stdexcept>
#include <string>

#include "starfix/render/rasterizer.hpp"

namespace starfix::render {

namespace {

// The GL 3.3 functions this file uses, loaded once per context.
struct Gl {
  PFNGLCLEARPROC Clear;
  PFNGLCLEARCOLORPROC ClearColor;
  PFNGLENABLEPROC Enable;
  PFNGLDISABLEPROC Disable;
  PFNGLBLENDFUNCPROC BlendFunc;
  PFNGLVIEWPORTPROC Viewport;
  PFNGLREADPIXELSPROC ReadPixels;
  PFNGLPIXELSTOREIPROC PixelStorei;
  PFNGLGETERRORPROC GetError;
  PFNGLFINISHPROC Finish;
  PFNGLGETSTRINGPROC GetString;
  decltype(&glDrawArrays) DrawArrays;  // GL 1.1 entry points: gl.h declares them, glcorearb.h then skips the PFNs
  decltype(&glGenTextures) GenTextures;
  decltype(&glBindTexture) BindTexture;
  PFNGLTEXIMAGE2DPROC TexImage2D;
  PFNGLTEXPARAMETERIPROC TexParameteri;
  decltype(&glDeleteTextures) DeleteTextures;
  PFNGLGENFRAMEBUFFERSPROC GenFramebuffers;
  PFNGLBINDFRAMEBUFFERPROC BindFramebuffer;
  PFNGLFRAMEBUFFERTEXTURE2DPROC FramebufferTexture2D;
  PFNGLCHECKFRAMEBUFFERSTATUSPROC CheckFramebufferStatus;
  PFNGLDELETEFRAMEBUFFERSPROC DeleteFramebuffers;
  PFNGLCREATESHADERPROC CreateShader;
  PFNGLSHADERSOURCEPROC ShaderSource;
  PFNGLCOMPILESHADERPROC CompileShader;
  PFNGLGETSHADERIVPROC GetShaderiv;
  PFNGLGETSHADERINFOLOGPROC GetShaderInfoLog;
  PFNGLCREATEPROGRAMPROC CreateProgram;
  PFNGLATTACHSHADERPROC AttachShader;
  PFNGLLINKPROGRAMPROC LinkProgram;
  PFNGLGETPROGRAMIVPROC GetProgramiv;
  PFNGLGETPROGRAMINFOLOGPROC GetProgramInfoLog;
  PFNGLUSEPROGRAMPROC UseProgram;
  PFNGLDELETESHADERPROC DeleteShader;
  PFNGLDELETEPROGRAMPROC DeleteProgram;
  PFNGLGETUNIFORMLOCATIONPROC GetUniformLocation;
  PFNGLUNIFORM1FPROC Uniform1f;
  PFNGLUNIFORM2FPROC Uniform2f;
  PFNGLGENVERTEXARRAYSPROC GenVertexArrays;
  PFNGLBINDVERTEXARRAYPROC BindVertexArray;
  PFNGLDELETEVERTEXARRAYSPROC DeleteVertexArrays;
  PFNGLGENBUFFERSPROC GenBuffers;
  PFNGLBINDBUFFERPROC BindBuffer;
  PFNGLBUFFERDATAPROC BufferData;
  PFNGLDELETEBUFFERSPROC DeleteBuffers;
  PFNGLVERTEXATTRIBPOINTERPROC VertexAttribPointer;
  PFNGLENABLEVERTEXATTRIBARRAYPROC EnableVertexAttribArray;
};

template <class F>
void load(F& f, const char* name) {
  f = reinterpret_cast<F>(OSMesaGetProcAddress(name));
  if (!f) throw std::runtime_error(std::string("OSMesa: GL entry point ") + name + " not found");
}

void load_all(Gl& gl) {
#define STARFIX_GL_LOAD(fn) load(gl.fn, "gl" #fn)
  STARFIX_GL_LOAD(Clear);
  STARFIX_GL_LOAD(ClearColor);
  STARFIX_GL_LOAD(Enable);
  STARFIX_GL_LOAD(Disable);
  STARFIX_GL_LOAD(BlendFunc);
  STARFIX_GL_LOAD(Viewport);
  STARFIX_GL_LOAD(ReadPixels);
  STARFIX_GL_LOAD(PixelStorei);
  STARFIX_GL_LOAD(GetError);
  STARFIX_GL_LOAD(Finish);
  STARFIX_GL_LOAD(GetString);
  STARFIX_GL_LOAD(DrawArrays);
  STARFIX_GL_LOAD(GenTextures);
  STARFIX_GL_LOAD(BindTexture);
  STARFIX_GL_LOAD(TexImage2D);
  STARFIX_GL_LOAD(TexParameteri);
  STARFIX_GL_LOAD(DeleteTextures);
  STARFIX_GL_LOAD(GenFramebuffers);
  STARFIX_GL_LOAD(BindFramebuffer);
  STARFIX_GL_LOAD(FramebufferTexture2D);
  STARFIX_GL_LOAD(CheckFramebufferStatus);
  STARFIX_GL_LOAD(DeleteFramebuffers);
  STARFIX_GL_LOAD(CreateShader);
  STARFIX_GL_LOAD(ShaderSource);
  STARFIX_GL_LOAD(CompileShader);
  STARFIX_GL_LOAD(GetShaderiv);
  STARFIX_GL_LOAD(GetShaderInfoLog);
  STARFIX_GL_LOAD(CreateProgram);
  STARFIX_GL_LOAD(AttachShader);
  STARFIX_GL_LOAD(LinkProgram);
  STARFIX_GL_LOAD(GetProgramiv);
  STARFIX_GL_LOAD(GetProgramInfoLog);
  STARFIX_GL_LOAD(UseProgram);
  STARFIX_GL_LOAD(DeleteShader);
  STARFIX_GL_LOAD(DeleteProgram);
  STARFIX_GL_LOAD(GetUniformLocation);
  STARFIX_GL_LOAD(Uniform1f);
  STARFIX_GL_LOAD(Uniform2f);
  STARFIX_GL_LOAD(GenVertexArrays);
  STARFIX_GL_LOAD(BindVertexArray);
  STARFIX_GL_LOAD(DeleteVertexArrays);
  STARFIX_GL_LOAD(GenBuffers);
  STARFIX_GL_LOAD(BindBuffer);
  STARFIX_GL_LOAD(BufferData);
  STARFIX_GL_LOAD(DeleteBuffers);
  STARFIX_GL_LOAD(VertexAttribPointer);
  STARFIX_GL_LOAD(EnableVertexAttribArray);
#undef STARFIX_GL_LOAD
}

constexpr const char* kVertexShader = R"(#version 330 core
layout(location = 0) in vec2 a_pixel;       // snapped centre: integer pixel indices
layout(location = 1) in vec3 a_offset_flux; // exact offset from that centre (px), electrons
uniform vec2 u_framebuffer;                 // framebuffer size (px), guard band included
uniform float u_guard;
uniform float u_point_size;
flat out vec2 v_pixel;
flat out vec3 v_offset_flux;
void main() {
  vec2 window = a_pixel + vec2(u_guard + 0.5);  // window coordinates of the pixel centre
  gl_Position = vec4(window / u_framebuffer * 2.0 - 1.0, 0.0, 1.0);
  gl_PointSize = u_point_size;
  v_pixel = a_pixel;
  v_offset_flux = a_offset_flux;
}
)";

constexpr const char* kFragmentShader = R"(#version 330 core
flat in vec2 v_pixel;
flat in vec3 v_offset_flux;
uniform float u_guard;
uniform float u_k;        // 1 / (sqrt(2) sigma)
layout(location = 0) out float o_electrons;
// erfc(z) for z >= 0, Chebyshev fit with relative error < 1.2e-7 (Numerical Recipes erfcc).
float erfc_pos(float z) {
  float t = 1.0 / (1.0 + 0.5 * z);
  return t * exp(-z * z - 1.26551223 + t * (1.00002368 + t * (0.37409196 + t * (0.09678418 +
         t * (-0.18628806 + t * (0.27886807 + t * (-1.13520398 + t * (1.48851587 +
         t * (-0.82215223 + t * 0.17087277)))))))));
}
// Fraction of a unit 1-D Gaussian in the pixel whose centre is d from it, from one-sided erfc.
float band(float d) {
  float a = (d - 0.5) * u_k;
  float b = (d + 0.5) * u_k;
  if (a >= 0.0) return 0.5 * (erfc_pos(a) - erfc_pos(b));
  if (b <= 0.0) return 0.5 * (erfc_pos(-b) - erfc_pos(-a));
  return 1.0 - 0.5 * (erfc_pos(-a) + erfc_pos(b));
}
void main() {
  vec2 pixel = floor(gl_FragCoord.xy) - vec2(u_guard);
  vec2 d = (pixel - v_pixel) - v_offset_flux.xy;  // integer difference first: exact in float
  o_electrons = v_offset_flux.z * band(d.x) * band(d.y);
}
)";

class OsmesaRasterizer final : public StarRasterizer {
 public:
  OsmesaRasterizer(int w, int h, double sigma) : w_(w), h_(h), radius_(stamp_radius_px(sigma)) {
    guard_ = radius_ + 2;
    fw_ = w_ + 2 * guard_;
    fh_ = h_ + 2 * guard_;
    if (2 * radius_ + 1 > 255) throw std::runtime_error("OSMesa rasteriser: PSF too wide for point sprites");
    // GL 4.5 core where llvmpipe has it, else 3.3 core (all this file needs).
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
    if (!ctx_) throw std::runtime_error("OSMesa: cannot create a GL 3.3+ core context");
    if (!OSMesaMakeCurrent(ctx_, dummy_, GL_UNSIGNED_BYTE, 4, 4))
      throw std::runtime_error("OSMesa: MakeCurrent failed");
    load_all(gl_);
    setup(sigma);
  }

  ~OsmesaRasterizer() override {
    if (!ctx_) return;
    OSMesaMakeCurrent(ctx_, dummy_, GL_UNSIGNED_BYTE, 4, 4);
    gl_.DeleteBuffers(1, &vbo_);
    gl_.DeleteVertexArrays(1, &vao_);
    gl_.DeleteProgram(program_);
    gl_.DeleteFramebuffers(1, &fbo_);
    gl_.DeleteTextures(1, &tex_);
    OSMesaDestroyContext(ctx_);
  }

  ElectronImage draw(const std::vector<StarSpot>& spots) override {
    OSMesaMakeCurrent(ctx_, dummy_, GL_UNSIGNED_BYTE, 4, 4);
    vertices_.clear();
    vertices_.reserve(spots.size() * 5);
    for (const StarSpot& s : spots) {
      const double ci = std::round(s.x_px), cj = std::round(s.y_px);
      // Centres beyond the guard band cannot touch the image (and GL would drop them anyway).
      if (ci < -guard_ + 1 || ci > w_ + guard_ - 2 || cj < -guard_ + 1 || cj > h_ + guard_ - 2) continue;
      vertices_.insert(vertices_.end(),
                       {static_cast<float>(ci), static_cast<float>(cj), static_cast<float>(s.x_px - ci),
                        static_cast<float>(s.y_px - cj), static_cast<float>(s.flux_e)});
    }
    gl_.BindFramebuffer(GL_FRAMEBUFFER, fbo_);
    gl_.Viewport(0, 0, fw_, fh_);
    gl_.Clear(GL_COLOR_BUFFER_BIT);
    if (!vertices_.empty()) {
      gl_.BindBuffer(GL_ARRAY_BUFFER, vbo_);
      gl_.BufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(vertices_.size() * sizeof(float)), vertices_.data(),
                     GL_STREAM_DRAW);
      gl_.DrawArrays(GL_POINTS, 0, static_cast<GLsizei>(vertices_.size() / 5));
    }
    ElectronImage img{w_, h_, std::vector<float>(static_cast<std::size_t>(w_) * h_)};
    // Window row r holds image row y = r - guard (rows are not flipped: y grows with the window's y).
    gl_.ReadPixels(guard_, guard_, w_, h_, GL_RED, GL_FLOAT, img.e.data());
    if (const GLenum err = gl_.GetError(); err != GL_NO_ERROR) {
      throw std::runtime_error("OSMesa: GL error " + std::to_string(err) + " while drawing");
    }
    return img;
  }

  std::string name() const override { return "osmesa"; }

 private:
  GLuint compile(GLenum type, const char* src) {
    const GLuint s = gl_.CreateShader(type);
    gl_.ShaderSource(s, 1, &src, nullptr);
    gl_.CompileShader(s);
    GLint ok = 0;
    gl_.GetShaderiv(s, GL_COMPILE_STATUS, &ok);
    if (!ok) {
      char log[2048];
      gl_.GetShaderInfoLog(s, sizeof log, nullptr, log);
      throw std::runtime_error(std::string("OSMesa: shader compilation failed: ") + log);
    }
    return s;
  }

  void setup(double sigma) {
    gl_.GenTextures(1, &tex_);
    gl_.BindTexture(GL_TEXTURE_2D, tex_);
    gl_.TexImage2D(GL_TEXTURE_2D, 0, GL_R32F, fw_, fh_, 0, GL_RED, GL_FLOAT, nullptr);
    gl_.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    gl_.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    gl_.GenFramebuffers(1, &fbo_);
    gl_.BindFramebuffer(GL_FRAMEBUFFER, fbo_);
    gl_.FramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, tex_, 0);
    if (gl_.CheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
      throw std::runtime_error("OSMesa: GL_R32F framebuffer incomplete");
    }
    const GLuint vs = compile(GL_VERTEX_SHADER, kVertexShader);
    const GLuint fs = compile(GL_FRAGMENT_SHADER, kFragmentShader);
    program_ = gl_.CreateProgram();
    gl_.AttachShader(program_, vs);
    gl_.AttachShader(program_, fs);
    gl_.LinkProgram(program_);
    GLint ok = 0;
    gl_.GetProgramiv(program_, GL_LINK_STATUS, &ok);
    if (!ok) {
      char log[2048];
      gl_.GetProgramInfoLog(program_, sizeof log, nullptr, log);
      throw std::runtime_error(std::string("OSMesa: program link failed: ") + log);
    }
    gl_.DeleteShader(vs);
    gl_.DeleteShader(fs);
    gl_.UseProgram(program_);
    gl_.Uniform2f(gl_.GetUniformLocation(program_, "u_framebuffer"), static_cast<float>(fw_), static_cast<float>(fh_));
    gl_.Uniform1f(gl_.GetUniformLocation(program_, "u_guard"), static_cast<float>(guard_));
    gl_.Uniform1f(gl_.GetUniformLocation(program_, "u_point_size"), static_cast<float>(2 * radius_ + 1));
    gl_.Uniform1f(gl_.GetUniformLocation(program_, "u_k"), static_cast<float>(1.0 / (std::sqrt(2.0) * sigma)));
    gl_.GenVertexArrays(1, &vao_);
    gl_.BindVertexArray(vao_);
    gl_.GenBuffers(1, &vbo_);
    gl_.BindBuffer(GL_ARRAY_BUFFER, vbo_);
    gl_.VertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, 5 * sizeof(float), nullptr);
    gl_.VertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, 5 * sizeof(float), reinterpret_cast<void*>(2 * sizeof(float)));
    gl_.EnableVertexAttribArray(0);
    gl_.EnableVertexAttribArray(1);
    gl_.Enable(GL_PROGRAM_POINT_SIZE);
    gl_.Enable(GL_BLEND);
    gl_.BlendFunc(GL_ONE, GL_ONE);  // additive: overlapping stars sum their electrons
    gl_.ClearColor(0.0f, 0.0f, 0.0f, 0.0f);
    gl_.PixelStorei(GL_PACK_ALIGNMENT, 4);
    if (const GLenum err = gl_.GetError(); err != GL_NO_ERROR) {
      throw std::runtime_error("OSMesa: GL error " + std::to_string(err) + " during set-up");
    }
  }

  int w_, h_, radius_, guard_ = 0, fw_ = 0, fh_ = 0;
  OSMesaContext ctx_ = nullptr;
  unsigned char dummy_[4 * 4 * 4] = {};
  Gl gl_{};
  GLuint tex_ = 0, fbo_ = 0, program_ = 0, vao_ = 0, vbo_ = 0;
  std::vector<float> vertices_;
};

}  // namespace

std::unique_ptr<StarRasterizer> make_osmesa_rasterizer(int width, int height, double sigma_px) {
  return std::make_unique<OsmesaRasterizer>(width, height, sigma_px);
}

}  // namespace starfix::render
