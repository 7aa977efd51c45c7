#pragma once
// Small terminal and file helpers shared by the subcommands.
#include <chrono>
#include <cstdint>
#include <iosfwd>
#include <string>
#include <vector>

#include "starfix/core/sensor_config.hpp"
#include "starfix/core/text_file.hpp"
#include "starfix/sim/runs.hpp"

namespace starfix::apps {

// One progress line: "what: done/total (pct%) rate, time left". The rate per second at one a second or more, else
// the seconds each (a trial of images takes tens of seconds: "0.0/s" said nothing); the time left at the rate so far.
// done_before of the steps were done by an earlier run (resumed) and are not in elapsed_s.
std::string progress_line(const std::string& what, std::size_t done, std::size_t total, double elapsed_s,
                          std::size_t done_before = 0);

// Progress on stderr: a redrawn line on a terminal, otherwise a line every 10 %.
class Progress {
 public:
  Progress(std::string what, std::size_t total);
  void step(std::size_t done, const std::string& note = "");
  void finish(const std::string& summary);
  // n steps were done before this run: the rate counts from now.
  void resumed(std::size_t n);

 private:
  std::string what_;
  std::size_t total_;
  bool tty_;
  int last_decile_ = -1;
  std::size_t done_before_ = 0;
  std::chrono::steady_clock::time_point start_;
};

// Progress on the terminal and news lines on stderr, for the library's long runs.
sim::RunObserver terminal_observer();

// Starts the named rasteriser once for the sensor, writes one line to err saying which backend draws (and, for
// auto, what it passed over and why), and returns that backend's name, so that every worker of the command draws
// with the same one. Throws as render::make_rasterizer (a named backend that cannot start: its one-line error).
std::string choose_rasterizer(const std::string& name, const SensorConfig& sensor, std::ostream& err);

// Keeps large freed buffers in the process (glibc mmap/trim thresholds raised): every frame allocates ~20 MB of
// images, and returning them to the kernel and faulting them back in cost half of a frame's time on this machine
// (render + process 60 -> 29 ms per limb frame, e2e_bench). Call once at start-up.
void keep_freed_memory();

}  // namespace starfix::apps
