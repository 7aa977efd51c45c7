// Speed of the navigator (issue target: one 2700 s trial at 200 Hz <= 1 s): the truth generation (once per run)
// and one trial per case, with the simulated star sensor on the real catalogue: alone (the sensor ray-traces its
// stars) and as in a Monte Carlo, where the trials share each epoch's traced stars (GrazingStarCache).
#include <benchmark/benchmark.h>

#include "starfix/catalog/apparent.hpp"
#include "starfix/nav/simulated_sensor.hpp"
#include "support/built_catalog.hpp"

namespace starfix::nav {
namespace {

struct Fixture {
  std::shared_ptr<std::vector<Vec3>> stars = std::make_shared<std::vector<Vec3>>();
  ViewScore score;
  Trajectory truth;
  std::shared_ptr<const RefractionTable> atmosphere = RefractionTable::us76();
  NavConfig cfg;
  Fixture() {
    const catalog::ApparentPlace ap(Epoch::parse_utc("2015-01-01T00:00:00"));
    for (const auto& s : catalog::filter_by_magnitude(test_support::built_catalog(), 6.5).stars)
      stars->push_back(ap.astrometric(catalog::star_motion(s)));
    score = grazing_star_count(CameraModel(CameraConfig{}), stars);
    truth = generate_trajectory(TrajectorySpec::paper(), CameraModel(CameraConfig{}), score);
    cfg.initial = {53.7, 0.02, 18.7};
    cfg.filter.refraction_min_km = 25.0;
    cfg.filter.refraction_max_km = 45.0;
    cfg.filter.refraction_model_sigma_m = 80.0;
    cfg.star_rate_hz = 10.0;  // the default scenario's
  }
};

const Fixture& fixture() {
  static const Fixture f;
  return f;
}

void BM_GenerateTrajectory(benchmark::State& state) {
  const Fixture& f = fixture();
  for (auto _ : state)
    benchmark::DoNotOptimize(generate_trajectory(TrajectorySpec::paper(), CameraModel(CameraConfig{}), f.score));
}
BENCHMARK(BM_GenerateTrajectory)->Unit(benchmark::kMillisecond);

void BM_Trial(benchmark::State& state) {
  const Fixture& f = fixture();
  const auto c = static_cast<Case>(state.range(0));
  const bool constraint = state.range(1) != 0;
  const bool shared = state.range(2) != 0;
  auto cache = shared ? std::make_shared<GrazingStarCache>() : nullptr;
  std::uint64_t seed = 1;
  if (cache) {  // warmed by one trial, as the first trials of a run do
    SimulatedStarSensor warm(f.truth, f.stars, f.atmosphere, SimulatedSensorConfig{}, 0, nullptr, cache);
    run_trial(f.truth, f.cfg, c, constraint, 0,
              [&warm](const TruthSample& t, const NavSolution& n, std::size_t w) { return warm(t, n, w); });
  }
  for (auto _ : state) {
    auto sim = std::make_shared<SimulatedStarSensor>(f.truth, f.stars, f.atmosphere, SimulatedSensorConfig{}, seed,
                                                     nullptr, cache);
    StarSensorSource source = [sim](const TruthSample& t, const NavSolution& n, std::size_t w) {
      return (*sim)(t, n, w);
    };
    benchmark::DoNotOptimize(run_trial(f.truth, f.cfg, c, constraint, seed++, source));
  }
  state.SetLabel(to_string(c) + (constraint ? " constrained" : "") + ", 2700 s at 200 Hz" +
                 (shared ? ", stars traced once per run" : ""));
}
BENCHMARK(BM_Trial)
    ->Args({static_cast<int>(Case::sins), 0, 0})
    ->Args({static_cast<int>(Case::sins), 1, 0})
    ->Args({static_cast<int>(Case::cns), 1, 0})
    ->Args({static_cast<int>(Case::rcns), 1, 0})
    ->Args({static_cast<int>(Case::cns), 1, 1})
    ->Args({static_cast<int>(Case::rcns), 1, 1})
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace starfix::nav

BENCHMARK_MAIN();
