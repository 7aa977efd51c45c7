// Images in the loop (issue target: render + process <= 30 ms per frame): the 126 limb frames of one trial of the
// default scenario, rendered (refraction, the Earth, noise) and processed (detection, tracking with a lost-in-space
// start per window, attitude, refraction stars) by the e2e engine; counters give the mean per frame. Per rasteriser:
// /auto (what e2e takes), /osmesa, /egl (a GPU where there is one, else Mesa's llvmpipe).
#include <benchmark/benchmark.h>
#include <malloc.h>

#include <map>
#include <string>

#include "starfix/config/sensor_yaml.hpp"
#include "starfix/sim/image_loop.hpp"
#include "starfix/sim/monte_carlo.hpp"
#include "support/default_files.hpp"

namespace starfix::sim {
namespace {

struct Fixture {
  config::Scenario sc = config::load_scenario(test::default_scenario_file());
  SensorConfig sensor = config::load_sensor_config(test::default_sensor_file());
  nav::Trajectory truth;
  ImageLoopResources resources;
  std::map<std::string, std::unique_ptr<ImageLoop>> loops;
  Fixture() {
    const auto stars =
        catalogue_directions(test::built_catalog_file(), Epoch::parse_utc(sc.trajectory.launch_utc), sc.star_mag_limit);
    truth = nav::generate_trajectory(sc.trajectory, CameraModel(sensor.camera),
                                     refraction_information_score(stars, sc, sensor));
    resources = load_image_loop_resources(sensor, test::built_catalog_file(), "", sc);
  }
  ImageLoop& loop(const std::string& rasterizer) {
    auto& l = loops[rasterizer];
    if (!l) {
      config::Scenario s = sc;
      s.rasterizer = rasterizer;
      l = std::make_unique<ImageLoop>(sensor, resources, truth, s);
      l->run(0, 0);  // warm-up: the refraction table and the GL pipeline are built on first use
    }
    return *l;
  }
};

// Never destroyed: at exit libOSMesa has torn its state down before static destructors run, and an OSMesa context
// released then crashes (the benchmark exited 139 after printing its figures).
Fixture& fixture() {
  static Fixture* f = new Fixture;
  return *f;
}

void BM_LimbFrameRenderAndProcess(benchmark::State& state, const char* rasterizer) {
  ImageLoop* loop = nullptr;
  try {
    loop = &fixture().loop(rasterizer);
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
    return;
  }
  std::uint64_t seed = 1;
  double render_ms = 0, process_ms = 0, frames = 0;
  for (auto _ : state) {
    const TrialImages t = loop->run(0, seed++);
    for (const auto& r : t.frames) render_ms += r.render_ms, process_ms += r.process_ms, ++frames;
  }
  state.counters["frames"] = benchmark::Counter(frames, benchmark::Counter::kIsRate);
  state.counters["render_ms"] = render_ms / frames;
  state.counters["process_ms"] = process_ms / frames;
}
BENCHMARK_CAPTURE(BM_LimbFrameRenderAndProcess, auto, "auto") -> Unit(benchmark::kMillisecond) -> Iterations(2);
BENCHMARK_CAPTURE(BM_LimbFrameRenderAndProcess, osmesa, "osmesa")->Unit(benchmark::kMillisecond)->Iterations(2);
BENCHMARK_CAPTURE(BM_LimbFrameRenderAndProcess, egl, "egl")->Unit(benchmark::kMillisecond)->Iterations(2);

}  // namespace
}  // namespace starfix::sim

int main(int argc, char** argv) {
  // As the starfix command does (apps/io_util.cpp): keep freed frame buffers in the process.
  mallopt(M_MMAP_THRESHOLD, 256 << 20);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  return 0;
}
