#include "edmd/observers/cn.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstring>
#include <limits>

#if defined(__AVX2__)
#include <immintrin.h>
#elif defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "edmd/checkpoint.hpp"
#include "edmd/error.hpp"
#include "edmd/h5md_writer.hpp"

namespace edmd {

CnObserver::CnObserver(const ObserverContext& ctx, const CnParams& p)
    : obs::BlockedObserver(ctx, kBins + 2 * p.bins), p_(p),
      memory_(p.memory_time > 0.0 ? p.memory_time : obs::time_unit(ctx.box)), t_warm_(ctx.t_start + memory_),
      base_(ctx.t_start), overflow_(ctx.n), has_overflow_((ctx.n + 63) / 64, 0), next_sweep_(ctx.t_start + 0.25 * memory_) {
  if (p_.bins == 0 || !(p_.width_over_sqrt_t > 0.0)) throw InputError("cn: bins and bin width must be positive");
  if (!(p_.calibration_temperature >= 0.0) || !std::isfinite(p_.calibration_temperature))
    throw InputError("cn: the calibration temperature must be >= 0 (0: measured)");
  Slots empty{};
  std::fill(std::begin(empty.partner), std::end(empty.partner), kEmpty);
  std::fill(std::begin(empty.t), std::end(empty.t), -std::numeric_limits<float>::infinity());
  slots_.assign(ctx.n, empty);
  if (p_.calibration_temperature > 0.0) {
    t_cal_ = p_.calibration_temperature;
    width_ = p_.width_over_sqrt_t * std::sqrt(t_cal_);
    inv_width_ = 1.0 / width_;
    p_.calibration_collisions = 0;
  } else {
    pending_.reserve(std::max<std::size_t>(1, p_.calibration_collisions));
  }
}

CnObserver::LineMasks CnObserver::line_masks(const Slots& l, std::uint32_t key, double rel, double memory) noexcept {
  static_assert(kSlots == 8 && offsetof(Slots, t) == 32);
  LineMasks m;
#if defined(__AVX2__)
  const auto now = static_cast<float>(rel), mem = static_cast<float>(memory);
  __m256i p;
  std::memcpy(&p, l.partner, sizeof p);  // an aligned load (memcpy: no cast)
  const __m256 tf = _mm256_load_ps(l.t);
  const __m256d t0 = _mm256_cvtps_pd(_mm256_castps256_ps128(tf)), t1 = _mm256_cvtps_pd(_mm256_extractf128_ps(tf, 1));
  const __m256d rd = _mm256_set1_pd(rel), md = _mm256_set1_pd(memory);
  auto bits = [](__m256i v) { return static_cast<std::uint32_t>(_mm256_movemask_ps(_mm256_castsi256_ps(v))); };
  m.hit = bits(_mm256_cmpeq_epi32(p, _mm256_set1_epi32(static_cast<int>(key))));
  m.free = bits(_mm256_cmpeq_epi32(p, _mm256_set1_epi32(-1)));
  m.old = static_cast<std::uint32_t>(
      _mm256_movemask_ps(_mm256_cmp_ps(_mm256_sub_ps(_mm256_set1_ps(now), tf), _mm256_set1_ps(mem), _CMP_GT_OQ)));
  m.recent = static_cast<std::uint32_t>(_mm256_movemask_pd(_mm256_cmp_pd(_mm256_sub_pd(rd, t0), md, _CMP_NGT_UQ))) |
             static_cast<std::uint32_t>(_mm256_movemask_pd(_mm256_cmp_pd(_mm256_sub_pd(rd, t1), md, _CMP_NGT_UQ))) << 4;
#elif defined(__SSE2__)
  // The same compares four (ids, floats) or two (doubles) lanes at a time.
  const auto now = static_cast<float>(rel), mem = static_cast<float>(memory);
  __m128i p0, p1;
  std::memcpy(&p0, l.partner, sizeof p0);
  std::memcpy(&p1, l.partner + 4, sizeof p1);
  const __m128 t0 = _mm_load_ps(l.t), t1 = _mm_load_ps(l.t + 4);
  auto bits = [](__m128i v) { return static_cast<std::uint32_t>(_mm_movemask_ps(_mm_castsi128_ps(v))); };
  const __m128i k = _mm_set1_epi32(static_cast<int>(key)), e = _mm_set1_epi32(-1);
  m.hit = bits(_mm_cmpeq_epi32(p0, k)) | bits(_mm_cmpeq_epi32(p1, k)) << 4;
  m.free = bits(_mm_cmpeq_epi32(p0, e)) | bits(_mm_cmpeq_epi32(p1, e)) << 4;
  const __m128 n = _mm_set1_ps(now), mf = _mm_set1_ps(mem);
  m.old = static_cast<std::uint32_t>(_mm_movemask_ps(_mm_cmpgt_ps(_mm_sub_ps(n, t0), mf))) |
          static_cast<std::uint32_t>(_mm_movemask_ps(_mm_cmpgt_ps(_mm_sub_ps(n, t1), mf))) << 4;
  const __m128d rd = _mm_set1_pd(rel), md = _mm_set1_pd(memory);
  auto recent = [&](__m128d t) { return static_cast<std::uint32_t>(_mm_movemask_pd(_mm_cmpngt_pd(_mm_sub_pd(rd, t), md))); };
  m.recent = recent(_mm_cvtps_pd(t0)) | recent(_mm_cvtps_pd(_mm_movehl_ps(t0, t0))) << 2 |
             recent(_mm_cvtps_pd(t1)) << 4 | recent(_mm_cvtps_pd(_mm_movehl_ps(t1, t1))) << 6;
#else
  m = line_masks_reference(l, key, rel, memory);
#endif
  return m;
}

CnObserver::LineMasks CnObserver::line_masks_reference(const Slots& l, std::uint32_t key, double rel,
                                                       double memory) noexcept {
  const auto now = static_cast<float>(rel), mem = static_cast<float>(memory);
  LineMasks m;
  for (std::uint32_t s = 0; s < kSlots; ++s) {
    m.hit |= static_cast<std::uint32_t>(l.partner[s] == key) << s;
    m.free |= static_cast<std::uint32_t>(l.partner[s] == kEmpty) << s;
    m.old |= static_cast<std::uint32_t>(now - l.t[s] > mem) << s;
    m.recent |= static_cast<std::uint32_t>(!(rel - static_cast<double>(l.t[s]) > memory)) << s;
  }
  return m;
}

std::uint32_t CnObserver::sweep_line(Slots& l, double shift, double memory) noexcept {
  // A slot whose pair is older than the memory time is freed, the others re-based by `shift`. A
  // free slot (time -inf) counts as forgotten and stays free. Branch free (whether a slot is free
  // or forgotten is a coin toss); SSE2 / AVX2: a line in a few instructions, the same operations.
#if defined(__AVX2__)
  __m256i p;
  std::memcpy(&p, l.partner, sizeof p);
  const __m256 tf = _mm256_load_ps(l.t);
  const __m256d sh = _mm256_set1_pd(shift), md = _mm256_set1_pd(memory);
  const __m256d t0 = _mm256_cvtps_pd(_mm256_castps256_ps128(tf)), t1 = _mm256_cvtps_pd(_mm256_extractf128_ps(tf, 1));
  const auto forget = static_cast<std::uint32_t>(_mm256_movemask_pd(_mm256_cmp_pd(_mm256_sub_pd(sh, t0), md, _CMP_GT_OQ))) |
                      static_cast<std::uint32_t>(_mm256_movemask_pd(_mm256_cmp_pd(_mm256_sub_pd(sh, t1), md, _CMP_GT_OQ))) << 4;
  const __m256i empty = _mm256_set1_epi32(-1);
  const auto free = static_cast<std::uint32_t>(_mm256_movemask_ps(_mm256_castsi256_ps(_mm256_cmpeq_epi32(p, empty))));
  const auto gone = static_cast<std::uint32_t>(__builtin_popcount(forget & ~free));
  const __m256i lane = _mm256_set_epi32(128, 64, 32, 16, 8, 4, 2, 1);
  const __m256i drop = _mm256_cmpeq_epi32(_mm256_and_si256(_mm256_set1_epi32(static_cast<int>(forget)), lane), lane);
  const __m256 moved = _mm256_set_m128(_mm256_cvtpd_ps(_mm256_sub_pd(t1, sh)), _mm256_cvtpd_ps(_mm256_sub_pd(t0, sh)));
  const __m256i kept = _mm256_blendv_epi8(p, empty, drop);
  std::memcpy(l.partner, &kept, sizeof kept);
  _mm256_store_ps(l.t, _mm256_blendv_ps(moved, _mm256_set1_ps(-std::numeric_limits<float>::infinity()),
                                        _mm256_castsi256_ps(drop)));
  return gone;
#elif defined(__SSE2__)
  __m128i p0, p1;
  std::memcpy(&p0, l.partner, sizeof p0);
  std::memcpy(&p1, l.partner + 4, sizeof p1);
  const __m128 t0 = _mm_load_ps(l.t), t1 = _mm_load_ps(l.t + 4);
  const __m128d sh = _mm_set1_pd(shift), md = _mm_set1_pd(memory);
  const __m128d d[4] = {_mm_cvtps_pd(t0), _mm_cvtps_pd(_mm_movehl_ps(t0, t0)), _mm_cvtps_pd(t1),
                        _mm_cvtps_pd(_mm_movehl_ps(t1, t1))};
  std::uint32_t forget = 0;
  for (int q = 0; q < 4; ++q)
    forget |= static_cast<std::uint32_t>(_mm_movemask_pd(_mm_cmpgt_pd(_mm_sub_pd(sh, d[q]), md))) << (2 * q);
  const __m128i e = _mm_set1_epi32(-1);
  const auto free = static_cast<std::uint32_t>(_mm_movemask_ps(_mm_castsi128_ps(_mm_cmpeq_epi32(p0, e)))) |
                    static_cast<std::uint32_t>(_mm_movemask_ps(_mm_castsi128_ps(_mm_cmpeq_epi32(p1, e)))) << 4;
  const auto gone = static_cast<std::uint32_t>(__builtin_popcount(forget & ~free));
  const __m128i lane = _mm_set_epi32(8, 4, 2, 1);
  const __m128i drop0 = _mm_cmpeq_epi32(_mm_and_si128(_mm_set1_epi32(static_cast<int>(forget & 15u)), lane), lane);
  const __m128i drop1 = _mm_cmpeq_epi32(_mm_and_si128(_mm_set1_epi32(static_cast<int>(forget >> 4)), lane), lane);
  const __m128 moved0 = _mm_movelh_ps(_mm_cvtpd_ps(_mm_sub_pd(d[0], sh)), _mm_cvtpd_ps(_mm_sub_pd(d[1], sh)));
  const __m128 moved1 = _mm_movelh_ps(_mm_cvtpd_ps(_mm_sub_pd(d[2], sh)), _mm_cvtpd_ps(_mm_sub_pd(d[3], sh)));
  const __m128 inf = _mm_set1_ps(-std::numeric_limits<float>::infinity());
  auto pick = [](__m128i m, __m128i a, __m128i b) { return _mm_or_si128(_mm_and_si128(m, a), _mm_andnot_si128(m, b)); };
  auto pickf = [](__m128i m, __m128 a, __m128 b) {
    const __m128 mf = _mm_castsi128_ps(m);
    return _mm_or_ps(_mm_and_ps(mf, a), _mm_andnot_ps(mf, b));
  };
  const __m128i k0 = pick(drop0, e, p0), k1 = pick(drop1, e, p1);
  std::memcpy(l.partner, &k0, sizeof k0);
  std::memcpy(l.partner + 4, &k1, sizeof k1);
  _mm_store_ps(l.t, pickf(drop0, inf, moved0));
  _mm_store_ps(l.t + 4, pickf(drop1, inf, moved1));
  return gone;
#else
  return sweep_line_reference(l, shift, memory);
#endif
}

std::uint32_t CnObserver::sweep_line_reference(Slots& l, double shift, double memory) noexcept {
  std::uint32_t gone = 0;
  for (std::uint32_t s = 0; s < kSlots; ++s) {
    const double ts = l.t[s];
    const bool forget = shift - ts > memory;
    gone += static_cast<std::uint32_t>(forget && l.partner[s] != kEmpty);
    l.partner[s] = forget ? kEmpty : l.partner[s];
    l.t[s] = forget ? -std::numeric_limits<float>::infinity() : static_cast<float>(ts - shift);
  }
  return gone;
}

void CnObserver::sweep(double t) {
  const double shift = t - base_;
  for (std::size_t i = 0; i < slots_.size(); ++i) {
    entries_ -= sweep_line(slots_[i], shift, memory_);
    if (!overflows(i)) continue;
    auto& v = overflow_[i];
    const std::size_t before = v.size();
    std::erase_if(v, [&](const Recent& e) { return t - e.t > memory_; });
    entries_ -= before - v.size();
    if (v.empty()) has_overflow_[i / 64] &= ~(std::uint64_t{1} << (i % 64));
  }
  base_ = t;
  next_sweep_ = t + 0.25 * memory_;
}

void CnObserver::add(double c, bool eligible, bool interval, double* row) const {
  // Branch free: whether a collision is eligible or in P_interval is a coin toss; the overflow
  // bins (one past each histogram) take the speeds beyond the last edge.
  const double c2 = c * c;
  const std::size_t nb = p_.bins;
  const double q = c * inv_width_;
  const std::size_t k = q < static_cast<double>(nb) ? static_cast<std::size_t>(q) : nb;
  const double el = eligible ? 1.0 : 0.0, in = eligible && interval ? 1.0 : 0.0;
  row[kAll] += 1.0;
  row[kCn2All] += c2;
  row[k == nb ? std::size_t{kOverAll} : kBins + k] += 1.0;
  row[kEligible] += el;
  row[kInterval] += in;
  row[kCn2Interval] += in * c2;
  row[k == nb ? std::size_t{kOverInterval} : kBins + nb + k] += in;
}

void CnObserver::on_collision(const Collision& c) {
  const double t = c.t;
  if (t >= next_sweep_) sweep(t);
  const std::uint32_t lo = owner(c.i, c.j), hi = lo == c.i ? c.j : c.i;  // owner, the other
  // A pair lives in the line of its owner or, when that is full, of the other particle (two
  // choices: a pair overflows only if both lines are full); an entry in line X with partner Y is
  // the pair {X, Y} wherever it sits, and a pair is held in one place only.
  Slots& r = slots_[lo];
  Slots& q = slots_[hi];
  const double rel = t - base_;
  const auto now = static_cast<float>(rel);
  // The pair's slot, the forgotten (or free) slots, the free ones and the recent ones of both
  // lines as bit masks (owner's in the low byte): compares over whole lines, no search loop
  // (where the pair sits is a coin toss for a branch predictor), and no load that waits for the
  // slot's index.
  const LineMasks mr = line_masks(r, hi, rel, memory_), mq = line_masks(q, lo, rel, memory_);
  const std::uint32_t hit = mr.hit | mq.hit << kSlots, old = mr.old | mq.old << kSlots;
  bool interval = true;  // the pair did not collide within the memory time (or never)
  bool found = false;
  // overflows() first: rarely true, so predicted; hit == 0 is a coin toss (new or forgotten pairs).
  if (overflows(lo) && hit == 0) {  // rare: only owners whose lines were both full
    for (auto& e : overflow_[lo])
      if (e.partner == hi) {
        interval = t - e.t > memory_;
        e.t = t;
        found = true;
        break;
      }
  }
  if (!found) {
    if ((hit | old) != 0) [[likely]] {
      // The pair's slot, or else the first forgotten or free one, the owner's line first.
      const auto s = static_cast<std::uint32_t>(__builtin_ctz(hit != 0 ? hit : old));
      Slots& line = s < kSlots ? r : q;
      const std::uint32_t k = s % kSlots;
      // A pair sits in one slot only: hit has at most one bit.
      interval = (hit & (mr.recent | mq.recent << kSlots)) == 0;
      entries_ += ((mr.free | mq.free << kSlots) >> s) & 1u;
      line.partner[k] = s < kSlots ? hi : lo;
      line.t[k] = now;
    } else {
      overflow_[lo].push_back({hi, t});
      has_overflow_[lo / 64] |= std::uint64_t{1} << (lo % 64);
      ++entries_;
    }
    peak_entries_ = std::max(peak_entries_, entries_);
  }
  const bool eligible = t >= t_warm_;
  const double speed = std::abs(c.cn);
  if (width_ == 0.0) {
    pending_.push_back({speed, eligible, interval, sums_.blocks()});
    if (pending_.size() >= p_.calibration_collisions) calibrate();
  } else {
    add(speed, eligible, interval, &sums_[0]);  // the current row (contiguous)
  }
  count_collision(t);
}

void CnObserver::calibrate() {
  double s = 0.0;
  for (const auto& q : pending_) s += q.c * q.c;
  t_cal_ = pending_.empty() ? 0.0 : s / (4.0 * static_cast<double>(pending_.size()));
  width_ = t_cal_ > 0.0 ? p_.width_over_sqrt_t * std::sqrt(t_cal_) : 1.0;
  inv_width_ = 1.0 / width_;
  // Bin the buffered collisions into the blocks they belong to.
  std::vector<double> raw = sums_.raw();
  std::vector<double> cur = sums_.raw_current();
  const std::size_t wdt = sums_.width();
  for (const auto& q : pending_) {
    double* row = q.block < sums_.blocks() ? &raw[q.block * wdt] : cur.data();
    add(q.c, q.eligible, q.interval, row);
  }
  sums_.restore(std::move(raw), std::move(cur));
  pending_.clear();
  pending_.shrink_to_fit();
}

void CnObserver::finish(double t_end) {
  if (width_ == 0.0) calibrate();
  obs::BlockedObserver::finish(t_end);
}

CnObserver::Histogram CnObserver::histogram(bool interval) const {
  Histogram h;
  const std::size_t nb = p_.bins;
  const std::size_t off = kBins + (interval ? nb : 0);
  const std::size_t tot = interval ? kInterval : kAll;
  const std::vector<double> totals = sums_.totals();
  h.collisions = totals[tot];
  h.overflow = totals[interval ? kOverInterval : kOverAll];
  for (std::size_t k = 0; k <= nb; ++k) h.edges.push_back(static_cast<double>(k) * width_);
  for (std::size_t k = 0; k < nb; ++k) {
    const Estimate e = obs::ratio(sums_, off + k, tot, 1.0 / width_);
    h.density.push_back(e.value);
    h.error.push_back(e.error);
    h.counts.push_back(totals[off + k]);
  }
  return h;
}

std::vector<NamedEstimate> CnObserver::results() const {
  std::vector<NamedEstimate> r;
  r.push_back({"cn_interval_temperature", obs::ratio(sums_, kCn2Interval, kInterval, 0.25), "m sigma^2 gammadot^2",
               "<c_n^2>/4 over the collisions of P_interval (pair did not collide during the preceding 1/gammadot)"});
  r.push_back({"cn_interval_fraction", obs::ratio(sums_, kInterval, kEligible), "1",
               "fraction of collisions (after the first time unit) that enter P_interval"});
  return r;
}

std::vector<NamedEstimate> CnObserver::accuracy_estimates(const ScalarsObserver& /*scalars*/) const {
  auto r = results();
  r.resize(1);  // cn_interval_temperature
  if (width_ == 0.0) r[0].estimate = Estimate{std::nan(""), std::nan("")};  // collisions still buffered
  return r;
}

void CnObserver::write(io::H5Writer& w, const ScalarsObserver& /*scalars*/) const {
  const std::string g = "/observables/cn";
  w.create_group(g);
  w.set_attr(g, "description",
             std::string("densities of |c_n| (pre-collisional normal relative speed) over all collisions (all) and over "
                         "collisions of pairs that did not collide during the preceding memory_time (interval)"));
  w.set_attr(g, "unit", std::string("|c_n| in sigma gammadot; density in 1/(sigma gammadot)"));
  w.set_attr(g, "bins", static_cast<std::int64_t>(p_.bins));
  w.set_attr(g, "bin_width", width_);
  w.set_attr(g, "c_max", width_ * static_cast<double>(p_.bins));
  w.set_attr(g, "width_over_sqrt_t", p_.width_over_sqrt_t);
  w.set_attr(g, "calibration_collisions", static_cast<std::int64_t>(p_.calibration_collisions));
  w.set_attr(g, "calibration_temperature", t_cal_);
  w.set_attr(g, "calibration", std::string(p_.calibration_temperature > 0.0
                                               ? "given (the run's reference temperature unless set by cn.temperature)"
                                               : "measured: <c_n^2>/4 of the first calibration_collisions collisions"));
  w.set_attr(g, "memory_time", memory_);
  w.set_attr(g, "warmup_time", memory_);
  w.set_attr(g, "memory_peak_entries", static_cast<std::int64_t>(peak_entries_));
  w.set_attr(g, "collisional_temperature", obs::ratio(sums_, kCn2All, kAll, 0.25).value);
  w.set_attr(g, "interval_temperature", obs::ratio(sums_, kCn2Interval, kInterval, 0.25).value);
  const auto all = histogram(false);
  w.write(g + "/edges", all.edges, {all.edges.size()});
  for (bool interval : {false, true}) {
    const auto h = interval ? histogram(true) : all;
    const std::string s = g + (interval ? "/interval" : "/all");
    w.write(s + "/density", h.density, {h.density.size()});
    w.write(s + "/density_error", h.error, {h.error.size()});
    w.write(s + "/counts", h.counts, {h.counts.size()});
    w.set_attr(s, "collisions", h.collisions);
    w.set_attr(s, "overflow", h.overflow);
  }
  for (const auto& r : results()) obs::write_result(w, r);
}

// Field by field (not the structs: their padding bytes would make equal states differ).
void CnObserver::save_extra(ckpt::Writer& w, const std::string& prefix) const {
  w.value(prefix + "width", width_);
  w.value(prefix + "t_cal", t_cal_);
  w.value(prefix + "entries", static_cast<std::uint64_t>(entries_));
  w.value(prefix + "peak_entries", static_cast<std::uint64_t>(peak_entries_));
  std::vector<double> pc;
  std::vector<std::uint8_t> pflags;
  std::vector<std::uint64_t> pblock;
  for (const auto& q : pending_) {
    pc.push_back(q.c);
    pflags.push_back(static_cast<std::uint8_t>((q.eligible ? 1 : 0) | (q.interval ? 2 : 0)));
    pblock.push_back(q.block);
  }
  w.put(prefix + "pending_c", pc);
  w.put(prefix + "pending_flags", pflags);
  w.put(prefix + "pending_block", pblock);
  // The pair memory exactly: the inline lines as they are (free slots included, so that slot
  // reuse continues as it would have), the overflow flattened per particle.
  std::vector<std::uint32_t> partner, count(slots_.size()), over_partner;
  std::vector<float> tin;
  std::vector<double> over_t;
  partner.reserve(slots_.size() * kSlots);
  tin.reserve(slots_.size() * kSlots);
  for (std::size_t i = 0; i < slots_.size(); ++i) {
    partner.insert(partner.end(), std::begin(slots_[i].partner), std::end(slots_[i].partner));
    tin.insert(tin.end(), std::begin(slots_[i].t), std::end(slots_[i].t));
    count[i] = static_cast<std::uint32_t>(overflow_[i].size());
    for (const auto& e : overflow_[i]) {
      over_partner.push_back(e.partner);
      over_t.push_back(e.t);
    }
  }
  w.value(prefix + "base", base_);
  w.value(prefix + "next_sweep", next_sweep_);
  w.put(prefix + "slot_partner", partner);
  w.put(prefix + "slot_time", tin);
  w.put(prefix + "overflow_count", count);
  w.put(prefix + "overflow_partner", over_partner);
  w.put(prefix + "overflow_time", over_t);
}

void CnObserver::load_extra(const ckpt::Reader& r, const std::string& prefix) {
  width_ = r.value<double>(prefix + "width");
  inv_width_ = width_ > 0.0 ? 1.0 / width_ : 0.0;
  t_cal_ = r.value<double>(prefix + "t_cal");
  entries_ = r.value<std::uint64_t>(prefix + "entries");
  peak_entries_ = r.value<std::uint64_t>(prefix + "peak_entries");
  const auto pc = r.get<double>(prefix + "pending_c");
  const auto pflags = r.get<std::uint8_t>(prefix + "pending_flags");
  const auto pblock = r.get<std::uint64_t>(prefix + "pending_block");
  base_ = r.value<double>(prefix + "base");
  next_sweep_ = r.value<double>(prefix + "next_sweep");
  const auto partner = r.get<std::uint32_t>(prefix + "slot_partner");
  const auto tin = r.get<float>(prefix + "slot_time");
  const auto count = r.get<std::uint32_t>(prefix + "overflow_count");
  const auto over_partner = r.get<std::uint32_t>(prefix + "overflow_partner");
  const auto over_t = r.get<double>(prefix + "overflow_time");
  std::size_t total = 0;
  for (const auto c : count) total += c;
  // A partner beyond the particles cannot come from a run of this system (corrupt or foreign state).
  const auto n = static_cast<std::uint32_t>(slots_.size());
  const bool ids_ok = std::all_of(partner.begin(), partner.end(), [n](std::uint32_t p) { return p == kEmpty || p < n; }) &&
                      std::all_of(over_partner.begin(), over_partner.end(), [n](std::uint32_t p) { return p < n; });
  if (partner.size() != slots_.size() * kSlots || tin.size() != partner.size() || count.size() != slots_.size() ||
      pflags.size() != pc.size() || pblock.size() != pc.size() || total != over_partner.size() ||
      total != over_t.size() || !ids_ok)
    throw IoError(r.source() + ": checkpoint state of the cn observer does not fit this run");
  pending_.clear();
  for (std::size_t k = 0; k < pc.size(); ++k)
    pending_.push_back({pc[k], (pflags[k] & 1) != 0, (pflags[k] & 2) != 0, static_cast<std::size_t>(pblock[k])});
  std::size_t at = 0;
  for (std::size_t i = 0; i < slots_.size(); ++i) {
    std::copy_n(partner.begin() + static_cast<std::ptrdiff_t>(i * kSlots), kSlots, slots_[i].partner);
    std::copy_n(tin.begin() + static_cast<std::ptrdiff_t>(i * kSlots), kSlots, slots_[i].t);
    overflow_[i].clear();
    for (std::uint32_t k = 0; k < count[i]; ++k, ++at) overflow_[i].push_back({over_partner[at], over_t[at]});
    const std::uint64_t bit = std::uint64_t{1} << (i % 64);
    has_overflow_[i / 64] = count[i] != 0 ? (has_overflow_[i / 64] | bit) : (has_overflow_[i / 64] & ~bit);
  }
}

}  // namespace edmd
