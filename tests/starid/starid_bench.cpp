// Detection + centroiding of full default frames (1024^2, ~30-100 stars), per-star fit cost and background
// estimation. Run with `make bench`.
#include <benchmark/benchmark.h>

#include <random>

#include "starfix/catalog/io.hpp"
#include "starfix/render/frame_renderer.hpp"
#include "starfix/starid/calibration.hpp"
#include "starfix/starid/extract.hpp"

namespace starfix::starid {
namespace {

struct Frames {
  std::vector<cv::Mat> images;
  Frames() {
    const SensorConfig c;
    const catalog::Catalog cat = catalog::read_catalog_fits(std::string(STARFIX_DATA_DIR) + "/catalog_v8.fits");
    const catalog::SkyIndex index(cat);
    render::FrameRenderer r(c, index, render::make_cpu_rasterizer(1024, 1024, 0.8));
    std::mt19937_64 rng(1);
    std::normal_distribution<double> n01;
    for (int k = 0; k < 16; ++k) {
      render::Pose p;
      p.t = Epoch::parse_utc("2015-01-01T00:00:00");
      p.q_i_s = Quat(n01(rng), n01(rng), n01(rng), n01(rng)).normalized();
      const auto f = r.render(p, k + 1);
      cv::Mat m(1024, 1024, CV_32F);
      for (int y = 0; y < 1024; ++y)
        for (int x = 0; x < 1024; ++x) m.at<float>(y, x) = f.image.at(x, y);
      images.push_back(m);
    }
  }
};
const Frames& frames() {
  static const Frames f;
  return f;
}

void BM_ExtractGauss(benchmark::State& state) {
  StarExtractor extractor{ExtractOptions{}};
  std::size_t k = 0, stars = 0;
  for (auto _ : state) {
    const auto r = extractor.extract(frames().images[k++ % frames().images.size()]);
    stars += r.stars.size();
  }
  state.counters["stars_per_frame"] = static_cast<double>(stars) / static_cast<double>(k);
}
BENCHMARK(BM_ExtractGauss)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_Background(benchmark::State& state) {
  std::size_t k = 0;
  for (auto _ : state) benchmark::DoNotOptimize(estimate_background(frames().images[k++ % frames().images.size()]));
}
BENCHMARK(BM_Background)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_Detect(benchmark::State& state) {
  const BackgroundMap bg = estimate_background(frames().images[0]);
  DetectionWorkspace ws;
  cv::Mat clean;
  clean_sharp_pixels(frames().images[0], bg, DetectionOptions{}, clean, nullptr, &ws);
  for (auto _ : state) benchmark::DoNotOptimize(detect_sources(clean, bg, DetectionOptions{}, nullptr, &ws));
}

void BM_CleanSharpPixels(benchmark::State& state) {
  const BackgroundMap bg = estimate_background(frames().images[0]);
  cv::Mat clean;
  DetectionWorkspace ws;
  for (auto _ : state) clean_sharp_pixels(frames().images[0], bg, DetectionOptions{}, clean, nullptr, &ws);
}
BENCHMARK(BM_CleanSharpPixels)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Detect)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_FitPerStar(benchmark::State& state, const char* name) {
  const cv::Mat& img = frames().images[0];
  const BackgroundMap bg = estimate_background(img);
  const auto cands = detect_sources(img, bg, DetectionOptions{});
  const auto c = make_centroider(name, CentroidOptions{});
  std::size_t k = 0, iterations = 0, planes = 0;
  for (auto _ : state) {
    const Candidate& cd = cands[k++ % cands.size()];
    const CentroidResult r = c->measure(img, bg, cd.x, cd.y);
    iterations += r.iterations;
    planes += r.fitted_plane;
    benchmark::DoNotOptimize(r);
  }
  state.counters["iterations"] = static_cast<double>(iterations) / static_cast<double>(k);
  state.counters["planes"] = static_cast<double>(planes) / static_cast<double>(k);
}
BENCHMARK_CAPTURE(BM_FitPerStar, gauss, "gauss")->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_FitPerStar, iwc, "iwc")->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_FitPerStar, cog5, "cog5")->Unit(benchmark::kMicrosecond);

// The calibration: one dark frame into the builder's sums (an e2e command takes 320), and a frame corrected.
cv::Mat dark_frame() {
  const SensorConfig c;
  render::ElectronImage dark;
  dark.width = dark.height = 1024;
  dark.e.assign(1024 * 1024, 0.0f);
  render::DigitalImage d = render::SensorNoise(c).apply(dark, 7);
  cv::Mat dn(1024, 1024, CV_16U);
  std::copy(d.dn.begin(), d.dn.end(), dn.ptr<std::uint16_t>());
  return dn;
}

void BM_CalibrationAdd(benchmark::State& state) {
  const cv::Mat dn = dark_frame();
  CalibrationBuilder b;
  for (auto _ : state) b.add_dark(dn);
}
BENCHMARK(BM_CalibrationAdd)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_ApplyCalibration(benchmark::State& state) {
  const cv::Mat dn = dark_frame();
  CalibrationBuilder b;
  for (int k = 0; k < 2; ++k) b.add_dark(dn), b.add_flat(dn + 1000);
  const DetectorCalibration cal = b.finish();
  cv::Mat out;
  for (auto _ : state) apply_calibration(cal, dn, out);
}
BENCHMARK(BM_ApplyCalibration)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace starfix::starid

BENCHMARK_MAIN();
