// The progress line of long runs: the rate or the time each, and the time left at the rate so far.
#include <gtest/gtest.h>

#include "starfix/apps/io_util.hpp"

namespace starfix::apps {
namespace {

TEST(ProgressLine, FastStepsShowTheirRateSlowOnesTheirSecondsEach) {
  // 300 frames in 12 s: 25 a second, 700 left at 0.04 s each = 28 s.
  EXPECT_EQ(progress_line("render", 300, 1000, 12.0), "render: 300/1000 ( 30%) 25.0/s, 28 s left");
  // 50 trials in 1450 s: 29 s each, 50 left = 1450 s = 24 min.
  EXPECT_EQ(progress_line("e2e images", 50, 100, 1450.0), "e2e images: 50/100 ( 50%) 29.0 s each, 24 min left");
  // 10 of 1000 trials in 360 s: 990 x 36 s = 9.9 h.
  EXPECT_EQ(progress_line("e2e", 10, 1000, 360.0), "e2e: 10/1000 (  1%) 36.0 s each, 9.9 h left");
}

// A resumed run: 100 trials were done before; 20 more in 400 s are 20 s each, 80 left = 1600 s = 27 min (counting the
// resumed ones in the rate said 3.3 s each and 4 min).
TEST(ProgressLine, AResumedRunsRateCountsOnlyItsOwnSteps) {
  EXPECT_EQ(progress_line("e2e", 120, 200, 400.0, 100), "e2e: 120/200 ( 60%) 20.0 s each, 27 min left");
  EXPECT_EQ(progress_line("e2e", 100, 200, 5.0, 100), "e2e: 100/200 ( 50%)");
}

TEST(ProgressLine, NoRateBeforeTheFirstStepAndNoTimeLeftAtTheEnd) {
  EXPECT_EQ(progress_line("nav", 0, 600, 0.0), "nav: 0/600 (  0%)");
  EXPECT_EQ(progress_line("nav", 600, 600, 120.0), "nav: 600/600 (100%) 5.0/s");
  EXPECT_EQ(progress_line("none", 0, 0, 1.0), "none: 0/0 (100%)");
}

}  // namespace
}  // namespace starfix::apps
