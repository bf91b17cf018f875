#include <gtest/gtest.h>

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
