// EGL off-screen rasteriser: the shared star program (gl_star_program.hpp) in an EGL context without a window or a
// surface. Two platforms: a GPU found by device enumeration (EGL_EXT_platform_device: how headless NVIDIA machines
// render), or Mesa's surfaceless platform (llvmpipe on the CPU: OSMesa's successor since Mesa 25.1 removed it).
// libEGL is glvnd's; the GL entry points come from eglGetProcAddress (EGL_KHR_client_get_all_proc_addresses), so
// nothing links libGL/libOpenGL.
#include <EGL/egl.h>
#include <EGL/eglext.h>

#include <cstdio>
#include <cstring>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>

#include "backends.hpp"
#include "gl_star_program.hpp"

namespace starfix::render {

std::string egl_error_name(int code) {
  const char* name = "unknown EGL error";
  switch (code) {
    case EGL_SUCCESS:
      name = "EGL_SUCCESS";
      break;
    case EGL_NOT_INITIALIZED:
      name = "EGL_NOT_INITIALIZED";
      break;
    case EGL_BAD_ACCESS:
      name = "EGL_BAD_ACCESS";
      break;
    case EGL_BAD_ALLOC:
      name = "EGL_BAD_ALLOC";
      break;
    case EGL_BAD_ATTRIBUTE:
      name = "EGL_BAD_ATTRIBUTE";
      break;
    case EGL_BAD_CONFIG:
      name = "EGL_BAD_CONFIG";
      break;
    case EGL_BAD_CONTEXT:
      name = "EGL_BAD_CONTEXT";
      break;
    case EGL_BAD_CURRENT_SURFACE:
      name = "EGL_BAD_CURRENT_SURFACE";
      break;
    case EGL_BAD_DISPLAY:
      name = "EGL_BAD_DISPLAY";
      break;
    case EGL_BAD_MATCH:
      name = "EGL_BAD_MATCH";
      break;
    case EGL_BAD_NATIVE_PIXMAP:
      name = "EGL_BAD_NATIVE_PIXMAP";
      break;
    case EGL_BAD_NATIVE_WINDOW:
      name = "EGL_BAD_NATIVE_WINDOW";
      break;
    case EGL_BAD_PARAMETER:
      name = "EGL_BAD_PARAMETER";
      break;
    case EGL_BAD_SURFACE:
      name = "EGL_BAD_SURFACE";
      break;
    case EGL_CONTEXT_LOST:
      name = "EGL_CONTEXT_LOST";
      break;
    case EGL_BAD_DEVICE_EXT:
      name = "EGL_BAD_DEVICE_EXT";
      break;
    default:
      break;
  }
  char hex[16];
  std::snprintf(hex, sizeof hex, "0x%x", static_cast<unsigned>(code));
  return std::string(name) + " (" + hex + ")";
}

namespace {

[[noreturn]] void fail(const std::string& what) {
  throw std::runtime_error("egl: " + what + ": " + egl_error_name(eglGetError()));
}

bool has_extension(const char* list, const char* ext) {
  if (!list) return false;
  const std::size_t n = std::strlen(ext);
  for (const char* p = std::strstr(list, ext); p; p = std::strstr(p + 1, ext)) {
    if ((p == list || p[-1] == ' ') && (p[n] == ' ' || p[n] == '\0')) return true;
  }
  return false;
}

template <class F>
F proc(const char* name) {
  return reinterpret_cast<F>(eglGetProcAddress(name));
}

// One display per platform and device, initialised on first use and kept for the life of the process: eglTerminate
// would end it for every context on it, and would unload Mesa's driver (and its LLVM) under the feet of any other
// user of the display. eglInitialize on an initialised display does nothing, so each rasteriser calls it.
std::mutex g_init_mutex;

struct OpenDisplay {
  EGLDisplay display = EGL_NO_DISPLAY;
  std::string where;  // "surfaceless" or "device /dev/dri/renderD128"
};

OpenDisplay initialise(EGLDisplay d, const std::string& where) {
  if (d == EGL_NO_DISPLAY) fail("no display on the " + where + " platform");
  EGLint major = 0, minor = 0;
  std::lock_guard lock(g_init_mutex);  // two threads' first rasterisers initialise the display once
  if (!eglInitialize(d, &major, &minor)) fail("eglInitialize on the " + where + " platform failed");
  return {d, where};
}

// The first EGL device that is not Mesa's software one.
OpenDisplay open_gpu_device() {
  const char* client = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
  if (!has_extension(client, "EGL_EXT_device_enumeration") || !has_extension(client, "EGL_EXT_platform_device")) {
    throw std::runtime_error("egl: no GPU: this libEGL cannot enumerate devices (EGL_EXT_platform_device)");
  }
  const auto query_devices = proc<PFNEGLQUERYDEVICESEXTPROC>("eglQueryDevicesEXT");
  const auto device_string = proc<PFNEGLQUERYDEVICESTRINGEXTPROC>("eglQueryDeviceStringEXT");
  const auto platform_display = proc<PFNEGLGETPLATFORMDISPLAYEXTPROC>("eglGetPlatformDisplayEXT");
  if (!query_devices || !device_string || !platform_display) {
    throw std::runtime_error("egl: no GPU: the device-enumeration entry points are missing");
  }
  EGLDeviceEXT devices[16];
  EGLint n = 0;
  if (!query_devices(16, devices, &n)) fail("eglQueryDevicesEXT failed");
  for (EGLint i = 0; i < n; ++i) {
    const char* ext = device_string(devices[i], EGL_EXTENSIONS);
    if (has_extension(ext, "EGL_MESA_device_software")) continue;
    std::string where = "device " + std::to_string(i);
    if (has_extension(ext, "EGL_EXT_device_drm")) {
      if (const char* file = device_string(devices[i], EGL_DRM_DEVICE_FILE_EXT)) where += std::string(" ") + file;
    }
    return initialise(platform_display(EGL_PLATFORM_DEVICE_EXT, devices[i], nullptr), where);
  }
  throw std::runtime_error("egl: no GPU among the " + std::to_string(n) + " EGL device(s) (software only)");
}

OpenDisplay open_surfaceless() {
  const char* client = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
  if (!has_extension(client, "EGL_MESA_platform_surfaceless")) {
    throw std::runtime_error("egl: this libEGL has no surfaceless platform (EGL_MESA_platform_surfaceless)");
  }
  const auto platform_display = proc<PFNEGLGETPLATFORMDISPLAYEXTPROC>("eglGetPlatformDisplayEXT");
  if (!platform_display) throw std::runtime_error("egl: eglGetPlatformDisplayEXT is missing");
  return initialise(platform_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr), "surfaceless");
}

class EglRasterizer final : public StarRasterizer {
 public:
  EglRasterizer(int w, int h, double sigma, EglPlatform platform) {
    if (platform == EglPlatform::surfaceless) {
      display_ = open_surfaceless();
    } else if (platform == EglPlatform::gpu_device) {
      display_ = open_gpu_device();
    } else {
      try {
        display_ = open_gpu_device();
      } catch (const std::runtime_error&) {
        display_ = open_surfaceless();
      }
    }
    try {
      create_context();
      make_current();
      program_ = std::make_unique<gl::StarProgram>(&eglGetProcAddress, "egl", w, h, sigma);
      strings_ = program_->strings();
      done_current();
    } catch (...) {
      release();
      throw;
    }
  }

  ~EglRasterizer() override { release(); }

  ElectronImage draw(const std::vector<StarSpot>& spots) override {
    make_current();
    ElectronImage img = program_->draw(spots);
    // Not left current: the next frame may come from another thread (a pool, Python threads), and EGL refuses a
    // context current on two threads.
    done_current();
    return img;
  }

  std::string name() const override { return "egl"; }
  std::string description() const override {
    return "egl (" + display_.where + ": " + strings_.vendor + ", " + strings_.renderer + ", OpenGL " +
           strings_.version + ")";
  }

 private:
  void create_context() {
    const EGLDisplay d = display_.display;
    const char* ext = eglQueryString(d, EGL_EXTENSIONS);
    if (!has_extension(ext, "EGL_KHR_surfaceless_context")) {
      throw std::runtime_error("egl: the " + display_.where +
                               " display cannot make a context current without a "
                               "surface (no EGL_KHR_surfaceless_context)");
    }
    if (!eglBindAPI(EGL_OPENGL_API)) fail("desktop OpenGL is not offered on the " + display_.where + " display");
    EGLConfig config = EGL_NO_CONFIG_KHR;
    if (!has_extension(ext, "EGL_KHR_no_config_context")) {
      const EGLint want[] = {EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_SURFACE_TYPE, EGL_PBUFFER_BIT, EGL_NONE};
      EGLint n = 0;
      if (!eglChooseConfig(d, want, &config, 1, &n) || n < 1)
        fail("no OpenGL config on the " + display_.where + " display");
    }
    // GL 4.5 core where the driver has it, else 3.3 core (all the star program needs).
    for (const auto& [major, minor] : {std::pair{4, 5}, std::pair{3, 3}}) {
      const EGLint attribs[] = {EGL_CONTEXT_MAJOR_VERSION,
                                major,
                                EGL_CONTEXT_MINOR_VERSION,
                                minor,
                                EGL_CONTEXT_OPENGL_PROFILE_MASK,
                                EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                                EGL_NONE};
      context_ = eglCreateContext(d, config, EGL_NO_CONTEXT, attribs);
      if (context_ != EGL_NO_CONTEXT) return;
    }
    fail("cannot create a GL 3.3+ core context on the " + display_.where + " display");
  }

  void make_current() {
    if (!eglMakeCurrent(display_.display, EGL_NO_SURFACE, EGL_NO_SURFACE, context_)) fail("eglMakeCurrent failed");
  }
  void done_current() { eglMakeCurrent(display_.display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT); }

  void release() {
    if (display_.display == EGL_NO_DISPLAY) return;
    if (context_ != EGL_NO_CONTEXT) {
      if (program_ && eglMakeCurrent(display_.display, EGL_NO_SURFACE, EGL_NO_SURFACE, context_)) program_.reset();
      // A context that cannot be made current any more takes its GL objects with it; the program's table stays.
      if (program_) (void)program_.release();
      done_current();
      eglDestroyContext(display_.display, context_);
      context_ = EGL_NO_CONTEXT;
    }
    display_.display = EGL_NO_DISPLAY;  // the display itself stays initialised (see g_init_mutex)
  }

  OpenDisplay display_;
  EGLContext context_ = EGL_NO_CONTEXT;
  std::unique_ptr<gl::StarProgram> program_;
  gl::ContextStrings strings_;
};

}  // namespace

std::unique_ptr<StarRasterizer> make_egl_backend(int width, int height, double sigma_px, EglPlatform platform) {
  return std::make_unique<EglRasterizer>(width, height, sigma_px, platform);
}

}  // namespace starfix::render
