// The message every rank ends the render with when the ranks' schedule hashes differ. Expected texts written by hand
// from the rule in experiments/render_loop.hpp: the largest group of equal hashes (ties: the one with the lowest
// rank) is the one the others differ from.
#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "experiments/render_loop.hpp"

namespace brickyard {
namespace {

TEST(ScheduleMismatch, NamesTheRankWhoseHashDiffersFromTheOthers) {
  const std::vector<std::uint64_t> hashes{5, 5, 0xAB};
  EXPECT_EQ(schedule_mismatch(3, hashes),
            "frame 3: rank 2 (hash 00000000000000ab) computed another schedule than ranks 0, 1 (hash "
            "0000000000000005)");
}

TEST(ScheduleMismatch, OfTwoRanksTheHigherIsNamedAsDiffering) {
  const std::vector<std::uint64_t> hashes{7, 8};
  EXPECT_EQ(schedule_mismatch(0, hashes),
            "frame 0: rank 1 (hash 0000000000000008) computed another schedule than rank 0 (hash 0000000000000007)");
}

TEST(ScheduleMismatch, SeveralOddRanksAreNamedEachWithItsHash) {
  const std::vector<std::uint64_t> hashes{1, 2, 2, 3};
  EXPECT_EQ(schedule_mismatch(12, hashes),
            "frame 12: rank 0 (hash 0000000000000001), rank 3 (hash 0000000000000003) computed other schedules than "
            "ranks 1, 2 (hash 0000000000000002)");
}

}  // namespace
}  // namespace brickyard
