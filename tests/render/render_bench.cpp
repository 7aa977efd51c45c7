// Per-frame cost of rendering (1024x1024, the default sensor, a real star field of ~100 stars): the OSMesa draw
// with readback, the CPU reference for the same stars (the ratio is reported), the noise, the FITS write, and the
// whole frame. Run with `make bench`.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <numbers>
#include <random>

#include "starfix/catalog/io.hpp"
#include "starfix/core/earth.hpp"
#include "starfix/core/limb.hpp"
#include "starfix/core/units.hpp"
#include "starfix/render/frame_renderer.hpp"

namespace starfix::render {
namespace {

struct Fixture {
  SensorConfig sensor;
  catalog::Catalog catalog = catalog::read_catalog_fits(std::string(STARFIX_DATA_DIR) + "/catalog_v8.fits");
  catalog::SkyIndex index{catalog};
  std::vector<Pose> poses;
  Fixture() {
    std::mt19937_64 rng(1);
    std::normal_distribution<double> n01;
    for (int k = 0; k < 64; ++k) {
      Pose p;
      p.t = Epoch::parse_utc("2015-01-01T00:00:00");
      p.q_i_s = Quat(n01(rng), n01(rng), n01(rng), n01(rng)).normalized();
      poses.push_back(p);
    }
  }
};
Fixture& fixture() {
  static Fixture f;
  return f;
}

std::vector<std::vector<StarSpot>> spot_lists(FrameRenderer& r) {
  std::vector<std::vector<StarSpot>> lists;
  for (const Pose& p : fixture().poses) {
    std::vector<StarSpot> spots;
    r.sources(p, {}, 1, &spots);
    lists.push_back(spots);
  }
  return lists;
}

// A backend by the benchmark's name for it: egl takes a GPU where there is one (EGL device), egl_surfaceless is
// Mesa's llvmpipe on the CPU. Null, with the state skipped, where the backend cannot start.
std::unique_ptr<StarRasterizer> backend(benchmark::State& state, const std::string& name) {
  try {
    if (name == "egl_surfaceless") return make_egl_rasterizer(1024, 1024, 0.8, EglPlatform::surfaceless);
    return make_rasterizer(name, 1024, 1024, 0.8).rasterizer;
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
    return nullptr;
  }
}

// Draw and read back one 1024^2 frame of a random-attitude star list (~90 stars down to V 8).
void BM_Draw(benchmark::State& state, const char* name) {
  Fixture& fx = fixture();
  FrameRenderer r(fx.sensor, fx.index, make_cpu_rasterizer(1024, 1024, 0.8));
  const auto lists = spot_lists(r);
  const auto raster = backend(state, name);
  if (!raster) return;
  std::size_t k = 0, stars = 0;
  for (auto _ : state) {
    const auto& spots = lists[k++ % lists.size()];
    stars += spots.size();
    benchmark::DoNotOptimize(raster->draw(spots).e.data());
  }
  state.counters["stars_per_frame"] = static_cast<double>(stars) / static_cast<double>(k);
  state.SetLabel(raster->description());
}
BENCHMARK_CAPTURE(BM_Draw, osmesa, "osmesa")->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_Draw, egl, "egl")->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_Draw, egl_surfaceless, "egl_surfaceless")->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_Draw, cpu, "cpu")->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_Noise(benchmark::State& state) {
  Fixture& fx = fixture();
  const SensorNoise noise(fx.sensor);
  FrameRenderer r(fx.sensor, fx.index, make_cpu_rasterizer(1024, 1024, 0.8));
  RenderOptions o;
  o.noise = false;
  const ElectronImage signal = r.render(fx.poses[0], 1, o).signal;
  std::uint64_t seed = 0;
  for (auto _ : state) benchmark::DoNotOptimize(noise.apply(signal, ++seed).dn.data());
}
BENCHMARK(BM_Noise)->Unit(benchmark::kMillisecond)->UseRealTime();

// A limb frame as e2e renders them: from 1000 km, the image centre grazing at 35 km, so that the night-side disk
// (300 e-/px) fills the lower part and the limb glow lies across it.
Pose limb_pose(const FrameRenderer& r) {
  Pose pose;
  pose.t = Epoch::parse_utc("2015-01-01T00:00:00");
  pose.r_i = Vec3(wgs84::kA + 1000e3, 0.0, 0.0);
  pose.v_i = Vec3(0.0, 7350.0, 0.0);
  pose.q_i_s = limb_pointing(pose.r_i, C_e_i(pose.t), 0.3, 35e3, 0.0, r.camera());
  return pose;
}

// The noise of the limb frame: most pixels then draw a Poisson deviate of a varying mean.
void BM_NoiseLimb(benchmark::State& state) {
  Fixture& fx = fixture();
  const SensorNoise noise(fx.sensor);
  FrameRenderer r(fx.sensor, fx.index, make_cpu_rasterizer(1024, 1024, 0.8));
  RenderOptions o;
  o.noise = false;
  const ElectronImage signal = r.render(limb_pose(r), 1, o).signal;
  std::size_t lit = 0;
  for (const float e : signal.e) lit += e > 0.0f;
  std::uint64_t seed = 0;
  for (auto _ : state) benchmark::DoNotOptimize(noise.apply(signal, ++seed).dn.data());
  state.counters["lit_fraction"] = static_cast<double>(lit) / static_cast<double>(signal.e.size());
}
BENCHMARK(BM_NoiseLimb)->Unit(benchmark::kMillisecond)->UseRealTime();

// The limb frame's expected signal without its noise: the star sources and their draw (the CPU rasteriser), the
// Earth's disk and glow, the vignetting.
void BM_SignalLimb(benchmark::State& state) {
  Fixture& fx = fixture();
  FrameRenderer r(fx.sensor, fx.index, make_cpu_rasterizer(1024, 1024, 0.8));
  RenderOptions o;
  o.noise = false;
  const Pose pose = limb_pose(r);
  for (auto _ : state) benchmark::DoNotOptimize(r.render(pose, 1, o).signal.e.data());
}
BENCHMARK(BM_SignalLimb)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_FitsWrite(benchmark::State& state) {
  Fixture& fx = fixture();
  FrameRenderer r(fx.sensor, fx.index, make_cpu_rasterizer(1024, 1024, 0.8));
  const RenderedFrame f = r.render(fx.poses[0], 1);
  const std::string path = (std::filesystem::temp_directory_path() / "starfix_bench_frame.fits").string();
  for (auto _ : state) write_frame_fits(path, frame_header(f, fx.sensor, 1), r.camera(), f.image.dn, f.truth);
}
BENCHMARK(BM_FitsWrite)->Unit(benchmark::kMillisecond)->UseRealTime();

// The whole frame as `starfix render` does it: query, draw, noise, FITS write.
void BM_WholeFrame(benchmark::State& state, const char* name) {
  Fixture& fx = fixture();
  auto raster = backend(state, name);
  if (!raster) return;
  state.SetLabel(raster->description());
  FrameRenderer r(fx.sensor, fx.index, std::move(raster));
  const std::string path = (std::filesystem::temp_directory_path() / "starfix_bench_frame.fits").string();
  std::size_t k = 0;
  for (auto _ : state) {
    const RenderedFrame f = r.render(fx.poses[k % fx.poses.size()], k + 1);
    ++k;
    write_frame_fits(path, frame_header(f, fx.sensor, 1), r.camera(), f.image.dn, f.truth);
  }
  state.counters["frames_per_s"] = benchmark::Counter(static_cast<double>(k), benchmark::Counter::kIsRate);
}
BENCHMARK_CAPTURE(BM_WholeFrame, osmesa, "osmesa")->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_WholeFrame, egl, "egl")->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace starfix::render

BENCHMARK_MAIN();
