#pragma once
// A batch of rendered frames in a folder, as `starfix render` writes it: frame_NNNNNN.fits (pixels, WCS, pose and
// the TRUTH table) with an optional 8-bit PNG preview beside each. Frame k's noise is seeded from the batch seed and
// k alone, so any subset of a batch (a resumed run, another process's share) renders the same pixels.
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "starfix/catalog/sky_index.hpp"
#include "starfix/core/text_file.hpp"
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

// A frame's outcome as bytes for the work queue (a frame rendered on another process), and back.
std::string encode_batch_frame(const BatchFrame& f);
BatchFrame decode_batch_frame(const std::string& bytes);

// The batch's index.csv (frame,file,status,time_utc,qw,qx,qy,qz,n_truth,message), written in frame order while
// frames finish in any order: only rows that wait for an earlier frame are held, so a batch of any length costs
// the memory of the frames in flight. status is ok or error; message says resumed, rendered again (and why) or why
// the frame failed. commit() puts the file in place (write to a temporary, then rename) once every row is in.
class BatchIndexWriter {
 public:
  explicit BatchIndexWriter(const std::string& path);
  // pose: the frame's pose (empty for a rejected pose-file row, whose message says why).
  void add(std::size_t k, const BatchFrame& f, const std::optional<render::Pose>& pose);
  void commit();  // throws std::logic_error while a row is missing

 private:
  void write(std::size_t k, const std::string& row);
  AtomicFile file_;
  std::size_t next_ = 0;
  std::map<std::size_t, std::string> pending_;
};

// An 8-bit PNG preview of a 16-bit frame: linear stretch between the 1st percentile and a bright level, written
// atomically with OpenCV.
void write_png_preview(const std::string& path, int width, int height, const std::vector<std::uint16_t>& dn);

}  // namespace starfix::sim
