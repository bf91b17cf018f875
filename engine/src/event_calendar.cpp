#include "edmd/event_calendar.hpp"

#include <algorithm>

#include "edmd/checkpoint.hpp"
#include "edmd/memory_hint.hpp"
#include "edmd/particle.hpp"

namespace edmd {

void EventCalendar::resize(std::uint32_t nslots) {
  n_ = nslots;
  assign_huge(time_, n_, kNever);
  assign_huge(win_, n_ > 1 ? n_ : 1, 0u);
  rebuild();
}

void EventCalendar::shift(double t0) noexcept {
  for (std::uint32_t s = 0; s < n_; ++s) time_[s] -= t0;
}

void EventCalendar::rebuild() noexcept {
  for (std::uint32_t node = n_ - 1; node >= 1 && n_ > 1; --node) {
    const std::uint32_t a = winner(2 * node), b = winner(2 * node + 1);
    win_[node] = time_[b] < time_[a] ? b : a;
  }
}

void EventCalendar::save(ckpt::Writer& w, const std::string& prefix) const {
  w.put(prefix + "time", time_);
  w.put(prefix + "winner", win_);
}

void EventCalendar::load(const ckpt::Reader& r, const std::string& prefix, std::uint32_t nslots) {
  auto t = r.get<double>(prefix + "time");
  auto win = r.get<std::uint32_t>(prefix + "winner");
  if (t.size() != nslots || win.size() != (nslots > 1 ? nslots : 1))
    throw IoError(r.source() + ": checkpoint event calendar does not fit this system");
  resize(nslots);
  std::copy(t.begin(), t.end(), time_.begin());
  std::copy(win.begin(), win.end(), win_.begin());
}

}  // namespace edmd
