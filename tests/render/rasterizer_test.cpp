#include "starfix/render/rasterizer.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <numbers>
#include <random>

namespace starfix::render {
namespace {

constexpr int kW = 1024, kH = 1024;
constexpr double kSigma = 0.8;

std::vector<StarSpot> random_spots(int n, std::uint64_t seed, double margin) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> ux(margin, kW - 1 - margin), uy(margin, kH - 1 - margin), mag(0.0, 8.0);
  std::vector<StarSpot> spots;
  for (int k = 0; k < n; ++k) spots.push_back({ux(rng), uy(rng), 2.9e5 * std::pow(10.0, -0.4 * mag(rng))});
  return spots;
}

// The GL backends this build has (the tests below run for each; the build without OSMesa runs them for egl).
std::vector<std::string> gl_backends() {
  std::vector<std::string> out;
  for (const char* name : {"osmesa", "egl"})
    if (rasterizer_built(name)) out.emplace_back(name);
  return out;
}

// One context per backend for the whole suite (a 1024^2 float target each).
StarRasterizer& backend(const std::string& name) {
  static std::map<std::string, std::unique_ptr<StarRasterizer>> made;
  auto& r = made[name];
  if (!r) r = make_rasterizer(name, kW, kH, kSigma).rasterizer;
  return *r;
}

// STARFIX_EXPECT_OSMESA / STARFIX_EXPECT_EGL: what CMake configured this test's render library with.
TEST(Backends, TheBuildHasTheBackendsItWasConfiguredWith) {
  EXPECT_EQ(rasterizer_built("osmesa"), STARFIX_EXPECT_OSMESA);
  EXPECT_EQ(rasterizer_built("egl"), STARFIX_EXPECT_EGL);
  EXPECT_TRUE(rasterizer_built("cpu"));
  EXPECT_FALSE(rasterizer_built("vulkan"));
  ASSERT_FALSE(gl_backends().empty()) << "no GL backend: the tests below would run for none";
}

TEST(Backends, AnUnknownNameIsRefusedWithTheNames) {
  try {
    make_rasterizer("vulkan", 64, 64, kSigma);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "rasterizer 'vulkan': expected auto, egl, osmesa or cpu");
  }
}

TEST(Backends, AutoTakesAGlBackendHereAndSaysWhatItPassedOver) {
  const RasterizerChoice c = make_rasterizer("auto", 64, 64, kSigma);
  EXPECT_NE(c.rasterizer->name(), "cpu");
  // In auto's order: the GPU device first; on a machine without a GPU that is the one passed over, in one line.
  for (const std::string& why : c.passed_over) {
    EXPECT_EQ(why.rfind("egl: ", 0), 0u) << why;
    EXPECT_EQ(why.find('\n'), std::string::npos) << why;
  }
  if (c.rasterizer->name() == "osmesa") {
    ASSERT_EQ(c.passed_over.size(), 1u);  // only the GPU was tried before
    EXPECT_NE(c.passed_over[0].find("GPU"), std::string::npos) << c.passed_over[0];
  }
}

TEST(Backends, ABackendThatCannotStartFallsBackInOrderToTheCpu) {
  // A PSF too wide for a point sprite (stamp > 255 px) stops every GL backend at set-up: auto names each, in its
  // order, and ends with the CPU reference; asked for by name, the backend's own one-line error.
  const double wide_sigma = 40.0;
  const RasterizerChoice c = make_rasterizer("auto", 64, 64, wide_sigma);
  EXPECT_EQ(c.rasterizer->name(), "cpu");
  std::vector<std::string> expected;
  if (rasterizer_built("egl")) expected.push_back("egl: ");  // the GPU device (or no GPU)
  if (rasterizer_built("osmesa")) expected.push_back("osmesa: PSF too wide for point sprites");
  if (rasterizer_built("egl")) expected.push_back("egl: PSF too wide for point sprites");
  ASSERT_EQ(c.passed_over.size(), expected.size());
  for (std::size_t k = 0; k < expected.size(); ++k)
    EXPECT_EQ(c.passed_over[k].rfind(expected[k], 0), 0u) << c.passed_over[k];
  for (const std::string& name : gl_backends()) {
    try {
      make_rasterizer(name, 64, 64, wide_sigma);
      FAIL() << name << ": no exception";
    } catch (const std::runtime_error& e) {
      EXPECT_EQ(std::string(e.what()), name + ": PSF too wide for point sprites");
    }
  }
}

TEST(Backends, ABackendNotBuiltSaysSo) {
  for (const char* name : {"osmesa", "egl"}) {
    if (rasterizer_built(name)) continue;
    try {
      make_rasterizer(name, 64, 64, kSigma);
      FAIL() << name << ": no exception";
    } catch (const std::runtime_error& e) {
      EXPECT_EQ(std::string(e.what()).rfind(std::string(name) + ": not in this build", 0), 0u) << e.what();
    }
  }
}

TEST(Backends, ProbeReportsEachBackendsContext) {
  const std::vector<RasterizerProbe> probes = probe_rasterizers();
  ASSERT_EQ(probes.size(), 4u);
  EXPECT_EQ(probes[0].label, "egl (GPU device)");
  EXPECT_EQ(probes[3].description, "cpu (double-precision reference)");
  for (const RasterizerProbe& p : probes) {
    if (p.label == "osmesa" || p.label == "egl (surfaceless)") {
      EXPECT_EQ(p.error.empty(), p.built) << p.label << ": " << p.error;
      // The GL strings: vendor, renderer and an OpenGL version of 3.3 or later.
      if (p.built) {
        EXPECT_NE(p.description.find(", OpenGL "), std::string::npos) << p.description;
      }
    }
  }
}

// Both GL backends on Mesa's llvmpipe run the same shader through the same compiler: the same floats.
TEST(Backends, EglOnTheCpuDrawsTheSameFloatsAsOsmesa) {
  if (!rasterizer_built("osmesa") || !rasterizer_built("egl")) GTEST_SKIP() << "needs both GL backends";
  const auto egl = make_egl_rasterizer(kW, kH, kSigma, EglPlatform::surfaceless);
  const auto spots = random_spots(500, 33, -10.0);
  const ElectronImage a = egl->draw(spots), b = backend("osmesa").draw(spots);
  ASSERT_EQ(a.e.size(), b.e.size());
  std::size_t differ = 0;
  for (std::size_t k = 0; k < a.e.size(); ++k) differ += a.e[k] != b.e[k];
  EXPECT_EQ(differ, 0u);
}

// Each GL backend against the double-precision reference.
class GlVsCpu : public ::testing::TestWithParam<std::string> {
 protected:
  static StarRasterizer& cpu() { return backend("cpu"); }
  StarRasterizer& gl() const { return backend(GetParam()); }
};

TEST_P(GlVsCpu, PixelsAgreeToAFewPartsIn1e6AboveOneElectron) {
  // Stars everywhere, including partly outside the image (margin -10 px).
  const auto spots = random_spots(500, 31, -10.0);
  const ElectronImage a = gl().draw(spots), b = cpu().draw(spots);
  ASSERT_EQ(a.e.size(), b.e.size());
  double worst = 0.0, worst_bright = 0.0;
  int compared = 0;
  for (std::size_t k = 0; k < a.e.size(); ++k) {
    if (b.e[k] > 100.0) worst_bright = std::max(worst_bright, static_cast<double>(std::abs(a.e[k] - b.e[k]) / b.e[k]));
    if (b.e[k] > 1.0) {
      worst = std::max(worst, static_cast<double>(std::abs(a.e[k] - b.e[k]) / b.e[k]));
      ++compared;
    } else {
      ASSERT_LT(std::abs(a.e[k] - b.e[k]), 1e-5) << k;
    }
  }
  EXPECT_GT(compared, 5000);
  // Measured 2.2e-6 above 1 e- and 1.4e-6 above 100 e- for OSMesa and EGL alike (the float erfc differences of the
  // PSF wings, the shared shader's limit).
  EXPECT_LT(worst, 5e-6);
  EXPECT_LT(worst_bright, 3e-6);
  RecordProperty("worst_relative_difference", std::to_string(worst));
  RecordProperty("worst_relative_difference_above_100e", std::to_string(worst_bright));
}

TEST_P(GlVsCpu, NoiseFreeCentroidsMatchTruth) {
  // Isolated stars: a full-stamp centre of gravity of a pixel-integrated Gaussian is biased by
  // < 1e-6 px at sigma 0.8 (models.md section 7 S-curve), so it measures where GL put the star.
  const int r = stamp_radius_px(kSigma);
  std::vector<StarSpot> spots;
  std::mt19937_64 rng(32);
  std::uniform_real_distribution<double> frac(-0.5, 0.5);
  for (int gy = 0; gy < 20; ++gy)
    for (int gx = 0; gx < 20; ++gx)
      spots.push_back({30.0 + 48.0 * gx + frac(rng), 30.0 + 48.0 * gy + frac(rng), 5000.0});
  const ElectronImage img = gl().draw(spots);
  double worst = 0.0;
  for (const auto& s : spots) {
    double sum = 0, sx = 0, sy = 0;
    const int ci = static_cast<int>(std::lround(s.x_px)), cj = static_cast<int>(std::lround(s.y_px));
    for (int j = cj - r; j <= cj + r; ++j)
      for (int i = ci - r; i <= ci + r; ++i) {
        sum += img.at(i, j);
        sx += i * static_cast<double>(img.at(i, j));
        sy += j * static_cast<double>(img.at(i, j));
      }
    worst = std::max({worst, std::abs(sx / sum - s.x_px), std::abs(sy / sum - s.y_px)});
    EXPECT_NEAR(sum, 5000.0, 5000.0 * 2e-6);  // flux conservation
  }
  EXPECT_LT(worst, 1e-4);
}

TEST_P(GlVsCpu, StarsPartlyOutsideLoseExactlyTheOutsidePart) {
  // A star at x0 near the left edge keeps the fraction Phi((x0 + 0.5)/sigma) of its flux (edge at x = -0.5).
  for (StarRasterizer* r : {&gl(), &cpu()}) {
    for (double x0 : {-2.0, -0.7, 0.0, 0.3, 1.5}) {
      const ElectronImage img = r->draw({{x0, 500.2, 1e4}});
      double sum = 0.0;
      for (int j = 480; j < 520; ++j)
        for (int i = 0; i < 20; ++i) sum += img.at(i, j);
      const double inside = 0.5 * std::erfc(-(x0 + 0.5) / (std::numbers::sqrt2 * kSigma));
      EXPECT_NEAR(sum / 1e4, inside, 2e-6) << r->name() << " x0 = " << x0;
    }
    // Bottom-right corner: both axes cut.
    const ElectronImage img = r->draw({{kW - 0.8, kH - 0.4, 1e4}});
    double sum = 0.0;
    for (int j = kH - 20; j < kH; ++j)
      for (int i = kW - 20; i < kW; ++i) sum += img.at(i, j);
    const double fx = 0.5 * std::erfc((kW - 0.8 - (kW - 0.5)) / (std::numbers::sqrt2 * kSigma));
    const double fy = 0.5 * std::erfc((kH - 0.4 - (kH - 0.5)) / (std::numbers::sqrt2 * kSigma));
    EXPECT_NEAR(sum / 1e4, fx * fy, 2e-6) << r->name();
  }
}

TEST_P(GlVsCpu, RowsAreNotFlipped) {
  const ElectronImage img = gl().draw({{10.0, 3.0, 100.0}});
  EXPECT_NEAR(img.at(10, 3), 100.0 * std::pow(std::erf(0.5 / (std::numbers::sqrt2 * kSigma)), 2), 1e-4);
  EXPECT_LT(img.at(10, kH - 4), 1e-6f);
}

TEST_P(GlVsCpu, EmptyListGivesABlackImage) {
  const ElectronImage img = gl().draw({});
  for (float v : img.e) ASSERT_EQ(v, 0.0f);
}

INSTANTIATE_TEST_SUITE_P(Built, GlVsCpu, ::testing::ValuesIn(gl_backends()),
                         [](const ::testing::TestParamInfo<std::string>& p) { return p.param; });

}  // namespace
}  // namespace starfix::render
