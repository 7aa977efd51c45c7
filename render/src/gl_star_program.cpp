// The pitfalls of shared/design/models.md section 8 shape this file:
// - GL entry points come from the context's own proc-address function (never link libGL/libOpenGL: through glvnd
//   an OSMesa context's calls would silently do nothing);
// - point sprites are dropped when their centre leaves the viewport, so the framebuffer has a guard band wider
//   than a stamp and the image is read from its interior;
// - sprite centres are snapped to pixel centres and the exact sub-pixel offset travels as a flat varying (float
//   positions near 1000 px would lose 1e-4 px);
// - GLSL has no erf: a one-sided erfc with 1.2e-7 relative error keeps the PSF tails exact in float.
#include "gl_star_program.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <utility>

namespace starfix::render::gl {

// The GL 3.3 functions this file uses, loaded once per context.
struct StarProgram::Api {
  PFNGLCLEARPROC Clear;
  PFNGLCLEARCOLORPROC ClearColor;
  PFNGLENABLEPROC Enable;
  PFNGLBLENDFUNCPROC BlendFunc;
  PFNGLVIEWPORTPROC Viewport;
  PFNGLREADPIXELSPROC ReadPixels;
  PFNGLPIXELSTOREIPROC PixelStorei;
  PFNGLGETERRORPROC GetError;
  PFNGLGETSTRINGPROC GetString;
  PFNGLDRAWARRAYSPROC DrawArrays;
  PFNGLGENTEXTURESPROC GenTextures;
  PFNGLBINDTEXTUREPROC BindTexture;
  PFNGLTEXIMAGE2DPROC TexImage2D;
  PFNGLTEXPARAMETERIPROC TexParameteri;
  PFNGLDELETETEXTURESPROC DeleteTextures;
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

namespace {

template <class F>
void load(F& f, ProcLoader loader, const std::string& backend, const char* name) {
  f = reinterpret_cast<F>(loader(name));
  if (!f) throw std::runtime_error(backend + ": GL entry point " + name + " not found");
}

void load_all(StarProgram::Api& gl, ProcLoader loader, const std::string& backend) {
#define STARFIX_GL_LOAD(fn) load(gl.fn, loader, backend, "gl" #fn)
  STARFIX_GL_LOAD(Clear);
  STARFIX_GL_LOAD(ClearColor);
  STARFIX_GL_LOAD(Enable);
  STARFIX_GL_LOAD(BlendFunc);
  STARFIX_GL_LOAD(Viewport);
  STARFIX_GL_LOAD(ReadPixels);
  STARFIX_GL_LOAD(PixelStorei);
  STARFIX_GL_LOAD(GetError);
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

}  // namespace

std::string gl_error_name(unsigned code) {
  const char* name = "unknown GL error";
  switch (code) {
    case GL_INVALID_ENUM:
      name = "GL_INVALID_ENUM";
      break;
    case GL_INVALID_VALUE:
      name = "GL_INVALID_VALUE";
      break;
    case GL_INVALID_OPERATION:
      name = "GL_INVALID_OPERATION";
      break;
    case GL_INVALID_FRAMEBUFFER_OPERATION:
      name = "GL_INVALID_FRAMEBUFFER_OPERATION";
      break;
    case GL_OUT_OF_MEMORY:
      name = "GL_OUT_OF_MEMORY";
      break;
    default:
      break;
  }
  char hex[16];
  std::snprintf(hex, sizeof hex, "0x%x", code);
  return std::string(name) + " (" + hex + ")";
}

StarProgram::StarProgram(ProcLoader load, std::string backend, int width, int height, double sigma_px)
    : backend_(std::move(backend)),
      w_(width),
      h_(height),
      radius_(stamp_radius_px(sigma_px)),
      api_(std::make_unique<Api>()) {
  guard_ = radius_ + 2;
  fw_ = w_ + 2 * guard_;
  fh_ = h_ + 2 * guard_;
  if (2 * radius_ + 1 > 255) throw std::runtime_error(backend_ + ": PSF too wide for point sprites");
  load_all(*api_, load, backend_);
  setup(sigma_px);
}

StarProgram::~StarProgram() {
  const Api& gl = *api_;
  gl.DeleteBuffers(1, &vbo_);
  gl.DeleteVertexArrays(1, &vao_);
  gl.DeleteProgram(program_);
  gl.DeleteFramebuffers(1, &fbo_);
  gl.DeleteTextures(1, &tex_);
}

void StarProgram::check(const char* during) const {
  if (const GLenum err = api_->GetError(); err != GL_NO_ERROR) {
    throw std::runtime_error(backend_ + ": GL error " + gl_error_name(err) + " " + during);
  }
}

ContextStrings StarProgram::strings() const {
  auto str = [this](GLenum what) {
    const GLubyte* s = api_->GetString(what);
    return s ? std::string(reinterpret_cast<const char*>(s)) : std::string("?");
  };
  return {str(GL_VENDOR), str(GL_RENDERER), str(GL_VERSION)};
}

ElectronImage StarProgram::draw(const std::vector<StarSpot>& spots) {
  const Api& gl = *api_;
  vertices_.clear();
  vertices_.reserve(spots.size() * 5);
  for (const StarSpot& s : spots) {
    const double ci = std::round(s.x_px), cj = std::round(s.y_px);
    // Centres beyond the guard band cannot touch the image (and GL would drop them anyway).
    if (ci < -guard_ + 1 || ci > w_ + guard_ - 2 || cj < -guard_ + 1 || cj > h_ + guard_ - 2) continue;
    vertices_.insert(vertices_.end(), {static_cast<float>(ci), static_cast<float>(cj), static_cast<float>(s.x_px - ci),
                                       static_cast<float>(s.y_px - cj), static_cast<float>(s.flux_e)});
  }
  gl.BindFramebuffer(GL_FRAMEBUFFER, fbo_);
  gl.Viewport(0, 0, fw_, fh_);
  gl.Clear(GL_COLOR_BUFFER_BIT);
  if (!vertices_.empty()) {
    gl.BindBuffer(GL_ARRAY_BUFFER, vbo_);
    gl.BufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(vertices_.size() * sizeof(float)), vertices_.data(),
                  GL_STREAM_DRAW);
    gl.DrawArrays(GL_POINTS, 0, static_cast<GLsizei>(vertices_.size() / 5));
  }
  ElectronImage img{w_, h_, std::vector<float>(static_cast<std::size_t>(w_) * h_)};
  // Window row r holds image row y = r - guard (rows are not flipped: y grows with the window's y).
  gl.ReadPixels(guard_, guard_, w_, h_, GL_RED, GL_FLOAT, img.e.data());
  check("while drawing");
  return img;
}

namespace {

// A shader's compile or a program's link status; on failure its info log goes into the exception.
template <class GetIv, class GetLog>
void check_built(GLuint object, GLenum status, GetIv get_iv, GetLog get_log, const std::string& what) {
  GLint ok = 0;
  get_iv(object, status, &ok);
  if (ok) return;
  char log[2048];
  get_log(object, sizeof log, nullptr, log);
  throw std::runtime_error(what + ": " + log);
}

}  // namespace

GLuint StarProgram::compile(GLenum type, const char* src) {
  const Api& gl = *api_;
  const GLuint s = gl.CreateShader(type);
  gl.ShaderSource(s, 1, &src, nullptr);
  gl.CompileShader(s);
  check_built(s, GL_COMPILE_STATUS, gl.GetShaderiv, gl.GetShaderInfoLog, backend_ + ": shader compilation failed");
  return s;
}

void StarProgram::setup(double sigma_px) {
  const Api& gl = *api_;
  gl.GenTextures(1, &tex_);
  gl.BindTexture(GL_TEXTURE_2D, tex_);
  gl.TexImage2D(GL_TEXTURE_2D, 0, GL_R32F, fw_, fh_, 0, GL_RED, GL_FLOAT, nullptr);
  gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  gl.GenFramebuffers(1, &fbo_);
  gl.BindFramebuffer(GL_FRAMEBUFFER, fbo_);
  gl.FramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, tex_, 0);
  if (gl.CheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
    throw std::runtime_error(backend_ + ": GL_R32F framebuffer incomplete");
  }
  const GLuint vs = compile(GL_VERTEX_SHADER, kVertexShader);
  const GLuint fs = compile(GL_FRAGMENT_SHADER, kFragmentShader);
  program_ = gl.CreateProgram();
  gl.AttachShader(program_, vs);
  gl.AttachShader(program_, fs);
  gl.LinkProgram(program_);
  check_built(program_, GL_LINK_STATUS, gl.GetProgramiv, gl.GetProgramInfoLog, backend_ + ": program link failed");
  gl.DeleteShader(vs);
  gl.DeleteShader(fs);
  gl.UseProgram(program_);
  gl.Uniform2f(gl.GetUniformLocation(program_, "u_framebuffer"), static_cast<float>(fw_), static_cast<float>(fh_));
  gl.Uniform1f(gl.GetUniformLocation(program_, "u_guard"), static_cast<float>(guard_));
  gl.Uniform1f(gl.GetUniformLocation(program_, "u_point_size"), static_cast<float>(2 * radius_ + 1));
  gl.Uniform1f(gl.GetUniformLocation(program_, "u_k"), static_cast<float>(1.0 / (std::sqrt(2.0) * sigma_px)));
  gl.GenVertexArrays(1, &vao_);
  gl.BindVertexArray(vao_);
  gl.GenBuffers(1, &vbo_);
  gl.BindBuffer(GL_ARRAY_BUFFER, vbo_);
  gl.VertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, 5 * sizeof(float), nullptr);
  gl.VertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, 5 * sizeof(float), reinterpret_cast<void*>(2 * sizeof(float)));
  gl.EnableVertexAttribArray(0);
  gl.EnableVertexAttribArray(1);
  gl.Enable(GL_PROGRAM_POINT_SIZE);
  gl.Enable(GL_BLEND);
  gl.BlendFunc(GL_ONE, GL_ONE);  // additive: overlapping stars sum their electrons
  gl.ClearColor(0.0f, 0.0f, 0.0f, 0.0f);
  gl.PixelStorei(GL_PACK_ALIGNMENT, 4);
  check("during set-up");
}

}  // namespace starfix::render::gl
