#include "starfix/apps/io_util.hpp"

#include <malloc.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <stdexcept>

#include "starfix/render/rasterizer.hpp"

namespace starfix::apps {

std::string choose_rasterizer(const std::string& name, const SensorConfig& sensor, std::ostream& err) {
  const render::RasterizerChoice c =
      render::make_rasterizer(name, sensor.camera.width_px, sensor.camera.height_px, sensor.optics.psf_sigma_px);
  err << "rasterizer: " << c.rasterizer->description();
  for (std::size_t i = 0; i < c.passed_over.size(); ++i) err << (i ? "; " : "; passed over ") << c.passed_over[i];
  err << "\n";
  return c.rasterizer->name();
}

void keep_freed_memory() {
  mallopt(M_MMAP_THRESHOLD, 256 << 20);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
}

Progress::Progress(std::string what, std::size_t total)
    : what_(std::move(what)),
      total_(total),
      tty_(isatty(STDERR_FILENO) != 0),
      start_(std::chrono::steady_clock::now()) {}

void Progress::step(std::size_t done, const std::string& note) {
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const double rate = elapsed > 0 ? static_cast<double>(done) / elapsed : 0.0;
  const int decile = total_ ? static_cast<int>(10 * done / total_) : 10;
  if (!tty_ && decile == last_decile_) return;
  last_decile_ = decile;
  char buf[256];
  std::snprintf(buf, sizeof buf, "%s: %zu/%zu (%3.0f%%) %.1f/s %s", what_.c_str(), done, total_,
                total_ ? 100.0 * static_cast<double>(done) / static_cast<double>(total_) : 100.0, rate, note.c_str());
  if (tty_)
    std::cerr << "\r" << buf << "\033[K" << std::flush;
  else
    std::cerr << buf << "\n";
}

void Progress::finish(const std::string& summary) {
  if (tty_) std::cerr << "\r\033[K";
  std::cerr << what_ << ": " << summary << "\n";
}

sim::RunObserver terminal_observer() {
  struct Sink : sim::ProgressSink {
    Progress p;
    Sink(const std::string& what, std::size_t total) : p(what, total) {}
    void step(std::size_t done) override { p.step(done); }
    void finish(const std::string& summary) override { p.finish(summary); }
  };
  sim::RunObserver o;
  o.log = [](const std::string& line) { std::cerr << line << "\n"; };
  o.progress = [](const std::string& what, std::size_t total) -> std::unique_ptr<sim::ProgressSink> {
    return std::make_unique<Sink>(what, total);
  };
  return o;
}

}  // namespace starfix::apps
