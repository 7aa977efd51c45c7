#include <cmath>

#include "starfix/render/rasterizer.hpp"

namespace starfix::render {

namespace {

class CpuRasterizer final : public StarRasterizer {
 public:
  CpuRasterizer(int w, int h, double sigma) : w_(w), h_(h), sigma_(sigma), radius_(stamp_radius_px(sigma)) {}

  ElectronImage draw(const std::vector<StarSpot>& spots) override {
    ElectronImage img{w_, h_, std::vector<float>(static_cast<std::size_t>(w_) * h_, 0.0f)};
    std::vector<double> ex(2 * radius_ + 1), ey(2 * radius_ + 1);
    for (const StarSpot& s : spots) {
      const int ci = static_cast<int>(std::lround(s.x_px));
      const int cj = static_cast<int>(std::lround(s.y_px));
      for (int k = -radius_; k <= radius_; ++k) {
        ex[k + radius_] = psf_pixel_fraction(ci + k - s.x_px, sigma_);
        ey[k + radius_] = psf_pixel_fraction(cj + k - s.y_px, sigma_);
      }
      for (int dj = -radius_; dj <= radius_; ++dj) {
        const int j = cj + dj;
        if (j < 0 || j >= h_) continue;
        for (int di = -radius_; di <= radius_; ++di) {
          const int i = ci + di;
          if (i < 0 || i >= w_) continue;
          img.at(i, j) += static_cast<float>(s.flux_e * ex[di + radius_] * ey[dj + radius_]);
        }
      }
    }
    return img;
  }
  std::string name() const override { return "cpu"; }
  std::string description() const override { return "cpu (double-precision reference)"; }

 private:
  int w_, h_;
  double sigma_;
  int radius_;
};

}  // namespace

std::unique_ptr<StarRasterizer> make_cpu_rasterizer(int width, int height, double sigma_px) {
  return std::make_unique<CpuRasterizer>(width, height, sigma_px);
}

}  // namespace starfix::render
