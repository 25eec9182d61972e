#include "experiments/progress.hpp"

#include <gtest/gtest.h>

namespace brickyard {
namespace {

// Expected values computed by hand from the counts and times given.

TEST(Progress, NoTimeLeftIsGivenBeforeAnyFrameFollowedTheFirst) {
  ProgressState s{.elapsed_s = 3, .frames_done = 1, .frames_total = 5000, .points_total = 4, .first = {{3.0, 1}}};
  EXPECT_FALSE(frames_per_second(s));
  EXPECT_FALSE(seconds_left(s));
  EXPECT_NE(progress_text(s).find("left ?"), std::string::npos) << progress_text(s);
}

TEST(Progress, TheSetUpBeforeTheFirstFrameDoesNotEnterTheRate) {
  // The first frame came after 3 s of set-up; 2000 more in the next 2 s: 1000 frames/s, 2999 frames left.
  ProgressState s{.elapsed_s = 5, .frames_done = 2001, .frames_total = 5000, .points_total = 0, .first = {{3.0, 1}}};
  EXPECT_DOUBLE_EQ(*frames_per_second(s), 1000.0);
  EXPECT_DOUBLE_EQ(*seconds_left(s), 2.999);  // the naive elapsed × rest / done would say 7.5 s
}

TEST(Progress, ASweepGivesItsFirstEstimateOnceAPointFinishedOrASecondPassed) {
  // 0.5 s after the first frame, no point done yet: unknown. With one point done: 500 frames in 0.5 s, 9000 left.
  ProgressState s{.elapsed_s = 1.5, .frames_done = 501, .frames_total = 9501, .points_total = 3, .first = {{1.0, 1}}};
  EXPECT_FALSE(seconds_left(s));
  s.points_done = 1;
  EXPECT_DOUBLE_EQ(*seconds_left(s), 9.0);
  EXPECT_EQ(progress_text(s), "1/3 points  501/9501 frames  1.0k frames/s  2s elapsed, 9s left");
}

}  // namespace
}  // namespace brickyard
