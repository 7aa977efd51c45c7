// Identification and attitude on rendered default-sensor frames at random attitudes (detection excluded), with
// and without 10 false stars per frame; tracking; and the whole per-frame loop of `starfix process` (FITS read,
// detection, identification). Per-frame medians and 99th percentiles are reported as counters.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <random>

#include "starfix/catalog/io.hpp"
#include "starfix/render/frame_renderer.hpp"
#include "starfix/starid/identify.hpp"

namespace starfix::starid {
namespace {

struct Frame {
  std::vector<MeasuredStar> stars;
  Quat q_true;
  std::string path;
};

struct Fixture {
  SensorConfig sensor;
  catalog::Catalog cat = catalog::read_catalog_fits(std::string(STARFIX_DATA_DIR) + "/catalog_v8.fits");
  catalog::SkyIndex index{cat};
  PatternDatabase db = PatternDatabase::build(cat, PatternDbOptions{});
  CameraModel cam{sensor.camera};
  catalog::ApparentPlace ap{Epoch::parse_utc("2015-01-01T00:00:00")};
  std::vector<Frame> clean, with_false;
  ExtractOptions eo;
  Fixture() {
    eo.detection.saturation_dn = eo.centroid.saturation_dn = 4080;
    eo.centroid.prnu = 0.01;
    render::FrameRenderer r(sensor, index, render::make_osmesa_rasterizer(1024, 1024, 0.8));
    StarExtractor ex(eo);
    std::mt19937_64 rng(9);
    std::normal_distribution<double> n01;
    const auto dir = std::filesystem::temp_directory_path() / "starfix_identify_bench";
    std::filesystem::create_directories(dir);
    for (int k = 0; k < 200; ++k) {
      render::Pose p;
      p.t = Epoch::parse_utc("2015-01-01T00:00:00");
      p.q_i_s = Quat(n01(rng), n01(rng), n01(rng), n01(rng)).normalized();
      render::RenderOptions o;
      o.false_stars = k % 2 ? 10 : 0;
      const auto f = r.render(p, static_cast<std::uint64_t>(k + 1), o);
      cv::Mat m(1024, 1024, CV_32F);
      for (int y = 0; y < 1024; ++y)
        for (int x = 0; x < 1024; ++x) m.at<float>(y, x) = f.image.at(x, y);
      char name[32];
      std::snprintf(name, sizeof name, "f%03d.fits", k);  // (string concatenation trips GCC 12's -Wrestrict)
      Frame fr{ex.extract(m).stars, p.q_i_s, (dir / name).string()};
      write_frame_fits(fr.path, render::frame_header(f, sensor, 1), cam, f.image.dn, f.truth);
      (k % 2 ? with_false : clean).push_back(fr);
    }
  }
};
Fixture& fx() {
  static Fixture f;
  return f;
}

void report(benchmark::State& state, std::vector<double>& ms) {
  std::sort(ms.begin(), ms.end());
  state.counters["median_ms"] = ms[ms.size() / 2];
  state.counters["p99_ms"] = ms[static_cast<std::size_t>(0.99 * static_cast<double>(ms.size() - 1))];
}

void lis(benchmark::State& state, std::vector<Frame>& frames) {
  const StarIdentifier id(fx().index, fx().db, fx().cam);
  std::vector<double> ms;
  std::size_t k = 0, ok = 0;
  for (auto _ : state) {
    const Frame& f = frames[k++ % frames.size()];
    const auto t0 = std::chrono::steady_clock::now();
    const Solution s = id.lost_in_space(f.stars, fx().ap);
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    ok += s.status == SolveStatus::kOk;
  }
  report(state, ms);
  state.counters["solved_fraction"] = static_cast<double>(ok) / static_cast<double>(k);
}
void BM_LostInSpace(benchmark::State& s) {
  lis(s, fx().clean);
}
void BM_LostInSpaceFalseStars10(benchmark::State& s) {
  lis(s, fx().with_false);
}
// The field of view known within +- 10 %, the camera told 7 % too wide or 6 % too narrow (the real-camera issue's
// target: median <= 5 ms, p95 <= 30 ms).
void lis_unknown_scale(benchmark::State& state, double fov_factor) {
  CameraConfig told = fx().sensor.camera;
  told.fov_x_deg *= fov_factor;
  IdentifyOptions io;
  io.scale_tolerance = 0.1;
  const StarIdentifier id(fx().index, fx().db, CameraModel(told), io);
  std::vector<double> ms;
  std::size_t k = 0, ok = 0;
  double fov_err = 0.0;
  for (auto _ : state) {
    const Frame& f = fx().clean[k++ % fx().clean.size()];
    const auto t0 = std::chrono::steady_clock::now();
    const Solution s = id.lost_in_space(f.stars, fx().ap);
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    if (s.status == SolveStatus::kOk) {
      ++ok;
      fov_err = std::max(fov_err, std::abs(s.focal_px / fx().cam.focal_px() - 1.0));
    }
  }
  report(state, ms);
  std::sort(ms.begin(), ms.end());
  state.counters["p95_ms"] = ms[static_cast<std::size_t>(0.95 * static_cast<double>(ms.size() - 1))];
  state.counters["solved_fraction"] = static_cast<double>(ok) / static_cast<double>(k);
  state.counters["max_focal_error"] = fov_err;
}
void BM_LostInSpaceFov7PercentWide(benchmark::State& s) {
  lis_unknown_scale(s, 1.07);
}
void BM_LostInSpaceFov6PercentNarrow(benchmark::State& s) {
  lis_unknown_scale(s, 0.94);
}
BENCHMARK(BM_LostInSpace)->Unit(benchmark::kMillisecond)->Iterations(1000);
BENCHMARK(BM_LostInSpaceFov7PercentWide)->Unit(benchmark::kMillisecond)->Iterations(500);
BENCHMARK(BM_LostInSpaceFov6PercentNarrow)->Unit(benchmark::kMillisecond)->Iterations(500);
BENCHMARK(BM_LostInSpaceFalseStars10)->Unit(benchmark::kMillisecond)->Iterations(1000);

void BM_Track(benchmark::State& state) {
  const StarIdentifier id(fx().index, fx().db, fx().cam);
  std::vector<double> ms;
  std::size_t k = 0;
  for (auto _ : state) {
    const Frame& f = fx().clean[k++ % fx().clean.size()];
    // Prior 0.1 deg off, as from a gyro-propagated attitude between frames.
    const Quat prior = f.q_true * quat_from_rotvec(Vec3(1e-3, -1e-3, 1e-3));
    const auto t0 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(id.track(f.stars, fx().ap, prior, 0.2 * M_PI / 180.0));
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  report(state, ms);
}
BENCHMARK(BM_Track)->Unit(benchmark::kMillisecond)->Iterations(1000);

// The `starfix process` per-frame loop: read FITS, detect, lost-in-space.
void BM_ProcessLoop(benchmark::State& state) {
  const StarIdentifier id(fx().index, fx().db, fx().cam);
  StarExtractor ex(fx().eo);
  std::size_t k = 0;
  for (auto _ : state) {
    const Frame& f = fx().clean[k++ % fx().clean.size()];
    const auto img = load_image(f.path);
    const auto stars = ex.extract(img.dn).stars;
    benchmark::DoNotOptimize(id.lost_in_space(stars, catalog::ApparentPlace(img.header->t_mid, img.header->v_i)));
  }
  state.counters["frames_per_s"] = benchmark::Counter(static_cast<double>(k), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ProcessLoop)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_PatternDatabaseBuild(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(PatternDatabase::build(fx().cat, PatternDbOptions{}).size());
}
BENCHMARK(BM_PatternDatabaseBuild)->Unit(benchmark::kMillisecond)->Iterations(3);

}  // namespace
}  // namespace starfix::starid

BENCHMARK_MAIN();
