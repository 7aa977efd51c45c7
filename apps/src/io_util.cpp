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

std::string progress_line(const std::string& what, std::size_t done, std::size_t total, double elapsed_s,
                          std::size_t done_before) {
  char buf[256];
  const double pct = total ? 100.0 * static_cast<double>(done) / static_cast<double>(total) : 100.0;
  int n = std::snprintf(buf, sizeof buf, "%s: %zu/%zu (%3.0f%%)", what.c_str(), done, total, pct);
  auto append = [&](const char* fmt, auto... args) {
    if (n >= 0 && static_cast<std::size_t>(n) < sizeof buf) n += std::snprintf(buf + n, sizeof buf - n, fmt, args...);
  };
  if (done > done_before && elapsed_s > 0.0) {
    const double each_s = elapsed_s / static_cast<double>(done - done_before);
    if (each_s <= 1.0)
      append(" %.1f/s", 1.0 / each_s);
    else
      append(" %.1f s each", each_s);
    if (done < total) {
      const double left_s = each_s * static_cast<double>(total - done);
      if (left_s < 120.0)
        append(", %.0f s left", left_s);
      else if (left_s < 7200.0)
        append(", %.0f min left", left_s / 60.0);
      else
        append(", %.1f h left", left_s / 3600.0);
    }
  }
  return buf;
}

void Progress::step(std::size_t done, const std::string& note) {
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const int decile = total_ ? static_cast<int>(10 * done / total_) : 10;
  if (!tty_ && decile == last_decile_) return;
  last_decile_ = decile;
  const std::string line = progress_line(what_, done, total_, elapsed, done_before_) + (note.empty() ? "" : " " + note);
  if (tty_)
    std::cerr << "\r" << line << "\033[K" << std::flush;
  else
    std::cerr << line << "\n";
}

void Progress::resumed(std::size_t n) {
  done_before_ = n;
  start_ = std::chrono::steady_clock::now();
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
    void resumed(std::size_t n) override { p.resumed(n); }
  };
  sim::RunObserver o;
  o.log = [](const std::string& line) { std::cerr << line << "\n"; };
  o.progress = [](const std::string& what, std::size_t total) -> std::unique_ptr<sim::ProgressSink> {
    return std::make_unique<Sink>(what, total);
  };
  return o;
}

}  // namespace starfix::apps
