// starfix process end to end on rendered frames (a slewing sequence) plus files that must each get a status:
// a truncated FITS, a blank frame, a frame with 3 stars and an image of the wrong size.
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

std::map<std::string, std::vector<std::string>> read_rows(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  std::map<std::string, std::vector<std::string>> rows;
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string v; std::getline(ss, v, ',');) f.push_back(v);
    rows[f[0]] = f;
  }
  return rows;
}

TEST(Process, SlewSequenceAndBadFilesEachGetAStatus) {
  const fs::path dir = fs::temp_directory_path() / "starfix_process_test";
  fs::remove_all(dir);
  ASSERT_EQ(run_cli({"render", "--poses", std::string(STARFIX_SOURCE_DIR) + "/assets/poses/example.csv", "--out",
                     dir.string()}),
            0);
  // Truncated copy of a frame.
  const fs::path good = dir / "frame_000000.fits";
  fs::copy_file(good, dir / "bad_truncated.fits");
  fs::resize_file(dir / "bad_truncated.fits", 20000);
  // Blank frame, a frame with 3 stars, and a frame of the wrong size (with the same header).
  const FrameFile f = read_frame_fits(good.string());
  const CameraModel cam(CameraConfig{});
  std::vector<std::uint16_t> blank(f.dn.size(), 104);
  write_frame_fits((dir / "bad_blank.fits").string(), *f.header, cam, blank, {});
  std::vector<std::uint16_t> three = blank;
  for (const auto& [x, y] : std::vector<std::pair<int, int>>{{200, 300}, {700, 650}, {400, 900}}) {
    for (int dy = -2; dy <= 2; ++dy)
      for (int dx = -2; dx <= 2; ++dx)
        three[static_cast<std::size_t>((y + dy) * 1024 + x + dx)] =
            static_cast<std::uint16_t>(104 + 800 * std::exp(-(dx * dx + dy * dy) / 1.28));
  }
  write_frame_fits((dir / "bad_three_stars.fits").string(), *f.header, cam, three, {});
  CameraConfig small;
  small.width_px = small.height_px = 512;
  write_frame_fits((dir / "bad_size.fits").string(), *f.header, CameraModel(small),
                   std::vector<std::uint16_t>(512 * 512, 104), {});

  const std::string out = (dir.parent_path() / "starfix_process_test.csv").string();
  // Exit 1: two frames could not be read (the other rows are all written, each frame with its status).
  ASSERT_EQ(run_cli({"process", dir.string(), "--out", out, "--mode", "auto"}), 1);
  const auto rows = read_rows(out);
  ASSERT_EQ(rows.size(), 14u);
  EXPECT_EQ(rows.at("bad_truncated.fits")[1], "error");
  EXPECT_EQ(rows.at("bad_size.fits")[1], "error");
  EXPECT_EQ(rows.at("bad_blank.fits")[1], "too_few_stars");
  EXPECT_EQ(rows.at("bad_three_stars.fits")[1], "too_few_stars");
  int tracked = 0;
  for (int k = 0; k < 10; ++k) {
    char name[32];
    std::snprintf(name, sizeof name, "frame_%06d.fits", k);
    ASSERT_EQ(rows.at(name)[1], "ok") << name;
    tracked += rows.at(name)[2] == "track";
  }
  EXPECT_GE(tracked, 8);  // the first frame (and any after a bad file) is lost-in-space
  // Every solved frame is correct against the truth in its header (score exits 1 on a false solution).
  EXPECT_EQ(run_cli({"score", "--results", out, "--frames", dir.string()}), 0);
}

}  // namespace
}  // namespace starfix::apps
