#include "edmd/event_calendar.hpp"

#include <algorithm>

#include "edmd/checkpoint.hpp"
#include "edmd/error.hpp"
#include "edmd/memory_hint.hpp"
#include "edmd/particle.hpp"

namespace edmd {

void EventCalendar::resize(std::uint32_t nslots) {
  // Node numbers run to 2 n - 1 in 32 bits.
  if (nslots > (1u << 31)) throw InputError("event calendar: more than 2^31 slots");
  n_ = nslots;
  assign_huge(time_, 2 * static_cast<std::size_t>(n_), kNever);
  assign_huge(win_, n_ > 1 ? n_ : 1, 0u);
  rebuild();
}

void EventCalendar::shift(double t0) noexcept {
  for (std::size_t node = 1; node < time_.size(); ++node) time_[node] -= t0;
}

void EventCalendar::rebuild() noexcept {
  for (std::uint32_t node = n_ - 1; node >= 1 && n_ > 1; --node) {
    const std::uint32_t left = 2 * node;  // < 2 n_: fits (n_ <= 2^31, see resize)
    const std::uint32_t child = left + (time_[left + 1] < time_[left] ? 1u : 0u);
    win_[node] = winner(child);
    time_[node] = time_[child];
  }
}

void EventCalendar::permute_slots(const std::vector<std::uint32_t>& from) {
  const std::vector<double> old(time_.begin() + n_, time_.begin() + n_ + static_cast<std::ptrdiff_t>(from.size()));
  for (std::size_t k = 0; k < from.size(); ++k) time_[n_ + k] = old[from[k]];
  rebuild();
}

void EventCalendar::save(ckpt::Writer& w, const std::string& prefix) const {
  w.put(prefix + "time", std::vector<double>(time_.begin() + n_, time_.end()));
  w.put(prefix + "winner", win_);
}

void EventCalendar::load(const ckpt::Reader& r, const std::string& prefix, std::uint32_t nslots) {
  auto t = r.get<double>(prefix + "time");
  auto win = r.get<std::uint32_t>(prefix + "winner");
  if (t.size() != nslots || win.size() != (nslots > 1 ? nslots : 1))
    throw IoError(r.source() + ": checkpoint event calendar does not fit this system");
  resize(nslots);
  std::copy(t.begin(), t.end(), time_.begin() + n_);
  std::copy(win.begin(), win.end(), win_.begin());
  // The internal nodes' times follow from the saved winners (older checkpoints do not hold them).
  for (std::uint32_t node = 1; node < n_; ++node) {
    if (win_[node] >= n_) throw IoError(r.source() + ": checkpoint event calendar is corrupt");
    time_[node] = time_[static_cast<std::size_t>(n_) + win_[node]];
  }
}

}  // namespace edmd
