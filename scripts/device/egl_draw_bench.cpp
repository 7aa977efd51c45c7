// The EGL rasteriser alone, for a GPU machine that has none of starfix's other dependencies (scripts/device-egl-bench
// builds it there from render/src): each EGL platform's context, draw + readback time of a 1024^2 frame of 143 stars
// (the render_bench star count), and the largest difference from the double-precision CPU reference.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>

#include "../../render/src/backends.hpp"

using namespace starfix::render;

int main() {
  constexpr int kW = 1024, kH = 1024, kDraws = 300;
  constexpr double kSigma = 0.8;
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> ux(-10.0, kW + 10.0), uy(-10.0, kH + 10.0), mag(0.0, 8.0);
  std::vector<StarSpot> spots;
  for (int k = 0; k < 143; ++k) spots.push_back({ux(rng), uy(rng), 2.9e5 * std::pow(10.0, -0.4 * mag(rng))});
  const ElectronImage ref = make_cpu_rasterizer(kW, kH, kSigma)->draw(spots);
  int failures = 0;
  for (const auto& [platform, label] :
       {std::pair{EglPlatform::gpu_device, "gpu device"}, std::pair{EglPlatform::surfaceless, "surfaceless"}}) {
    try {
      const auto r = make_egl_backend(kW, kH, kSigma, platform);
      const ElectronImage img = r->draw(spots);
      double worst = 0.0;
      for (std::size_t k = 0; k < img.e.size(); ++k)
        if (ref.e[k] > 1.0f) worst = std::max(worst, std::abs(double(img.e[k]) - ref.e[k]) / ref.e[k]);
      const auto t0 = std::chrono::steady_clock::now();
      for (int k = 0; k < kDraws; ++k) (void)r->draw(spots);
      const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      std::printf(
          "%-12s %s\n  draw + readback 1024^2, 143 stars: %.3f ms (mean of %d); worst relative difference "
          "from the CPU reference above 1 e-: %.2e\n",
          label, r->description().c_str(), ms / kDraws, kDraws, worst);
    } catch (const std::exception& e) {
      std::printf("%-12s cannot start: %s\n", label, e.what());
      ++failures;
    }
  }
  return failures == 2 ? 1 : 0;
}
