#include "sim/event_queue.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/rng.hpp"

namespace brickyard {
namespace {

TEST(EventQueue, EqualTimeEventsPopInInsertionOrder) {
  EventQueue q;
  for (std::int32_t i = 0; i < 100; ++i) q.push(SimTime::from_ns(7), EventKind::arrival, i);
  for (std::int32_t i = 0; i < 100; ++i) {
    const Event e = q.pop();
    EXPECT_EQ(e.a, i);
    EXPECT_EQ(e.time, SimTime::from_ns(7));
  }
  EXPECT_TRUE(q.empty());
}

TEST(EventQueue, PopsByTimeThenInsertionOrderLikeAStableSort) {
  EventQueue q;
  Rng rng(42);
  struct Pushed {
    std::int64_t time;
    std::int32_t id;
  };
  std::vector<Pushed> pushed;
  for (std::int32_t i = 0; i < 5000; ++i) {
    const auto t = static_cast<std::int64_t>(rng.below(50));  // many ties
    pushed.push_back({t, i});
    q.push(SimTime::from_ns(t), EventKind::job_done, i);
  }
  std::stable_sort(pushed.begin(), pushed.end(), [](const Pushed& a, const Pushed& b) { return a.time < b.time; });
  for (const Pushed& p : pushed) {
    const Event e = q.pop();
    ASSERT_EQ(e.a, p.id);
    ASSERT_EQ(e.time.ns(), p.time);
    ASSERT_EQ(q.now().ns(), p.time);
  }
}

TEST(EventQueue, EventsPushedWhilePoppingKeepTheOrder) {
  EventQueue q;
  q.push(SimTime::from_ns(10), EventKind::job_done, 1);
  q.push(SimTime::from_ns(20), EventKind::job_done, 2);
  const Event first = q.pop();
  EXPECT_EQ(first.a, 1);
  // At the current time, and after the pending event at 20 with an equal time: pops after it.
  q.push(SimTime::from_ns(10), EventKind::arrival, 3);
  q.push(SimTime::from_ns(20), EventKind::arrival, 4);
  EXPECT_EQ(q.pop().a, 3);
  EXPECT_EQ(q.pop().a, 2);
  EXPECT_EQ(q.pop().a, 4);
}

TEST(EventQueue, AnEventScheduledInThePastIsAnError) {
  EventQueue q;
  q.push(SimTime::from_ns(100), EventKind::job_done);
  (void)q.pop();
  EXPECT_THROW(q.push(SimTime::from_ns(99), EventKind::job_done), std::invalid_argument);
  EXPECT_NO_THROW(q.push(SimTime::from_ns(100), EventKind::job_done));
}

TEST(EventQueue, TheThreeLanesTogetherPopByTimeThenInsertionOrder) {
  // The same events through the heap, the in-order FIFO and the timer slots pop exactly as through the heap alone.
  EventQueue mixed, plain;
  mixed.reset(4);
  Rng rng(7);
  std::int64_t fifo_time = 0;
  for (std::int32_t i = 0; i < 3000; ++i) {
    const auto lane = rng.below(3);
    std::int64_t t = 0;
    if (lane == 0) {
      t = static_cast<std::int64_t>(rng.below(40));
      mixed.push(SimTime::from_ns(t), EventKind::job_done, i);
    } else if (lane == 1) {
      fifo_time += static_cast<std::int64_t>(rng.below(2));  // many equal times
      t = fifo_time / 75;
      mixed.push_in_order(SimTime::from_ns(t), EventKind::arrival, i);
    } else {
      continue;  // timers below: one pending per slot
    }
    plain.push(SimTime::from_ns(t), EventKind::job_done, i);
  }
  for (std::int32_t slot = 0; slot < 4; ++slot) {
    mixed.set_timer(slot, SimTime::from_ns(100 + slot), EventKind::link_done, 9000 + slot);
    mixed.set_timer(slot, SimTime::from_ns(10 - slot), EventKind::link_done, 8000 + slot);  // replaces the first
    plain.push(SimTime::from_ns(10 - slot), EventKind::link_done, 8000 + slot);
  }
  EXPECT_EQ(mixed.size(), plain.size());
  while (!plain.empty()) {
    ASSERT_FALSE(mixed.empty());
    const Event want = plain.pop();
    const Event got = mixed.pop();
    ASSERT_EQ(got.a, want.a);
    ASSERT_EQ(got.time, want.time);
  }
  EXPECT_TRUE(mixed.empty());
}

TEST(EventQueue, ACancelledTimerNeverPops) {
  EventQueue q;
  q.reset(3);
  q.set_timer(0, SimTime::from_ns(5), EventKind::job_done, 0);
  q.set_timer(1, SimTime::from_ns(3), EventKind::job_done, 1);
  q.set_timer(2, SimTime::from_ns(4), EventKind::job_done, 2);
  q.cancel_timer(1);
  q.cancel_timer(1);  // nothing pending: no effect
  EXPECT_EQ(q.pop().a, 2);
  EXPECT_EQ(q.pop().a, 0);
  EXPECT_TRUE(q.empty());
}

TEST(EventQueue, AnInOrderEventBeforeThePreviousOneIsAnError) {
  EventQueue q;
  q.push_in_order(SimTime::from_ns(10), EventKind::arrival);
  EXPECT_THROW(q.push_in_order(SimTime::from_ns(9), EventKind::arrival), std::invalid_argument);
  EXPECT_NO_THROW(q.push_in_order(SimTime::from_ns(10), EventKind::arrival));
}

TEST(EventQueue, ResetEmptiesTheQueueAndRewindsTheClock) {
  EventQueue q;
  q.push(SimTime::from_ns(5), EventKind::job_done, 1);
  q.push(SimTime::from_ns(9), EventKind::job_done, 2);
  (void)q.pop();
  q.reset();
  EXPECT_TRUE(q.empty());
  EXPECT_EQ(q.now(), SimTime::zero());
  q.push(SimTime::from_ns(1), EventKind::job_done, 3);  // before the old clock: allowed after reset
  EXPECT_EQ(q.pop().a, 3);
}

}  // namespace
}  // namespace brickyard

namespace brickyard {
namespace {

TEST(SimTime, ADurationBeyondTheClockOrASumThatWrapsIsAnError) {
  EXPECT_EQ(SimTime::from_ms(1.5).ns(), 1'500'000);
  EXPECT_EQ(SimTime::from_ms(-2e-6).ns(), -2);
  EXPECT_EQ(SimTime::from_s(0x1p62 * 1e-9).ns(), std::int64_t{1} << 62);  // the largest accepted
  for (const double ms : {4.7e12, -4.7e12, std::numeric_limits<double>::infinity(), std::nan("")}) {
    try {
      (void)SimTime::from_ms(ms);
      FAIL() << ms << " ms was accepted";
    } catch (const SimTimeOverflow& e) {
      EXPECT_NE(std::string(e.what()).find("does not fit the simulated clock"), std::string::npos) << e.what();
    }
  }
  const SimTime big = SimTime::from_ns(std::int64_t{1} << 62);
  EXPECT_EQ((big + SimTime::from_ns((std::int64_t{1} << 62) - 1)).ns(), std::numeric_limits<std::int64_t>::max());
  EXPECT_THROW((void)(big + big), SimTimeOverflow);
  SimTime t = big;
  t += big - SimTime::from_ns(1);
  EXPECT_THROW(t += SimTime::from_ns(1), SimTimeOverflow);
}

}  // namespace
}  // namespace brickyard
