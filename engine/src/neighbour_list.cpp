#include "edmd/neighbour_list.hpp"

#include "edmd/checkpoint.hpp"
#include "edmd/error.hpp"
#include "edmd/memory_hint.hpp"

#include <algorithm>
#include <cstring>

namespace edmd {

void NeighbourTable::reset(std::size_t n) { layout(std::vector<std::uint32_t>(n, 12)); }

void NeighbourTable::layout(const std::vector<std::uint32_t>& expect) {
  std::size_t words = 0;
  for (std::uint32_t e : expect) words += room(e) + 1;
  std::vector<std::uint32_t>().swap(pool_);
  pool_.reserve(words + words / kSlack + kPad);
  advise_huge_pages(pool_);
  pool_.assign(kPad, 0u);
  free_.clear();
  live_ = 0;
  assign_huge(head_, expect.size(), 0u);
  for (std::size_t i = 0; i < expect.size(); ++i) head_[i] = allocate(room(expect[i]));
}

std::uint32_t NeighbourTable::allocate(std::uint32_t cap) {
  if (!valid_capacity(cap))
    throw PhysicsError("a neighbour list outgrew 65533 entries (list range far too long for the density)");
  const std::uint32_t cls = size_class(cap);
  std::uint32_t at;
  if (cls < free_.size() && !free_[cls].empty()) {
    at = free_[cls].back();
    free_[cls].pop_back();
  } else {
    // The pool ends in kPad words of padding (remove() reads 16 entries past a block start).
    at = static_cast<std::uint32_t>(pool_.size() - kPad);
    // Grow by 1/kSlack, not the vector's doubling: memory follows the lists.
    if (pool_.size() + cap + 1 > pool_.capacity()) repool(pool_.size() + cap + 1 + pool_.size() / kSlack);
    pool_.resize(pool_.size() + cap + 1, 0u);
  }
  pool_[at] = cap << 16;
  live_ += cap + 1;
  return at;
}

void NeighbourTable::release(std::uint32_t at) noexcept {
  live_ -= (pool_[at] >> 16) + 1;
  const std::uint32_t cls = size_class(pool_[at] >> 16);
  if (cls >= free_.size()) free_.resize(cls + 1);
  free_[cls].push_back(at);  // may allocate; blocks are never returned to the system
}

std::uint32_t NeighbourTable::move(std::uint32_t i, std::uint32_t cap) {
  const std::uint32_t old = head_[i];
  const std::uint32_t n = pool_[old] & 0xFFFFu;
  const std::uint32_t at = allocate(cap);  // may reallocate the pool: offsets stay valid
  std::memcpy(&pool_[at + 1], &pool_[old + 1], n * sizeof(std::uint32_t));
  pool_[at] = (cap << 16) | n;
  release(old);
  head_[i] = at;
  return pool_[at];
}

void NeighbourTable::clear(std::uint32_t i, std::uint32_t expect) {
  const std::uint32_t want = room(expect);
  const std::uint32_t cap = pool_[head_[i]] >> 16;
  // A rebuilt list that fits a freed block of its own size class moves there even when its block
  // would do: lists outgrow their blocks one push at a time, so small free blocks pile up that
  // only a rebuild can take again, while the larger block handed back is what growing lists ask
  // for. Halves the compactions (618 -> 359 per `edmd_bench --cpp 100` elastic nu = 0.40 run,
  // 1099 -> 654 sheared e = 0.70); the list is emptied either way, so nothing is copied.
  const std::uint32_t wc = size_class(want);
  if (want > cap || want + 8 <= cap || (want < cap && wc < free_.size() && !free_[wc].empty())) {
    release(head_[i]);
    head_[i] = allocate(want);
  }
  pool_[head_[i]] = (pool_[head_[i]] >> 16) << 16;
}

void NeighbourTable::compact() {
  // In place, in address order: no second pool (a fresh one per compaction meant a heap grow and
  // trim and page faults on every word, up to 10% of a run in the kernel), and only the blocks
  // behind a free one move. The blocks tile [0, size - kPad). A live block keeps its header and
  // holds its owner in word 1 (that word kept in head_ meanwhile); a free one's header becomes
  // kFreeMark (a live header never is: count <= cap < 2^16 - 1) with its capacity in word 1
  // (every block has at least two words). The walk from block to block then reads only the
  // pool, in order: with the header kept in head_ instead, every step waited for a random load
  // of head_ (the compactions of pools above 10^6 words in one `edmd_bench --scaling` run, N =
  // 97 556 and 10^6: 1.7 of their 2.2 s in that walk, 0.5 s in this one).
  constexpr std::uint32_t kFreeMark = 0xFFFFFFFFu;
  const auto n = static_cast<std::uint32_t>(head_.size());
  for (std::uint32_t i = 0; i < n; ++i) {
    if (i + 16 < n) __builtin_prefetch(&pool_[head_[i + 16] + 1], 1);  // blocks are in address order, not i's
    const std::uint32_t at = head_[i];
    head_[i] = pool_[at + 1];
    pool_[at + 1] = i;
  }
  for (const auto& f : free_)
    for (std::uint32_t at : f) {
      pool_[at + 1] = pool_[at] >> 16;
      pool_[at] = kFreeMark;
    }
  const std::size_t end = pool_.size() - kPad;
  std::size_t to = 0;
  for (std::size_t at = 0; at < end;) {
    const std::uint32_t h = pool_[at];
    if (h == kFreeMark) {
      at += pool_[at + 1] + 1;
      continue;
    }
    const std::uint32_t i = pool_[at + 1];
    const std::uint32_t cap = h >> 16, count = h & 0xFFFFu;
    // A block may shrink to the room a fresh list gets, never grow (it would overwrite the next).
    const std::uint32_t keep = std::min(cap, room(count));
    if (count > 1) std::memmove(&pool_[to + 2], &pool_[at + 2], (count - 1) * sizeof(std::uint32_t));
    pool_[to + 1] = head_[i];
    pool_[to] = (keep << 16) | count;
    head_[i] = static_cast<std::uint32_t>(to);
    to += keep + 1;
    at += cap + 1;
  }
  live_ = to;
  for (auto& f : free_) f.clear();
  pool_.resize(to);
  pool_.resize(to + kPad, 0u);
  // Room to grow until the next compaction is due (fragmented(): free words up to size / kSlack
  // + 64), with a little over for lists that lengthen, so that allocate() rarely copies the pool;
  // a pool left far larger by a transient (lists that lengthened, then shortened) is given back.
  const std::size_t want = to + to / kSlack + to / (4 * kSlack) + kPad + 64;
  if (pool_.capacity() < want || pool_.capacity() > want + want / 16) repool(want);
}

void NeighbourTable::repool(std::size_t capacity) {
  std::vector<std::uint32_t> grown;
  grown.reserve(capacity);
  advise_huge_pages(grown);
  grown.assign(pool_.begin(), pool_.end());
  pool_.swap(grown);
}

void NeighbourTable::relabel(const std::vector<std::uint32_t>& from, const std::vector<std::uint32_t>& inv) {
  std::vector<std::uint32_t> head(head_.size());
  for (std::size_t k = 0; k < head_.size(); ++k) head[k] = head_[from[k]];
  for (std::size_t k = 0; k < head_.size(); ++k) head_[k] = head[k];  // head_ keeps its (huge-page) storage
  for (const std::uint32_t at : head_) {
    std::uint32_t* b = &pool_[at];
    for (std::uint32_t q = 1, n = b[0] & 0xFFFFu; q <= n; ++q) b[q] = inv[b[q]];
  }
}

std::uint32_t NeighbourTable::max_capacity() const noexcept {
  std::uint32_t m = 0;
  for (std::uint32_t h : head_) m = std::max(m, pool_[h] >> 16);
  return m;
}

void CentreGrid::reset(const Box& box, const std::array<double, 3>& width, std::size_t n) {
  for (int d = 0; d < 3; ++d) {
    l_[d] = box.L[d];
    n_[d] = std::max(1, static_cast<int>(std::floor(box.L[d] / width[d])));
    w_[d] = box.L[d] / n_[d];
    inv_w_[d] = 1.0 / w_[d];
  }
  z0_ = -0.5 * box.L[2];
  ncells_ = static_cast<std::uint32_t>(n_[0] * n_[1] * n_[2]);
  // Blocks of 16, 32 or 64 bytes (2, 6, 14 ids) by the mean occupancy; fuller cells chain.
  const double occ = static_cast<double>(n) / static_cast<double>(ncells_);
  words_ = occ <= 1.8 ? 4 : (occ <= 5.5 ? 8 : 16);
  per_ = words_ - 2;
  assign_huge(b_, static_cast<std::size_t>(ncells_) * words_, 0u);
  free_.clear();
  small_ = true;
}

void CentreGrid::set_reach(double r) noexcept {
  // Layers of one query: at most floor(2 r / w_z) + 2; more than n_z visits a layer twice.
  small_ = static_cast<int>(std::floor(2.0 * r * inv_w_[2])) + 2 > n_[2];
}

std::uint32_t CentreGrid::cell_of(double x, double y, double z) const noexcept {
  const int ix = std::clamp(static_cast<int>(std::floor(x * inv_w_[0])), 0, n_[0] - 1);
  const int iy = std::clamp(static_cast<int>(std::floor(y * inv_w_[1])), 0, n_[1] - 1);
  const int iz = std::clamp(static_cast<int>(std::floor((z - z0_) * inv_w_[2])), 0, n_[2] - 1);
  return static_cast<std::uint32_t>(ix + n_[0] * (iy + n_[1] * iz));
}

void CentreGrid::clear() noexcept {
  b_.resize(static_cast<std::size_t>(ncells_) * words_);
  for (std::size_t c = 0; c < ncells_; ++c) b_[c * words_] = b_[c * words_ + 1] = 0;
  free_.clear();
}

void CentreGrid::relabel(const std::vector<std::uint32_t>& inv) noexcept {
  for (std::uint32_t c = 0; c < ncells_; ++c) {
    std::size_t blk = c;
    for (std::uint32_t left = b_[blk * words_];;) {
      const std::uint32_t k = left < per_ ? left : per_;
      for (std::uint32_t q = 0; q < k; ++q) b_[blk * words_ + 2 + q] = inv[b_[blk * words_ + 2 + q]];
      if (left <= per_) break;
      left -= per_;
      blk = b_[blk * words_ + 1];
    }
  }
}

void CentreGrid::insert(std::uint32_t c, std::uint32_t i) {
  const std::uint32_t n = b_[static_cast<std::size_t>(c) * words_];
  if (n >= per_ && n % per_ == 0) {
    // The chain is full: link a new block at its end.
    std::uint32_t blk;
    if (!free_.empty()) {
      blk = free_.back();
      free_.pop_back();
    } else {
      blk = static_cast<std::uint32_t>(b_.size() / words_);
      // Grow by an eighth, not the vector's doubling: memory follows the overflow.
      if (b_.size() + words_ > b_.capacity()) b_.reserve(b_.size() + b_.size() / 8 + words_);
      b_.resize(b_.size() + words_, 0u);
    }
    std::size_t last = c;
    for (std::uint32_t k = n; k > per_; k -= per_) last = b_[last * words_ + 1];
    b_[last * words_ + 1] = blk;
    b_[static_cast<std::size_t>(blk) * words_ + 1] = 0;
  }
  *slot(c, n) = i;
  b_[static_cast<std::size_t>(c) * words_] = n + 1;
}

void CentreGrid::remove(std::uint32_t c, std::uint32_t i) noexcept {
  const std::uint32_t n = b_[static_cast<std::size_t>(c) * words_];
  for (std::uint32_t k = 0; k < n; ++k) {
    std::uint32_t* s = slot(c, k);
    if (*s != i) continue;
    *s = *slot(c, n - 1);  // the last member takes its place
    b_[static_cast<std::size_t>(c) * words_] = n - 1;
    if (n - 1 >= per_ && (n - 1) % per_ == 0) {
      // The last block is empty now: unlink and free it.
      std::size_t prev = c;
      for (std::uint32_t q = n - 1; q > per_; q -= per_) prev = b_[prev * words_ + 1];
      free_.push_back(b_[prev * words_ + 1]);
      b_[prev * words_ + 1] = 0;
    }
    return;
  }
}

void NeighbourTable::save(ckpt::Writer& w, const std::string& prefix) const {
  w.put(prefix + "pool", pool_);
  w.put(prefix + "head", head_);
  w.value(prefix + "live", static_cast<std::uint64_t>(live_));
  std::vector<std::uint32_t> count, flat;
  for (const auto& f : free_) {
    count.push_back(static_cast<std::uint32_t>(f.size()));
    flat.insert(flat.end(), f.begin(), f.end());
  }
  w.put(prefix + "free_count", count);
  w.put(prefix + "free", flat);
}

void NeighbourTable::load(const ckpt::Reader& r, const std::string& prefix, std::size_t n) {
  auto pool = r.get<std::uint32_t>(prefix + "pool");
  auto head = r.get<std::uint32_t>(prefix + "head");
  const auto count = r.get<std::uint32_t>(prefix + "free_count");
  const auto flat = r.get<std::uint32_t>(prefix + "free");
  const auto live_words = r.value<std::uint64_t>(prefix + "live");
  std::size_t total = 0;
  for (auto c : count) total += c;
  bool ok = head.size() == n && pool.size() >= kPad && total == flat.size();
  for (std::size_t i = 0; ok && i < head.size(); ++i) ok = head[i] < pool.size() - kPad;
  for (std::size_t i = 0; ok && i < flat.size(); ++i) ok = flat[i] < pool.size() - kPad;
  // compact() walks the blocks in place: they must tile the pool exactly, each the start of one
  // list or one free block of its size class, every block of a valid capacity, and every listed
  // id must be a particle.
  if (ok) {
    const std::size_t end = pool.size() - kPad;
    std::vector<std::uint8_t> kind(end, 0);  // 1: a list's block, 2: a free block
    for (std::size_t i = 0; ok && i < head.size(); ++i) {
      ok = kind[head[i]] == 0 && (pool[head[i]] & 0xFFFFu) <= (pool[head[i]] >> 16) && valid_capacity(pool[head[i]] >> 16);
      kind[head[i]] = 1;
    }
    for (std::size_t c = 0, at = 0; ok && c < count.size(); ++c)
      for (std::uint32_t k = 0; ok && k < count[c]; ++k, ++at) {
        const std::uint32_t f = flat[at], cap = pool[f] >> 16;
        ok = kind[f] == 0 && valid_capacity(cap) && size_class(cap) == c;
        kind[f] = 2;
      }
    std::size_t at = 0, blocks = 0, live = 0;
    while (ok && at < end) {
      ok = kind[at] != 0;
      const std::uint32_t cap = pool[at] >> 16;
      if (ok && kind[at] == 1) {
        ok = at + cap + 1 <= end;
        live += cap + 1;
        for (std::uint32_t k = 1, m = pool[at] & 0xFFFFu; ok && k <= m; ++k) ok = pool[at + k] < n;
      }
      at += cap + 1;
      ++blocks;
    }
    ok = ok && at == end && blocks == head.size() + flat.size() && live == live_words;
  }
  if (!ok) throw IoError(r.source() + ": checkpoint neighbour lists do not fit this system");
  pool_.swap(pool);
  repool(pool_.size() + pool_.size() / kSlack);
  head_.assign(head.begin(), head.end());
  live_ = live_words;
  free_.assign(count.size(), {});
  std::size_t at = 0;
  for (std::size_t c = 0; c < count.size(); ++c) {
    free_[c].assign(flat.begin() + static_cast<std::ptrdiff_t>(at), flat.begin() + static_cast<std::ptrdiff_t>(at + count[c]));
    at += count[c];
  }
}

void CentreGrid::save(ckpt::Writer& w, const std::string& prefix) const {
  w.put(prefix + "blocks", b_);
  w.put(prefix + "free", free_);
  const std::uint32_t shape[] = {ncells_, words_, small_ ? 1u : 0u};
  w.put(prefix + "shape", shape, 3);
}

void CentreGrid::load(const ckpt::Reader& r, const std::string& prefix) {
  auto b = r.get<std::uint32_t>(prefix + "blocks");
  auto f = r.get<std::uint32_t>(prefix + "free");
  const auto shape = r.get<std::uint32_t>(prefix + "shape");
  if (shape.size() != 3 || shape[0] != ncells_ || shape[1] != words_ || b.size() % words_ != 0 ||
      b.size() < static_cast<std::size_t>(ncells_) * words_)
    throw IoError(r.source() + ": checkpoint shell grid does not fit this system");
  b_.assign(b.begin(), b.end());
  free_.assign(f.begin(), f.end());
  small_ = shape[2] != 0;
}

}  // namespace edmd
