// Benchmarks of the sky index on the real catalogue (build/data/catalog_v8.fits): building the index and a
// 12-degree field query with apparent places (V <= 7.5). Run with `make bench`.
#include <benchmark/benchmark.h>

#include <numbers>
#include <random>

#include "starfix/catalog/io.hpp"
#include "starfix/catalog/sky_index.hpp"
#include "starfix/core/units.hpp"

namespace starfix::catalog {
namespace {

const Catalog& real_catalog() {
  static const Catalog c = read_catalog_fits(std::string(STARFIX_DATA_DIR) + "/catalog_v8.fits");
  return c;
}

void BM_IndexBuild(benchmark::State& state) {
  const Catalog& c = real_catalog();
  for (auto _ : state) {
    SkyIndex index(c);
    benchmark::DoNotOptimize(index.size());
  }
  state.counters["stars"] = static_cast<double>(c.stars.size());
}
BENCHMARK(BM_IndexBuild)->Unit(benchmark::kMillisecond);

std::vector<Quat> random_attitudes(int n) {
  std::mt19937_64 rng(1);
  std::normal_distribution<double> n01;
  std::vector<Quat> q;
  for (int k = 0; k < n; ++k) q.push_back(Quat(n01(rng), n01(rng), n01(rng), n01(rng)).normalized());
  return q;
}

// One 12x12 deg field at a random attitude, V <= 7.5, apparent places for every returned star.
// ApparentPlace (the Earth's state from eraEpv00) is built once per frame epoch, outside (Arg 0) or inside (Arg 1).
void BM_FieldQueryApparent(benchmark::State& state) {
  static const SkyIndex index(real_catalog());
  const auto attitudes = random_attitudes(1024);
  const Epoch t = Epoch::parse_utc("2015-01-01T00:00:00");
  const ApparentPlace ap_outside(t, Vec3(7000.0, 0.0, 0.0));
  std::size_t k = 0, returned = 0;
  for (auto _ : state) {
    FieldOfView fov{attitudes[k++ % attitudes.size()], 12.0 * kDeg, 12.0 * kDeg, 0.0};
    if (state.range(0) == 1) {
      const ApparentPlace ap(t, Vec3(7000.0, 0.0, 0.0));
      returned += index.field(fov, 7.5, ap).size();
    } else {
      returned += index.field(fov, 7.5, ap_outside).size();
    }
  }
  state.counters["stars_per_query"] = benchmark::Counter(static_cast<double>(returned) / static_cast<double>(k));
}
BENCHMARK(BM_FieldQueryApparent)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace starfix::catalog

BENCHMARK_MAIN();
