#pragma once
// The GL backends' constructors, compiled only where the build found their libraries (backends.cpp chooses).
#include <memory>
#include <string>

#include "starfix/render/rasterizer.hpp"

namespace starfix::render {

std::unique_ptr<StarRasterizer> make_osmesa_backend(int width, int height, double sigma_px);
std::unique_ptr<StarRasterizer> make_egl_backend(int width, int height, double sigma_px, EglPlatform platform);
std::string egl_error_name(int code);

}  // namespace starfix::render
