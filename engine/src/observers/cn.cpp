#include "edmd/observers/cn.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "edmd/checkpoint.hpp"
#include "edmd/error.hpp"
#include "edmd/h5md_writer.hpp"

namespace edmd {

CnObserver::CnObserver(const ObserverContext& ctx, const CnParams& p)
    : obs::BlockedObserver(ctx, kBins + 2 * p.bins), p_(p),
      memory_(p.memory_time > 0.0 ? p.memory_time : obs::time_unit(ctx.box)), t_warm_(ctx.t_start + memory_),
      slot_partner_(ctx.n * kSlots, 0), slot_time_(ctx.n * kSlots, 0.0), used_(ctx.n, 0), overflow_(ctx.n),
      next_sweep_(ctx.t_start + memory_) {
  if (p_.bins == 0 || !(p_.width_over_sqrt_t > 0.0)) throw InputError("cn: bins and bin width must be positive");
  pending_.reserve(std::max<std::size_t>(1, p_.calibration_collisions));
}

void CnObserver::sweep(double t) {
  for (std::size_t i = 0; i < used_.size(); ++i) {
    std::uint32_t* pp = &slot_partner_[i * kSlots];
    double* tt = &slot_time_[i * kSlots];
    std::uint32_t w = 0;
    for (std::uint32_t s = 0; s < used_[i]; ++s)
      if (t - tt[s] <= memory_) {
        pp[w] = pp[s];
        tt[w] = tt[s];
        ++w;
      }
    entries_ -= used_[i] - w;
    used_[i] = static_cast<std::uint8_t>(w);
    auto& v = overflow_[i];
    const std::size_t before = v.size();
    std::erase_if(v, [&](const Recent& r) { return t - r.t > memory_; });
    entries_ -= before - v.size();
  }
  next_sweep_ = t + memory_;
}

void CnObserver::add(double c, bool eligible, bool interval, double* row) const {
  const double c2 = c * c;
  const auto k = static_cast<std::size_t>(c / width_);
  row[kAll] += 1.0;
  row[kCn2All] += c2;
  if (k < p_.bins)
    row[kBins + k] += 1.0;
  else
    row[kOverAll] += 1.0;
  if (!eligible) return;
  row[kEligible] += 1.0;
  if (!interval) return;
  row[kInterval] += 1.0;
  row[kCn2Interval] += c2;
  if (k < p_.bins)
    row[kBins + p_.bins + k] += 1.0;
  else
    row[kOverInterval] += 1.0;
}

void CnObserver::on_collision(const Collision& c) {
  const double t = c.t;
  if (t >= next_sweep_) sweep(t);
  const std::uint32_t lo = std::min(c.i, c.j), hi = std::max(c.i, c.j);
  std::uint32_t* pp = &slot_partner_[static_cast<std::size_t>(lo) * kSlots];
  double* tt = &slot_time_[static_cast<std::size_t>(lo) * kSlots];
  const std::uint32_t n = used_[lo];
  double last = -std::numeric_limits<double>::infinity();
  std::uint32_t hit = kSlots, stale = kSlots;
  for (std::uint32_t s = 0; s < n; ++s) {
    if (pp[s] == hi) {
      hit = s;
      break;
    }
    if (stale == kSlots && t - tt[s] > memory_) stale = s;
  }
  if (hit < kSlots) {
    last = tt[hit];
    tt[hit] = t;
  } else {
    bool found = false;
    for (auto& r : overflow_[lo])
      if (r.partner == hi) {
        last = r.t;
        r.t = t;
        found = true;
        break;
      }
    if (!found) {
      if (stale < kSlots) {  // a forgotten pair's slot
        pp[stale] = hi;
        tt[stale] = t;
      } else {
        if (n < kSlots) {
          pp[n] = hi;
          tt[n] = t;
          used_[lo] = static_cast<std::uint8_t>(n + 1);
        } else {
          overflow_[lo].push_back({hi, t});
        }
        peak_entries_ = std::max(peak_entries_, ++entries_);
      }
    }
  }
  const bool eligible = t >= t_warm_;
  const bool interval = t - last > memory_;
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
  // The pair memory, flattened: per particle its inline slots then its overflow, in order.
  std::vector<std::uint32_t> count(used_.size()), inline_count(used_.size()), partner;
  std::vector<double> t;
  partner.reserve(entries_);
  t.reserve(entries_);
  for (std::size_t i = 0; i < used_.size(); ++i) {
    inline_count[i] = used_[i];
    count[i] = static_cast<std::uint32_t>(used_[i] + overflow_[i].size());
    for (std::uint32_t s = 0; s < used_[i]; ++s) {
      partner.push_back(slot_partner_[i * kSlots + s]);
      t.push_back(slot_time_[i * kSlots + s]);
    }
    for (const auto& e : overflow_[i]) {
      partner.push_back(e.partner);
      t.push_back(e.t);
    }
  }
  w.put(prefix + "recent_inline", inline_count);
  w.value(prefix + "next_sweep", next_sweep_);
  w.put(prefix + "recent_count", count);
  w.put(prefix + "recent_partner", partner);
  w.put(prefix + "recent_time", t);
}

void CnObserver::load_extra(const ckpt::Reader& r, const std::string& prefix) {
  width_ = r.value<double>(prefix + "width");
  t_cal_ = r.value<double>(prefix + "t_cal");
  entries_ = r.value<std::uint64_t>(prefix + "entries");
  peak_entries_ = r.value<std::uint64_t>(prefix + "peak_entries");
  const auto pc = r.get<double>(prefix + "pending_c");
  const auto pflags = r.get<std::uint8_t>(prefix + "pending_flags");
  const auto pblock = r.get<std::uint64_t>(prefix + "pending_block");
  const auto count = r.get<std::uint32_t>(prefix + "recent_count");
  const auto inline_count = r.get<std::uint32_t>(prefix + "recent_inline");
  const auto partner = r.get<std::uint32_t>(prefix + "recent_partner");
  const auto t = r.get<double>(prefix + "recent_time");
  next_sweep_ = r.value<double>(prefix + "next_sweep");
  std::size_t total = 0;
  bool ok = count.size() == used_.size() && inline_count.size() == used_.size();
  for (std::size_t i = 0; ok && i < count.size(); ++i) {
    total += count[i];
    ok = inline_count[i] <= kSlots && inline_count[i] <= count[i];
  }
  if (!ok || pflags.size() != pc.size() || pblock.size() != pc.size() || total != partner.size() || total != t.size())
    throw IoError(r.source() + ": checkpoint state of the cn observer does not fit this run");
  pending_.clear();
  for (std::size_t k = 0; k < pc.size(); ++k)
    pending_.push_back({pc[k], (pflags[k] & 1) != 0, (pflags[k] & 2) != 0, static_cast<std::size_t>(pblock[k])});
  std::size_t at = 0;
  for (std::size_t i = 0; i < used_.size(); ++i) {
    used_[i] = static_cast<std::uint8_t>(inline_count[i]);
    for (std::uint32_t s = 0; s < inline_count[i]; ++s, ++at) {
      slot_partner_[i * kSlots + s] = partner[at];
      slot_time_[i * kSlots + s] = t[at];
    }
    overflow_[i].clear();
    for (std::uint32_t k = inline_count[i]; k < count[i]; ++k, ++at) overflow_[i].push_back({partner[at], t[at]});
  }
}

}  // namespace edmd
