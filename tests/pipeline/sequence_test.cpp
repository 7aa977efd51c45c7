// The sequence solver: files that cannot be solved come back as errors naming the file, and the run goes on.
#include "starfix/pipeline/sequence.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "starfix/config/sensor_yaml.hpp"
#include "support/default_files.hpp"

namespace starfix::pipeline {
namespace {

TEST(SolveMode, ParsesTheThreeNames) {
  EXPECT_EQ(parse_solve_mode("lis"), SolveMode::kLostInSpace);
  EXPECT_EQ(parse_solve_mode("track"), SolveMode::kTrack);
  EXPECT_EQ(parse_solve_mode("auto"), SolveMode::kAuto);
  EXPECT_THROW(parse_solve_mode("fast"), std::invalid_argument);
}

TEST(SequenceSolver, BadFilesAreErrorsNamingThem) {
  const SensorConfig sensor = config::load_sensor_config(test::default_sensor_file());
  AttitudePipeline pipe(sensor, load_pipeline_resources(sensor, test::built_catalog_file(), ""));
  SequenceSolver seq(pipe, SolveMode::kAuto, 0.01);
  const SequenceFrame missing = seq.solve_file("/nonexistent/frame.fits");
  EXPECT_NE(missing.error.find("/nonexistent/frame.fits"), std::string::npos) << missing.error;
  const std::string small = (std::filesystem::temp_directory_path() / "starfix_sequence_small.png").string();
  cv::imwrite(small, cv::Mat(48, 64, CV_16U, cv::Scalar(100)));
  const SequenceFrame wrong = seq.solve_file(small);
  EXPECT_NE(wrong.error.find(small + ": image is 64x48, the sensor 1024x1024"), std::string::npos) << wrong.error;
  // A frame of the right size but without stars is processed, not an error: it fails to solve.
  const std::string dark = (std::filesystem::temp_directory_path() / "starfix_sequence_dark.png").string();
  cv::imwrite(dark, cv::Mat(1024, 1024, CV_16U, cv::Scalar(100)));
  const SequenceFrame empty = seq.solve_file(dark);
  EXPECT_TRUE(empty.error.empty()) << empty.error;
  EXPECT_NE(empty.result.solution.status, starid::SolveStatus::kOk);
  // A PNG carries no date: the fallback, flagged; with an epoch given, that one.
  EXPECT_TRUE(empty.fallback_epoch);
  EXPECT_NEAR(empty.epoch.seconds_since(Epoch::parse_utc(kFallbackEpochUtc)), 0.0, 1e-9);
  SequenceSolver dated(pipe, SolveMode::kAuto, 0.01, Epoch::parse_utc("2026-12-15T00:00:00"));
  const SequenceFrame given = dated.solve_file(dark);
  EXPECT_FALSE(given.fallback_epoch);
  EXPECT_EQ(given.epoch_source, "--epoch");
  EXPECT_NEAR(given.epoch.seconds_since(Epoch::parse_utc("2026-12-15T00:00:00")), 0.0, 1e-9);
  std::filesystem::remove(small);
  std::filesystem::remove(dark);
}

}  // namespace
}  // namespace starfix::pipeline
