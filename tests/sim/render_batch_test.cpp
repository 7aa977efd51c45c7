// A render batch: frame k's pixels depend on the batch seed and k alone (so a resumed run or another process's
// share of the frames renders them identically), a complete frame is resumed, and the PNG preview is written.
#include "starfix/sim/render_batch.hpp"

#include <gtest/gtest.h>

#include <filesystem>

#include "starfix/catalog/io.hpp"
#include "starfix/config/sensor_yaml.hpp"
#include "starfix/core/frame_file.hpp"
#include "starfix/sim/poses.hpp"
#include "support/built_catalog.hpp"
#include "support/default_files.hpp"

namespace starfix::sim {
namespace {

namespace fs = std::filesystem;

TEST(RenderBatch, FrameDependsOnItsIndexOnlyAndResumes) {
  SensorConfig sensor = config::load_sensor_config(test::default_sensor_file());
  sensor.camera.width_px = sensor.camera.height_px = 256;
  sensor.camera.fov_x_deg = 3.0;
  const catalog::SkyIndex& index = test_support::built_sky_index();
  const auto poses = random_poses(3, 5, Epoch::parse_utc("2015-01-01T00:00:00"));
  const fs::path all = fs::temp_directory_path() / "starfix_batch_all",
                 one = fs::temp_directory_path() / "starfix_batch_one";
  fs::remove_all(all);
  fs::remove_all(one);
  RenderBatch a(sensor, index, "cpu", {}, all.string(), 7, true);
  for (std::size_t k = 0; k < poses.size(); ++k) ASSERT_TRUE(a.render(k, poses[k], false).ok);
  RenderBatch b(sensor, index, "cpu", {}, one.string(), 7, false);
  ASSERT_TRUE(b.render(2, poses[2], false).ok);
  const FrameFile fa = read_frame_fits((all / batch_frame_name(2)).string(), true, true);
  const FrameFile fb = read_frame_fits((one / batch_frame_name(2)).string(), true, true);
  EXPECT_EQ(fa.dn, fb.dn);
  EXPECT_EQ(fa.truth.size(), fb.truth.size());
  EXPECT_EQ(fa.header->frame_seed, batch_frame_seed(7, 2));
  EXPECT_TRUE(fs::exists(all / "frame_000002.png"));
  EXPECT_FALSE(fs::exists(one / "frame_000002.png"));
  // Another frame index gives other noise.
  const FrameFile f1 = read_frame_fits((all / batch_frame_name(1)).string(), false, true);
  EXPECT_NE(f1.dn, fa.dn);
  const BatchFrame again = b.render(2, poses[2], true);
  EXPECT_TRUE(again.ok && again.resumed);
  EXPECT_EQ(again.n_truth, static_cast<int>(fb.truth.size()));
  fs::remove_all(all);
  fs::remove_all(one);
}

TEST(RenderBatch, UnknownRasterizerIsNamed) {
  const SensorConfig sensor = config::load_sensor_config(test::default_sensor_file());
  const catalog::SkyIndex& index = test_support::built_sky_index();
  try {
    RenderBatch b(sensor, index, "vulkan", {}, (fs::temp_directory_path() / "starfix_batch_x").string(), 1, false);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'vulkan'"), std::string::npos);
  }
}

}  // namespace
}  // namespace starfix::sim
