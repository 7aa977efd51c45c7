// Images in the loop (issue target: render + process <= 30 ms per frame): the 126 limb frames of one trial of the
// default scenario, rendered (OSMesa, refraction, the Earth, noise) and processed (detection, tracking with a
// lost-in-space start per window, attitude, refraction stars) by the e2e engine; counters give the mean per frame.
#include <benchmark/benchmark.h>

#include "starfix/apps/config.hpp"
#include "starfix/apps/e2e.hpp"
#include "starfix/apps/io_util.hpp"
#include "starfix/apps/nav_run.hpp"
#include "starfix/apps/paths.hpp"

namespace starfix::apps {
namespace {

struct Fixture {
  Scenario sc = load_scenario("");
  SensorConfig sensor = load_sensor_config("");
  nav::Trajectory truth;
  std::unique_ptr<ImageLoop> loop;
  Fixture() {
    const auto stars =
        catalogue_directions(default_catalog_path(), Epoch::parse_utc(sc.trajectory.launch_utc), sc.star_mag_limit);
    truth = nav::generate_trajectory(sc.trajectory, CameraModel(sensor.camera),
                                     refraction_information_score(stars, sc, sensor));
    loop = std::make_unique<ImageLoop>(sensor, default_catalog_path(), truth, sc);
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
}  // namespace starfix::apps

int main(int argc, char** argv) {
  starfix::apps::keep_freed_memory();  // as the starfix command does
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  return 0;
}
