#include "starfix/sim/render_batch.hpp"

#include <algorithm>
#include <filesystem>
#include <iomanip>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>
#include <stdexcept>

#include "starfix/core/bytes.hpp"
#include "starfix/core/csv.hpp"
#include "starfix/core/frame_file.hpp"
#include "starfix/render/rasterizer.hpp"

namespace starfix::sim {

namespace fs = std::filesystem;

std::string batch_frame_name(std::size_t k) {
  std::ostringstream os;
  os << "frame_" << std::setw(6) << std::setfill('0') << k << ".fits";
  return os.str();
}

std::uint64_t batch_frame_seed(std::uint64_t batch_seed, std::size_t k) {
  return batch_seed * 1000003ULL + k;  // distinct per frame, reproducible per batch
}

RenderBatch::RenderBatch(const SensorConfig& sensor, const catalog::SkyIndex& index, const std::string& rasterizer,
                         const render::RenderOptions& options, std::string out_dir, std::uint64_t seed, bool png)
    : sensor_(sensor),
      renderer_(sensor, index,
                render::make_rasterizer(rasterizer, sensor.camera.width_px, sensor.camera.height_px,
                                        sensor.optics.psf_sigma_px)
                    .rasterizer),
      options_(options),
      out_dir_(std::move(out_dir)),
      seed_(seed),
      png_(png) {
  fs::create_directories(out_dir_);
}

BatchFrame RenderBatch::render(std::size_t k, const render::Pose& pose, bool resume) {
  BatchFrame out;
  const std::string name = batch_frame_name(k);
  const std::string path = (fs::path(out_dir_) / name).string();
  if (resume && fs::exists(path)) {
    // Kept only when whole: a frame cut short by a full disk or a copy, or changed since, is rendered again.
    const FrameCheck c = check_frame_file(path);
    if (c.n_truth) {
      out.ok = out.resumed = true;
      out.n_truth = *c.n_truth;
      return out;
    }
    out.redone = c.problem;
  }
  try {
    const render::RenderedFrame f = renderer_.render(pose, batch_frame_seed(seed_, k), options_);
    write_frame_fits(path, render::frame_header(f, sensor_, sensor_.sensor_seed), renderer_.camera(), f.image.dn,
                     f.truth);
    if (png_)
      write_png_preview((fs::path(out_dir_) / (name.substr(0, name.size() - 5) + ".png")).string(), f.image.width,
                        f.image.height, f.image.dn);
    out.ok = true;
    out.n_truth = static_cast<int>(f.truth.size());
  } catch (const std::exception& e) {
    out.message = e.what();
  }
  return out;
}

std::string encode_batch_frame(const BatchFrame& f) {
  ByteWriter w;
  w.put<bool>(f.ok);
  w.put<bool>(f.resumed);
  w.put_string(f.redone);
  w.put<int>(f.n_truth);
  w.put_string(f.message);
  return w.take();
}

BatchFrame decode_batch_frame(const std::string& bytes) {
  ByteReader r(bytes);
  BatchFrame f;
  f.ok = r.get<bool>();
  f.resumed = r.get<bool>();
  f.redone = r.get_string();
  f.n_truth = r.get<int>();
  f.message = r.get_string();
  return f;
}

BatchIndexWriter::BatchIndexWriter(const std::string& path) : file_(path) {
  file_.stream() << "frame,file,status,time_utc,qw,qx,qy,qz,n_truth,message\n";
}

void BatchIndexWriter::add(std::size_t k, const BatchFrame& f, const std::optional<render::Pose>& pose) {
  std::ostringstream row;
  row << std::setprecision(12) << k << "," << batch_frame_name(k) << "," << (f.ok ? "ok" : "error") << ",";
  if (pose) {
    const Quat& q = pose->q_i_s;
    row << pose->t.iso8601_utc(3) << "," << q.w() << "," << q.x() << "," << q.y() << "," << q.z();
  } else {
    row << ",,,,";
  }
  const std::string message = !f.ok              ? f.message
                              : f.resumed        ? "resumed"
                              : f.redone.empty() ? ""
                                                 : "rendered again: " + f.redone;
  row << "," << (f.ok ? std::to_string(f.n_truth) : "") << ","
      << (message.find_first_of(",\"\n") == std::string::npos ? message : csv_quoted(message)) << "\n";
  write(k, row.str());
}

void BatchIndexWriter::write(std::size_t k, const std::string& row) {
  if (k != next_) {
    pending_.emplace(k, row);
    return;
  }
  file_.stream() << row;
  ++next_;
  for (auto it = pending_.begin(); it != pending_.end() && it->first == next_; it = pending_.erase(it), ++next_)
    file_.stream() << it->second;
}

void BatchIndexWriter::commit() {
  if (!pending_.empty())
    throw std::logic_error("index.csv: frame " + std::to_string(next_) + " has no row (" +
                           std::to_string(pending_.size()) + " later rows wait for it)");
  file_.commit();
}

void write_png_preview(const std::string& path, int width, int height, const std::vector<std::uint16_t>& dn) {
  cv::Mat img(height, width, CV_16UC1, const_cast<std::uint16_t*>(dn.data()));
  std::vector<std::uint16_t> sorted(dn);
  const auto q = [&](double f) {
    auto it = sorted.begin() + static_cast<std::ptrdiff_t>(f * static_cast<double>(sorted.size() - 1));
    std::nth_element(sorted.begin(), it, sorted.end());
    return static_cast<double>(*it);
  };
  const double lo = q(0.01), hi = std::max(lo + 50.0, q(0.9995));
  cv::Mat out;
  img.convertTo(out, CV_8UC1, 255.0 / (hi - lo), -lo * 255.0 / (hi - lo));
  const std::string tmp = path + ".tmp.png";
  if (!cv::imwrite(tmp, out)) throw std::runtime_error(path + ": cannot write PNG");
  std::filesystem::rename(tmp, path);
}

}  // namespace starfix::sim
