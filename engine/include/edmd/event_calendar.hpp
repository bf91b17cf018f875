#pragma once
// Isobe-style event calendar: one pending event per particle (its earliest prediction) plus one
// slot for system events, held in a complete binary tournament tree over the slot times.
// Heap layout without padding: internal nodes 1 .. n-1, the leaf of slot s is node n + s (every
// internal node has two children for any n). Each internal node keeps both the slot of the
// earliest time below it and that time: an update walks from the leaf to the root comparing the
// carried winner with the sibling's time, and the sibling's time sits at an address known from
// the leaf alone. Reading it through the sibling's winner slot instead (time[win[sib]]) would make
// every level a load that depends on another load at a random place of the time array: at
// N ~ 1e6 that chain of cache misses was 40% of the prediction cost. The walk stops as soon as a
// node's winner is unchanged. The earliest event is read in O(1). Ties go to the carried winner
// on the way up and to the left subtree in rebuild() (deterministic either way).
// Stale predictions are not removed eagerly: the engine recognises them when they reach the top
// (the partner's collision counter changed) and re-predicts.
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace edmd {

namespace ckpt {
class Writer;
class Reader;
}  // namespace ckpt


class EventCalendar {
 public:
  EventCalendar() = default;
  explicit EventCalendar(std::uint32_t nslots) { resize(nslots); }

  void resize(std::uint32_t nslots);
  std::uint32_t size() const noexcept { return n_; }

  void update(std::uint32_t slot, double t) noexcept {
    // Locals: the stores into win_ could otherwise alias the members and force reloads.
    const std::uint32_t n = n_;
    double* const time = time_.data();
    std::uint32_t* const win = win_.data();
    std::uint32_t node = slot + n;
    time[node] = t;
    if (n < 2) return;
    std::uint32_t w = slot;
    double tw = t;
    do {
      const std::uint32_t sib = node ^ 1u;
      const double ts = time[sib];
      const std::uint32_t ws = sib >= n ? sib - n : win[sib];
      // Branch-free: which side wins is a coin toss for the branch predictor. Ties keep the
      // carried winner (any minimum is a valid winner; the choice is deterministic).
      const auto take = static_cast<std::uint32_t>(-static_cast<std::int32_t>(ts < tw));
      w = (ws & take) | (w & ~take);
      tw = ts < tw ? ts : tw;
      node >>= 1;
      if (win[node] == w && w != slot) return;  // nothing above can change
      win[node] = w;
      time[node] = tw;
    } while (node > 1);
  }
  // Start loading the nodes the next update of `slot` walks first (large N: the leaf and its
  // lowest ancestors are cache misses; the upper levels stay cached). A hint only.
  void prefetch(std::uint32_t slot) const noexcept {
    std::uint32_t node = slot + n_;
    const double* time = time_.data();
    const std::uint32_t* win = win_.data();
    __builtin_prefetch(time + node, 1);
    for (int level = 0; level < 4; ++level) {
      node >>= 1;
      __builtin_prefetch(time + node, 1);
      __builtin_prefetch(win + node, 1);
    }
  }
  // A guess at the event after the top one: the earliest of the winners of the siblings of the
  // top slot's path on its `levels` highest levels (all cached). The true runner-up is the
  // earliest over all levels; with event times spread evenly over the slots it lies on the
  // highest k levels with probability 1 - 2^-k. A hint for prefetching, never for the order:
  // the winner is returned when no sibling is visited.
  // (runner_ups without its third guess: inlined with down = 0, the second-best bookkeeping is
  // dead code and drops out.)
  std::uint32_t runner_up(int levels) const noexcept { return runner_ups(levels, 0).second; }
  // Guesses at the second and third events, for a prefetch two events deep: the second as
  // runner_up(levels); the third the earlier of the second-best of those siblings and of the
  // off-path children on the first `down` levels below the best sibling (the third event lies
  // in one of the two). Exact with all levels; a hint otherwise, never for the order. Slots
  // fall back to the winner where no candidate is visited.
  struct Ahead {
    std::uint32_t second, third;
  };
  Ahead runner_ups(int levels, int down) const noexcept {
    if (n_ < 2) return {0u, 0u};
    const std::uint32_t w = win_[1], leaf = w + n_;
    const int depth = 31 - __builtin_clz(leaf);
    const int m = levels < depth ? levels : depth;
    const double inf = std::numeric_limits<double>::infinity();
    std::uint32_t best = 0, w1 = w, w2 = w;
    double t1 = inf, t2 = inf;
    // Selects, not branches: which sibling is earlier is a coin toss.
    for (int d = 1; d <= m; ++d) {
      const std::uint32_t sib = (leaf >> (depth - d)) ^ 1u;
      const double ts = time_[sib];
      const std::uint32_t ws = winner(sib);
      const bool lt1 = ts < t1, lt2 = ts < t2;
      w2 = lt1 ? w1 : (lt2 ? ws : w2);
      t2 = lt1 ? t1 : (lt2 ? ts : t2);
      w1 = lt1 ? ws : w1;
      t1 = lt1 ? ts : t1;
      best = lt1 ? sib : best;
    }
    // Down the best sibling's subtree along its winner's path.
    std::uint32_t node = best;
    for (int d = 0; d < down && node != 0 && node < n_; ++d) {
      const std::uint32_t left = 2 * node;
      const bool on_left = winner(left) == w1;
      const std::uint32_t off = on_left ? left + 1 : left;
      const double to = time_[off];
      const bool lt = to < t2;
      w2 = lt ? winner(off) : w2;
      t2 = lt ? to : t2;
      node = on_left ? left : left + 1;
    }
    return {w1, w2};
  }
  void prefetch_leaf(std::uint32_t slot) const noexcept { __builtin_prefetch(time_.data() + slot + n_, 1); }
  std::uint32_t top() const noexcept { return n_ < 2 ? 0u : win_[1]; }
  double top_time() const noexcept { return n_ < 2 ? time_[n_] : time_[1]; }
  double time(std::uint32_t slot) const noexcept { return time_[n_ + slot]; }

  // Subtract t0 from every time (re-basing the clock keeps the order).
  void shift(double t0) noexcept;
  // Checkpoints: slot times and the tree exactly (ties resolve as they would have).
  void save(ckpt::Writer& w, const std::string& prefix) const;
  void load(const ckpt::Reader& r, const std::string& prefix, std::uint32_t nslots);
  // Recompute the whole tree from the slot times, O(n).
  void rebuild() noexcept;
  // Slot k takes the time of slot from[k] for k < from.size() (the others keep theirs); rebuilds.
  void permute_slots(const std::vector<std::uint32_t>& from);
  std::size_t memory_bytes() const noexcept {
    return time_.capacity() * sizeof(double) + win_.capacity() * sizeof(std::uint32_t);
  }

 private:
  std::uint32_t winner(std::uint32_t node) const noexcept { return node >= n_ ? node - n_ : win_[node]; }

  std::uint32_t n_ = 0;
  std::vector<double> time_;        // time_[node]: the winner's time of internal node (1 .. n-1),
                                    // the slot time of leaf n + s; time_[0] unused
  std::vector<std::uint32_t> win_;  // win_[node] = slot of the earliest time below internal node (1 .. n-1)
};

}  // namespace edmd
