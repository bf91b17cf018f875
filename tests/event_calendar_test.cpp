#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include "edmd/checkpoint.hpp"
#include "edmd/error.hpp"
#include "edmd/event_calendar.hpp"
#include "edmd/particle.hpp"
#include "edmd/random.hpp"

namespace edmd {
namespace {

TEST(EventCalendar, TopIsAlwaysTheEarliestSlot) {
  for (std::uint32_t n : {1u, 2u, 3u, 7u, 64u, 1000u}) {
    EventCalendar cal(n);
    std::vector<double> t(n, kNever);
    Rng rng(n);
    for (int k = 0; k < 20000; ++k) {
      const auto s = static_cast<std::uint32_t>(rng.uniform() * n);
      const double v = rng.uniform() < 0.1 ? kNever : rng.uniform() * 100.0;
      t[s] = v;
      cal.update(s, v);
      std::uint32_t best = 0;
      for (std::uint32_t q = 1; q < n; ++q)
        if (t[q] < t[best]) best = q;
      ASSERT_EQ(cal.top_time(), t[best]);
      ASSERT_EQ(cal.time(cal.top()), cal.top_time());  // the root's stored time is its winner's
    }
    cal.shift(1.0);
    std::uint32_t best = 0;
    for (std::uint32_t q = 1; q < n; ++q)
      if (t[q] < t[best]) best = q;
    EXPECT_EQ(cal.top_time(), t[best] - 1.0);
  }
}

// Over all levels the siblings of the top slot's path hold the earliest time of every other
// slot: runner_up is then exactly the second event. Over fewer levels it is a guess, but always
// a slot whose time is no earlier than the top's.
TEST(EventCalendar, RunnerUpOverAllLevelsIsTheSecondEvent) {
  Rng rng(21);
  for (const std::uint32_t n : {1u, 2u, 3u, 5u, 8u, 13u, 64u, 100u, 1000u, 4097u}) {
    EventCalendar cal(n);
    std::vector<double> t(n);
    for (int round = 0; round < 200; ++round) {
      for (std::uint32_t s = 0; s < n; ++s) {
        t[s] = rng.uniform();
        cal.update(s, t[s]);
      }
      for (int k = 0; k < 50; ++k) {
        const auto s = static_cast<std::uint32_t>(rng.uniform() * n);
        t[s] = rng.uniform();
        cal.update(s, t[s]);
      }
      std::vector<std::uint32_t> order(n);
      for (std::uint32_t s = 0; s < n; ++s) order[s] = s;
      std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) { return t[a] < t[b]; });
      ASSERT_EQ(cal.top(), order[0]);
      if (n < 2) {
        EXPECT_EQ(cal.runner_up(32), 0u);
        continue;
      }
      ASSERT_EQ(cal.runner_up(32), order[1]) << "n = " << n << ", round " << round;
      const auto ahead = cal.runner_ups(32, 32);
      ASSERT_EQ(ahead.second, order[1]) << "n = " << n << ", round " << round;
      if (n > 2) ASSERT_EQ(ahead.third, order[2]) << "n = " << n << ", round " << round;
      for (int levels = 0; levels < 4; ++levels)
        for (int down = 0; down < 3; ++down) {
          const auto g = cal.runner_ups(levels, down);
          ASSERT_LT(g.second, n);
          ASSERT_LT(g.third, n);
          EXPECT_EQ(g.second, cal.runner_up(levels));  // the second guess does not depend on `down`
          EXPECT_GE(t[g.third], t[order[0]]);
        }
      for (int levels = 0; levels < 4; ++levels) {
        const std::uint32_t g = cal.runner_up(levels);
        ASSERT_LT(g, n);
        EXPECT_GE(t[g], t[order[0]]);
        if (levels == 0) EXPECT_EQ(g, order[0]);
      }
    }
  }
}

TEST(EventCalendar, PermutedSlotsCarryTheirTimesAndTheTopFollows) {
  const std::uint32_t n = 101;  // 100 particle slots and a system slot
  EventCalendar cal(n);
  Rng rng(9);
  std::vector<double> t(n);
  for (std::uint32_t s = 0; s < n; ++s) cal.update(s, t[s] = rng.uniform());
  std::vector<std::uint32_t> from(n - 1);
  for (std::uint32_t k = 0; k < n - 1; ++k) from[k] = (37 * k + 11) % (n - 1);  // new slot k is old from[k]
  cal.permute_slots(from);
  for (std::uint32_t k = 0; k < n - 1; ++k) ASSERT_EQ(cal.time(k), t[from[k]]) << k;
  EXPECT_EQ(cal.time(n - 1), t[n - 1]);  // beyond from: untouched
  std::uint32_t best = 0;
  for (std::uint32_t k = 1; k < n; ++k)
    if (cal.time(k) < cal.time(best)) best = k;
  EXPECT_EQ(cal.top(), best);
  EXPECT_EQ(cal.top_time(), cal.time(best));
  // Later updates see the permuted tree.
  cal.update(best, 2.0);
  std::uint32_t next = best == 0 ? 1 : 0;
  for (std::uint32_t k = 0; k < n; ++k)
    if (k != best && cal.time(k) < cal.time(next)) next = k;
  EXPECT_EQ(cal.top(), next);
}

TEST(EventCalendar, RebuildAgreesWithIncrementalUpdates) {
  EventCalendar cal(100);
  Rng rng(3);
  for (std::uint32_t s = 0; s < 100; ++s) cal.update(s, rng.uniform());
  const double before = cal.top_time();
  const auto top = cal.top();
  cal.rebuild();
  EXPECT_EQ(cal.top(), top);
  EXPECT_EQ(cal.top_time(), before);
}

// A saved calendar (slot times and winners; the nodes' times are derived on loading) continues
// exactly as the original, ties included; a winner that is no slot is refused.
TEST(EventCalendar, SaveAndLoadContinueIdentically) {
  const std::uint32_t n = 37;
  EventCalendar a(n);
  Rng rng(5);
  for (std::uint32_t s = 0; s < n; ++s) a.update(s, s % 5 == 0 ? 1.0 : rng.uniform() * 3.0);  // ties at 1.0
  ckpt::Writer w;
  a.save(w, "cal/");
  EventCalendar b;
  b.load(ckpt::Reader(w.payload(), "test"), "cal/", n);
  for (int k = 0; k < 5000; ++k) {
    ASSERT_EQ(a.top(), b.top());
    ASSERT_EQ(a.top_time(), b.top_time());
    const std::uint32_t s = a.top();
    const double t = a.top_time() + (rng.uniform() < 0.3 ? 0.0 : rng.uniform());
    a.update(s, t);
    b.update(s, t);
  }
  EXPECT_THROW(b.load(ckpt::Reader(w.payload(), "test"), "cal/", n + 1), IoError);
  ckpt::Writer bad;
  std::vector<double> times(n, 1.0);
  std::vector<std::uint32_t> winners(n, 0);
  winners[3] = n;  // no such slot
  bad.put("cal/time", times);
  bad.put("cal/winner", winners);
  EXPECT_THROW(b.load(ckpt::Reader(bad.payload(), "test"), "cal/", n), IoError);
}

}  // namespace
}  // namespace edmd
