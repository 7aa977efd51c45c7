#pragma once
// A batch of rendered frames in a folder, as `starfix render` writes it: frame_NNNNNN.fits (pixels, WCS, pose and
// the TRUTH table) with an optional 8-bit PNG preview beside each. Frame k's noise is seeded from the batch seed and
// k alone, so any subset of a batch (a resumed run, another process's share) renders the same pixels.
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "starfix/catalog/sky_index.hpp"
#include "starfix/render/frame_renderer.hpp"

namespace starfix::sim {

std::string batch_frame_name(std::size_t k);  // frame_000042.fits
std::uint64_t batch_frame_seed(std::uint64_t batch_seed, std::size_t k);

struct BatchFrame {
  bool ok = false;
  bool resumed = false;  // a whole frame of this name was already there (core's check_frame_file)
  std::string redone;    // why a frame already there was rendered again (empty: none was there)
  int n_truth = 0;
  std::string message;  // why it failed
};

class RenderBatch {
 public:
  // rasterizer: a name render::make_rasterizer takes (auto, egl, osmesa, cpu).
  RenderBatch(const SensorConfig& sensor, const catalog::SkyIndex& index, const std::string& rasterizer,
              const render::RenderOptions& options, std::string out_dir, std::uint64_t seed, bool png);
  // Renders frame k at the pose (written atomically); with resume, keeps a frame already there that is whole.
  BatchFrame render(std::size_t k, const render::Pose& pose, bool resume);

 private:
  SensorConfig sensor_;
  render::FrameRenderer renderer_;
  render::RenderOptions options_;
  std::string out_dir_;
  std::uint64_t seed_;
  bool png_;
};

// An 8-bit PNG preview of a 16-bit frame: linear stretch between the 1st percentile and a bright level, written
// atomically with OpenCV.
void write_png_preview(const std::string& path, int width, int height, const std::vector<std::uint16_t>& dn);

}  // namespace starfix::sim
