// Limb frames end to end: rendered with refraction, occultation and the Earth's disk, processed into attitudes and
// refraction measurements that agree with the truth within their sigmas.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "starfix/apps/run_cli.hpp"
#include "starfix/core/frame_file.hpp"

namespace starfix::apps {
namespace {

namespace fs = std::filesystem;

TEST(Limb, RefractedStarsAreRenderedAndMeasured) {
  const fs::path dir = fs::temp_directory_path() / "starfix_limb_test";
  fs::remove_all(dir);
  ASSERT_EQ(run_cli({"render", "--random", "12", "--limb", "--seed", "3", "--out", dir.string()}), 0);
  // Truth: refracted stars raised by R, and none drawn below the lowest tangent height.
  int refracted = 0;
  for (int k = 0; k < 12; ++k) {
    char name[32];
    std::snprintf(name, sizeof name, "frame_%06d.fits", k);
    const FrameFile f = read_frame_fits((dir / name).string(), true, false);
    for (const TruthStar& t : f.truth) {
      if (!t.refracted) {
        EXPECT_TRUE(std::isnan(t.h_g_km));
        continue;
      }
      ++refracted;
      EXPECT_GE(t.h_g_km, 10.0 - 0.01);
      EXPECT_GE(t.refraction_arcsec, 0.0);
    }
  }
  EXPECT_GT(refracted, 100);
  const std::string results = (dir.parent_path() / "starfix_limb_test.csv").string();
  const std::string refr = (dir.parent_path() / "starfix_limb_test_refraction.csv").string();
  ASSERT_EQ(run_cli({"process", dir.string(), "--out", results, "--mode", "lis", "--refraction-out", refr}), 0);
  // Every solved limb frame is correct (score exits 1 on a false solution).
  EXPECT_EQ(run_cli({"score", "--results", results, "--frames", dir.string()}), 0);
  // Measured refraction against the truth: normalised errors, and no unrefracted star among them.
  std::map<std::pair<std::string, std::int64_t>, TruthStar> truth;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().extension() != ".fits") continue;
    for (const TruthStar& t : read_frame_fits(e.path().string(), true, false).truth) {
      truth[{e.path().filename().string(), t.id}] = t;
    }
  }
  std::ifstream in(refr);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line.rfind("frame,id,refraction_arcsec,sigma_arcsec,h_g_km", 0), 0u);
  int n = 0, outliers = 0;
  double z2 = 0.0;
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string v; std::getline(ss, v, ',');) f.push_back(v);
    const TruthStar& t = truth.at({f[0], std::stoll(f[1])});
    ASSERT_TRUE(t.refracted) << line;
    const double z = (std::stod(f[2]) - t.refraction_arcsec) / std::stod(f[3]);
    if (std::abs(z) > 5.0) {
      ++outliers;
      continue;
    }
    z2 += z * z;
    ++n;
  }
  EXPECT_GT(n, 20);
  EXPECT_LE(outliers, n / 20 + 1);
  EXPECT_NEAR(std::sqrt(z2 / n), 1.0, 0.35);
}

}  // namespace
}  // namespace starfix::apps
