// Images in the loop (issue target: render + process <= 30 ms per frame): the 126 limb frames of one trial of the
// default scenario, rendered (OSMesa, refraction, the Earth, noise) and processed (detection, tracking with a
// lost-in-space start per window, attitude, refraction stars) by the e2e engine; counters give the mean per frame.
#include <benchmark/benchmark.h>
#include <malloc.h>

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
  std::unique_ptr<ImageLoop> loop;
  Fixture() {
    const auto stars =
        catalogue_directions(test::built_catalog_file(), Epoch::parse_utc(sc.trajectory.launch_utc), sc.star_mag_limit);
    truth = nav::generate_trajectory(sc.trajectory, CameraModel(sensor.camera),
                                     refraction_information_score(stars, sc, sensor));
    loop = std::make_unique<ImageLoop>(sensor, load_image_loop_resources(sensor, test::built_catalog_file(), "", sc),
                                       truth, sc);
    loop->run(0, 0);  // warm-up: the refraction table and the GL pipeline are built on first use
  }
};

Fixture& fixture() {
  static Fixture f;
  return f;
}

void BM_LimbFrameRenderAndProcess(benchmark::State& state) {
  Fixture& f = fixture();
  std::uint64_t seed = 1;
  double render_ms = 0, process_ms = 0, frames = 0;
  for (auto _ : state) {
    const TrialImages t = f.loop->run(0, seed++);
    for (const auto& r : t.frames) render_ms += r.render_ms, process_ms += r.process_ms, ++frames;
  }
  state.counters["frames"] = benchmark::Counter(frames, benchmark::Counter::kIsRate);
  state.counters["render_ms"] = render_ms / frames;
  state.counters["process_ms"] = process_ms / frames;
}
BENCHMARK(BM_LimbFrameRenderAndProcess)->Unit(benchmark::kMillisecond)->Iterations(2);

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
