#include "edmd/simulation.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <numbers>

#include "edmd/checkpoint.hpp"
#include "edmd/error.hpp"
#include "edmd/memory_hint.hpp"
#include "edmd/pair_kernel.hpp"
#include "edmd/spatial_order.hpp"

namespace edmd {
namespace {
// The list range exceeds sigma + 2 skin by this much: it absorbs the round-off of centres (held
// in float in y and z: an image shift moves a centre by up to 2e-6 against its particle) and of
// shell-exit times, so that a pair outside each other's lists never touches.
constexpr double kRangeMargin = 1e-5;
// Grid queries reach this much further still (binning and query arithmetic differ by round-off).
constexpr double kQueryMargin = 2e-5;
// Auto lookahead from this many particles (EngineTuning::lookahead).
constexpr std::size_t kLookaheadMin = 16384;
// Two events deep from this many (~50 MB of state, beyond a 32 MB L3: the misses are DRAM
// accesses there). Measured (benchmarks/LOG.md): -6% per collision at N = 1e6, +4% at 97 556,
// +10..+18% below 11 000, where the runner-up search costs more than the misses it hides.
constexpr std::size_t kLookahead2Min = 262144;
// Auto spatial re-ordering from this many particles (beyond the L3 cache as well: below, every
// record is a cache hit in any order), every this many collisions per particle: a re-ordering
// costs about as much as 0.45 collisions per particle at 1e6; the shear flow scatters the order
// faster than diffusion does. Measured (benchmarks/LOG.md, session 21): 1e6 elastic from a
// lattice -3% (-20% from a random order), 305 577 sheared from a compression -19..-28%, flat
// between 12 and 50 collisions per particle there.
constexpr std::size_t kSortMin = 262144;
constexpr double kSortEvery = 50.0;
constexpr double kSortEverySheared = 25.0;
// Under shear, range-wide grid cells along y from this many particles (see configure_lists).
constexpr std::size_t kWideRowsMin = 262144;
// Room left between the box half-edge and the reach of a list, so that the minimum image of a
// listed pair is unique for the whole life of the list.
constexpr double kImageRoom = 0.1;

// v[k] = (old v)[from[k]], in v's own storage (huge pages at large N).
template <class V>
void gather(V& v, const std::vector<std::uint32_t>& from) {
  const std::vector<typename V::value_type> old(v.begin(), v.end());
  for (std::size_t k = 0; k < from.size(); ++k) v[k] = old[from[k]];
}

std::vector<std::uint32_t> inverse(const std::vector<std::uint32_t>& perm) {
  std::vector<std::uint32_t> inv(perm.size());
  for (std::size_t k = 0; k < perm.size(); ++k) inv[perm[k]] = static_cast<std::uint32_t>(k);
  return inv;
}

void check_params(const DynamicsParams& params) {
  if (!(params.restitution > 0.0 && params.restitution <= 1.0))
    throw InputError(fmt::format("restitution e = {} must lie in (0, 1]", params.restitution));
  if (!(params.diameter >= 0.0 && params.diameter <= 1.0 + 1e-9))
    throw InputError(fmt::format("diameter {} must lie in [0, 1] (the neighbour lists assume sigma <= 1)",
                                 params.diameter));
}
}  // namespace

Simulation::Simulation(const Box& box, std::vector<Particle> particles, const DynamicsParams& params,
                       double t0, double delta0, const EngineTuning& tuning)
    : box_(box), params_(params), tuning_(tuning), p_(std::move(particles)), t_origin_(t0),
      le_(box, box.shear_rate != 0.0 ? delta0 : 0.0) {
  if (p_.size() >= UINT32_MAX - 1) throw InputError("too many particles for 32-bit indices");
  check_params(params);
  // The records are positions and velocities at t0, whatever local times they carry: the
  // particles() of another Simulation hold times on that one's internal clock (not re-based
  // without samples), which this clock, starting at 0, would read as a shift of every particle by
  // -v t back along its path (an overlapping, hot state; the observer benchmark started from one).
  for (auto& a : p_) a.t = 0.0;
  for (int d = 0; d < 3; ++d) inv_l_[d] = 1.0 / box_.L[d];
  {
    std::vector<Particle> q;  // the particles into storage with huge pages (large N)
    q.reserve(p_.size());
    advise_huge_pages(q);
    q.assign(p_.begin(), p_.end());
    p_.swap(q);
  }
  calendar_.resize(static_cast<std::uint32_t>(p_.size() + 1));
  assign_huge(pred_, p_.size(), Prediction{});
  assign_huge(centre_, p_.size(), Centre{});
  tag_.assign(p_.size(), 0);
  if (params_.tc_time > 0.0) last_collision_.assign(p_.size(), -kNever);
  configure_lists();
  order_records();
  reinitialise();
  schedule_sort();
}

void Simulation::set_params(const DynamicsParams& params) {
  check_params(params);
  synchronise();
  params_ = params;
  if (params_.tc_time > 0.0 && last_collision_.empty()) last_collision_.assign(p_.size(), -kNever);
  reinitialise();
}

void Simulation::set_tuning(const EngineTuning& t) {
  synchronise();
  tuning_ = t;
  configure_lists();
  order_records();
  reinitialise();
  schedule_sort();
}

void Simulation::order_records() {
  if (sort_every_ > 0.0) {
    permute(z_order(box_, p_));
    ++sorts_;
  } else if (!id_.empty()) {
    permute(inverse(id_));
  }
}

void Simulation::permute(const std::vector<std::uint32_t>& from) {
  gather(p_, from);
  if (!last_collision_.empty()) gather(last_collision_, from);
  permute_ids(from);
}

void Simulation::permute_ids(const std::vector<std::uint32_t>& from) {
  const auto n = static_cast<std::uint32_t>(p_.size());
  std::vector<std::uint32_t> id(n);
  bool identity = true;
  for (std::uint32_t k = 0; k < n; ++k) {
    id[k] = id_.empty() ? from[k] : id_[from[k]];
    identity = identity && id[k] == k;
  }
  if (identity)
    std::vector<std::uint32_t>().swap(id_);  // its memory too
  else
    id_.swap(id);
  ids_ = id_.empty() ? nullptr : id_.data();
}

void Simulation::relabel(const std::vector<std::uint32_t>& from) {
  const std::vector<std::uint32_t> inv = inverse(from);
  gather(pred_, from);
  for (Prediction& q : pred_) q.partner = inv[q.partner];
  gather(centre_, from);
  gather(tag_, from);
  nl_.relabel(from, inv);
  grid_.relabel(inv);
  calendar_.permute_slots(from);
  permute(from);  // the records, collision times and caller indices
}

void Simulation::sort_particles() {
  // A relabelling of the state as it stands (nothing advanced, nothing rebuilt): the events
  // and every number they produce are those of the run without it, up to the order in which
  // the calendar resolves events at exactly the same time.
  relabel(z_order(box_, p_));
  ++sorts_;
  schedule_sort();
}

void Simulation::schedule_sort() noexcept {
  const double collisions = std::ceil(0.5 * sort_every_ * static_cast<double>(p_.size()));
  next_sort_ = sort_every_ > 0.0 ? counts_.collisions + static_cast<std::uint64_t>(collisions) : UINT64_MAX;
}

const std::vector<Particle>& Simulation::particles() const {
  if (id_.empty()) return p_;
  view_.resize(p_.size());
  for (std::uint32_t k = 0; k < p_.size(); ++k) view_[id_[k]] = p_[k];
  return view_;
}

std::vector<Particle>& Simulation::mutable_particles() {
  if (!id_.empty()) {
    synchronise();
    permute(inverse(id_));
    reinitialise();
  }
  return p_;
}

void Simulation::configure_lists() {
  const double rate = std::abs(box_.shear_rate);
  const double lmin = std::min({box_.L[0], box_.L[1], box_.L[2]});
  const double nu = static_cast<double>(p_.size()) * (std::numbers::pi / 6.0) / box_.volume();
  auto ramp = [nu](double lo_nu, double lo_val, double hi_nu, double hi_val) {
    const double f = std::clamp((nu - lo_nu) / (hi_nu - lo_nu), 0.0, 1.0);
    return lo_val + f * (hi_val - lo_val);
  };
  // The box must hold a list's reach plus both shells with room: L/2 > 1 + 4 skin + room.
  const double skin_max = (0.5 * lmin - 1.0 - 2.0 * kImageRoom) / 4.0;
  if (!(skin_max > 0.0))
    throw InputError(fmt::format("box too small for the neighbour lists: every edge must exceed {} sigma",
                                 2.0 * (1.0 + 2.0 * kImageRoom)));
  const double skin = tuning_.skin > 0.0 ? tuning_.skin : ramp(0.40, 0.3, 0.58, 0.2);
  skin_ = std::clamp(skin, std::min(0.01, skin_max), skin_max);
  range_ = 1.0 + 2.0 * skin_ + kRangeMargin;
  range2_ = range_ * range_;
  if (rate > 0.0) {
    // A listed pair drifts apart along x by at most gammadot range t: its image stays unique
    // while Lx/2 > range (1 + gammadot t) + 2 skin + room.
    const double life_max = ((0.5 * box_.L[0] - 2.0 * skin_ - kImageRoom) / range_ - 1.0) / rate;
    const double life = tuning_.list_lifetime > 0.0 ? tuning_.list_lifetime : ramp(0.45, 0.7, 0.55, 0.25);
    lifetime_ = std::min(std::max(life, 1e-3) / rate, life_max);
    // Auto: four frames per list life (a list lives between 3/4 and all of the lifetime).
    const double frame = tuning_.frame_period > 0.0 ? std::max(tuning_.frame_period, 1e-3) / rate : 0.25 * lifetime_;
    frame_period_ = std::min(frame, lifetime_);
    // Lists expire at frame boundaries: they live frame_lives_ frames at most (<= lifetime).
    frame_lives_ = static_cast<std::uint32_t>(std::clamp(std::floor(lifetime_ / frame_period_ + 1e-9), 1.0, 100.0));
  } else {
    lifetime_ = kNever;
    frame_period_ = kNever;
    frame_lives_ = 0;
  }
  // Auto: the list range; under shear cubes of 1.15 diameters (measured on the paper's workload,
  // benchmarks/edmd_bench: 5-11% faster than range-wide cells at nu = 0.40, the same at 0.58;
  // 1.15 rather than 1: the same speed within 4% at 20% less grid memory). Narrow cells pay
  // along x and z, where a query's reach moves with the layer (the drift of the affine flow over
  // the list's life grows with dz); along y, the vorticity direction, nothing drifts. Beyond the
  // L3 cache the cells are range-wide along y: fewer rows per query (cache misses there) and 2-3
  // bytes per particle less grid, which keeps large sheared systems within 200 bytes per particle
  // (at the paper's N the same memory cut measured 1% slower at nu = 0.40; benchmarks/LOG.md,
  // session 22).
  const bool auto_cells = tuning_.cell_width <= 0.0;
  double cell = auto_cells ? (rate > 0.0 ? 1.15 : range_) : tuning_.cell_width;
  double ycell = auto_cells && p_.size() >= kWideRowsMin ? std::max(cell, range_) : cell;
  // Cell indices share Particle::cell with the 8-bit frame tag of the list.
  while (std::floor(box_.L[0] / cell) * std::floor(box_.L[1] / ycell) * std::floor(box_.L[2] / cell) >= kCellMask) {
    cell *= 1.1;
    ycell *= 1.1;
  }
  cell = std::max(cell, 0.25);
  ycell = std::max(ycell, 0.25);
  lookahead_ = tuning_.lookahead >= 0 ? std::min(tuning_.lookahead, 2)
                                      : (p_.size() >= kLookahead2Min ? 2 : (p_.size() >= kLookaheadMin ? 1 : 0));
  const double sort_auto = rate > 0.0 ? kSortEverySheared : kSortEvery;
  sort_every_ = tuning_.sort_every > 0.0 ? tuning_.sort_every
                                         : (tuning_.sort_every == 0.0 && p_.size() >= kSortMin ? sort_auto : 0.0);
  refresh_expiry_table();
  grid_.reset(box_, {cell, ycell, cell}, p_.size());
  grid_.set_reach(range_ + kQueryMargin);
  nl_.reset(p_.size());
}

Simulation::MemoryBreakdown Simulation::memory_breakdown() const noexcept {
  return {p_.capacity() * sizeof(Particle),
          pred_.capacity() * sizeof(Prediction),
          centre_.capacity() * sizeof(Centre) + tag_.capacity(),
          nl_.memory_bytes(),
          grid_.memory_bytes(),
          calendar_.memory_bytes(),
          last_collision_.capacity() * sizeof(double) + scratch_.capacity() * sizeof(std::uint32_t) +
              id_.capacity() * sizeof(std::uint32_t) + view_.capacity() * sizeof(Particle)};
}

std::size_t Simulation::memory_bytes() const noexcept {
  const MemoryBreakdown m = memory_breakdown();
  return m.particles + m.predictions + m.centres + m.lists + m.grid + m.calendar + m.other;
}

const CellList& Simulation::cells() const {
  if (cells_.ncells() == 0) cells_ = CellList(box_);
  cells_.clear();
  const double d = le_.at(now_);
  if (cells_.sheared()) cells_.set_window(static_cast<int>(std::floor(d / cells_.width()[0])));
  for (std::uint32_t i = 0; i < p_.size(); ++i) {
    double x = p_[i].x, y = p_[i].y, z = p_[i].z, vx = p_[i].vx;
    wrap_into_box(box_, d, x, y, z, vx);
    cells_.insert(cells_.cell_of(x, y, z), caller_index(i));
  }
  return cells_;
}

void Simulation::wrap_particle(std::uint32_t i) noexcept {
  Particle& a = p_[i];
  Centre& c = centre_[i];
  const double lz = box_.L[2], hz = 0.5 * lz;
  if (a.z >= hz || a.z < -hz) {
    int up = 0;
    while (a.z >= hz) {
      a.z -= lz;
      ++up;
    }
    while (a.z < -hz) {
      a.z += lz;
      --up;
    }
    // The centre moves to the same image: the image below of a point moving with the affine
    // flow is x - delta(s) at z - Lz for all s. Its x now is kept exactly; its float z may round
    // (by 2e-6 at most: within the list-range margin).
    const double rate = box_.shear_rate;
    const double d = rate != 0.0 ? le_.at(now_) : 0.0;
    const double cx = c.xr + rate * static_cast<double>(c.z) * now_ - up * d;
    c.z = static_cast<float>(static_cast<double>(c.z) - up * lz);
    c.xr = cx - rate * static_cast<double>(c.z) * now_;
    if (rate != 0.0) {
      a.x -= up * d;
      a.vx -= up * box_.image_velocity();
      counts_.boundary_crossings += static_cast<std::uint64_t>(std::abs(up));
      counts_.boundary_net_up += up;
    }
  }
  const double lx = box_.L[0], ly = box_.L[1];
  if (a.x >= lx || a.x < 0.0) {
    const double s = lx * std::floor(a.x * inv_l_[0]);
    a.x -= s;
    c.xr -= s;
    if (a.x >= lx) {
      a.x -= lx;
      c.xr -= lx;
    }
    if (a.x < 0.0) a.x = 0.0;
  }
  if (a.y >= ly || a.y < 0.0) {
    double s = ly * std::floor(a.y * inv_l_[1]);
    a.y -= s;
    if (a.y >= ly) {
      a.y -= ly;
      s += ly;
    }
    if (a.y < 0.0) a.y = 0.0;
    c.y = static_cast<float>(static_cast<double>(c.y) - s);
  }
}

void Simulation::synchronise() {
  for (std::uint32_t i = 0; i < p_.size(); ++i) {
    advance(p_[i]);
    wrap_particle(i);
  }
}

void Simulation::set_centre(std::uint32_t i, std::uint32_t age) noexcept {
  const Particle& a = p_[i];
  Centre& c = centre_[i];
  c.y = static_cast<float>(a.y);
  c.z = static_cast<float>(a.z);
  c.xr = a.x - box_.shear_rate * static_cast<double>(c.z) * now_;  // x now is exactly the particle's
  // The list's frame tag: lists expire at a frame boundary, frame_lives_ frames after the one
  // they start in (a list made at the instant of a boundary whose re-basing is still pending
  // belongs to the next frame).
  const std::uint32_t tag = (frame_index_ + (now_ >= t_frame_ ? 1u : 0u) - age) & 0xFFu;
  p_[i].cell = (p_[i].cell & kCellMask) | (tag << 24);
  tag_[i] = static_cast<std::uint8_t>(tag);
}

// The tag from i's own record, which every caller has in cache already; tag_ is for the
// rebuild's candidates (at N ~ 1e6 a load of tag_[i] was a cache miss in every prediction).
double Simulation::expiry(std::uint32_t i) const noexcept { return expiry_of_tag_[p_[i].cell >> 24]; }

void Simulation::refresh_expiry_table() noexcept {
  // After every change of the frame clock (frame_time_, frame_index_), before the next expiry.
  if (frame_lives_ == 0)
    expiry_of_tag_.fill(kNever);
  else
    fill_expiry_table(frame_time_, frame_period_, static_cast<int>(frame_lives_), frame_index_, expiry_of_tag_);
}

std::uint32_t Simulation::centre_cell(std::uint32_t i, double& x, double& y, double& z) const noexcept {
  const Centre& c = centre_[i];
  const double lz = box_.L[2], hz = 0.5 * lz;
  z = c.z;
  x = c.xr + box_.shear_rate * z * frame_time_;
  y = c.y;
  while (z >= hz) {
    z -= lz;
    x -= frame_shift_;
  }
  while (z < -hz) {
    z += lz;
    x += frame_shift_;
  }
  x = wrap_periodic(x, box_.L[0]);
  y = wrap_periodic(y, box_.L[1]);
  return grid_.cell_of(x, y, z);
}

std::uint32_t Simulation::collect_neighbours(std::uint32_t i) {
  // Phase 1: candidate ids from the grid (the cell chains live in a small array).
  double x, y, z;
  centre_cell(i, x, y, z);
  const bool sheared = box_.shear_rate != 0.0;
  const double u1 = sheared ? expiry(i) - frame_time_ : 0.0;
  const CentreGrid::Query q{x, y, z, range_ + kQueryMargin, frame_shift_, box_.shear_rate, now_ - frame_time_, u1};
  std::size_t nc = grid_.query(q, scratch_);
  std::uint32_t* buf = scratch_.data();
  const Centre* cpre = centre_.data();
  // Large N: the candidates' centres are cache misses, started all at once. Below ~32k particles
  // the centres (16 bytes each) stay in L2 and the prefetches only cost instructions: +0.2..+1.5%
  // without them at N = 6112 / 8862 (2026-12-21, simultaneous A/B pairs).
  if (centre_.size() > 32768)
    for (std::size_t k = 0; k < nc; ++k) __builtin_prefetch(cpre + buf[k]);
  if (grid_.small()) {
    std::sort(buf, buf + nc);
    nc = static_cast<std::size_t>(std::unique(buf, buf + nc) - buf);
  }
  // Phase 2: the exact test (list_kernel.hpp), hits compacted in place.
  last_candidates_ = static_cast<std::uint32_t>(nc);
  const Centre& a = centre_[i];
  ListFrame f{a.xr, static_cast<double>(a.y), static_cast<double>(a.z), box_.L[0], box_.L[1], box_.L[2],
              inv_l_[0], inv_l_[1], inv_l_[2], range2_};
  if (!sheared) return filter_candidates<false>(f, centre_.data(), tag_.data(), buf, nc, buf);
  f.rate = box_.shear_rate;
  f.d0 = le_.unwrapped(0.0);
  f.now = now_;
  f.frame_time = frame_time_;
  f.frame_period = frame_period_;
  f.frame_lives = static_cast<int>(frame_lives_);
  f.frame_index = frame_index_;
  f.expiry_of_tag = expiry_of_tag_.data();
  return filter_candidates<true>(f, centre_.data(), tag_.data(), buf, nc, buf);
}

void Simulation::reinitialise() {
  for (std::uint32_t i = 0; i < p_.size(); ++i) {
    advance(p_[i]);
    wrap_particle(i);
  }
  const bool sheared = box_.shear_rate != 0.0;
  frame_time_ = now_;
  frame_index_ = 0;
  refresh_expiry_table();
  frame_shift_ = sheared ? le_.at(now_) : 0.0;
  t_frame_ = sheared ? now_ + frame_period_ : kNever;
  grid_.clear();
  for (std::uint32_t i = 0; i < p_.size(); ++i) {
    // Under shear the first lists start with the spread of ages that later lists have, as if
    // made 0 .. frame_lives - 1 frames ago: lists laid out all at once with full lives would be
    // ~3% longer, and would all expire at the same frame boundary. At the paper's workload the
    // peak engine memory of a fresh start falls from 199.6 to 197.2 bytes per particle, the
    // steady state's (benchmarks/LOG.md, session 24). The age follows the caller's index, not
    // the memory order, which a re-ordering changes.
    const std::uint32_t who = id_.empty() ? i : id_[i];
    set_centre(i, frame_lives_ > 1 ? who % frame_lives_ : 0u);
    double x, y, z;
    const std::uint32_t c = centre_cell(i, x, y, z);
    p_[i].cell = (p_[i].cell & ~kCellMask) | c;
    grid_.insert(c, i);
  }
  // All pairs first, then lists laid out to fit them.
  {
    std::vector<std::uint32_t> pairs, count(p_.size(), 0);
    for (std::uint32_t i = 0; i < p_.size(); ++i) {
      const std::uint32_t n = collect_neighbours(i);
      for (std::uint32_t k = 0; k < n; ++k) {
        const std::uint32_t j = scratch_[k];
        if (j > i) {
          pairs.push_back(i);
          pairs.push_back(j);
          ++count[i];
          ++count[j];
        }
      }
    }
    nl_.layout(count);
    for (std::size_t k = 0; k < pairs.size(); k += 2) {
      nl_.push(pairs[k], pairs[k + 1]);
      nl_.push(pairs[k + 1], pairs[k]);
    }
  }
  for (std::uint32_t i = 0; i < p_.size(); ++i) predict(i);
  schedule_system();
}

void Simulation::predict(std::uint32_t i) noexcept {
  if (params_.growth_rate != 0.0 || params_.diameter != 1.0)
    schedule(i, next_event<true>(i));
  else
    schedule(i, next_event<false>(i));
}

void Simulation::schedule(std::uint32_t i, const NextEvent& e) noexcept {
  pred_[i] = Prediction{e.partner, p_[e.partner].ncoll};
  calendar_.update(i, e.t);
}

void Simulation::predict_both(std::uint32_t i, std::uint32_t j) noexcept {
  if (params_.growth_rate != 0.0 || params_.diameter != 1.0) {
    predict(i);
    predict(j);
    return;
  }
  const NextEvent a = next_event<false>(i), b = next_event<false>(j);
  schedule(i, a);
  schedule(j, b);
}

inline __attribute__((always_inline)) double Simulation::shell_time(std::uint32_t i) const noexcept {
  // Shell exit: |r - c(t)| = skin, with the centre moving at gammadot z_c along x.
  const Particle& a = p_[i];
  const Centre& c = centre_[i];
  const double rate = box_.shear_rate;
  const double cz = c.z;
  const double ex = a.x - (c.xr + rate * cz * now_), ey = a.y - c.y, ez = a.z - cz;
  const double wx = a.vx - rate * cz, wy = a.vy, wz = a.vz;
  return std::min(shell_exit_time(now_, ex, ey, ez, wx, wy, wz, skin_), expiry(i));
}

template <bool Grow>
Simulation::NextEvent Simulation::next_event(std::uint32_t i) const noexcept {
  const Particle& a = p_[i];
  const double rate = box_.shear_rate;
  double t_ev = shell_time(i);

  const std::uint32_t* blk = nl_.block(i);
  const std::uint32_t n = blk[0] & 0xFFFFu;
  const std::uint32_t* ids = blk + 1;
  const double xi = a.x, yi = a.y, zi = a.z, vxi = a.vx, vyi = a.vy, vzi = a.vz;
  const double lx = box_.L[0], ly = box_.L[1], lz = box_.L[2];
  const double ilx = inv_l_[0], ily = inv_l_[1], ilz = inv_l_[2];
  const double d = rate != 0.0 ? le_.unwrapped(now_) : 0.0, v = box_.image_velocity();
  double t1 = kNever;
  std::uint32_t k1 = 0;
  auto offer = [&](double t, std::uint32_t k) {
    if (t < t1) {
      t1 = t;
      k1 = k;
    }
  };
  {
    // Gather the neighbours' current positions, then the branch-free kernel (growing spheres
    // during the compression, pair_kernel.hpp).
    constexpr std::uint32_t kChunk = 16;
    alignas(64) double X[kChunk], Y[kChunk], Z[kChunk], VX[kChunk], VY[kChunk], VZ[kChunk], T[kChunk];
    KernelFrame kern{xi, yi, zi, vxi, vyi, vzi, lx, ly, lz, ilx, ily, ilz, d, v};
    if constexpr (Grow) {
      kern.sigma = params_.diameter + params_.growth_rate * now_;
      kern.g = params_.growth_rate;
    }
    // Below this |dz| the kernel's z image is 0 for certain (|dz / Lz| < 1/2 after rounding).
    const double hz = 0.5 * lz * (1.0 - 1e-12);
    for (std::uint32_t base = 0; base < n; base += kChunk) {
      const std::uint32_t m = std::min(kChunk, n - base);
      double zlo = zi, zhi = zi;
#if defined(__AVX2__)
      // The x86-64-v3 and v4 builds: four records at a time, each two aligned 32-byte loads
      // ([x y z vx], [vy vz t -]) transposed in registers, and the advance to now in four lanes
      // (the scalar loop's operations, lane for lane). Lanes past m repeat the last partner: the
      // kernel's padding, and no change to the z extent.
      {
        const __m256d now4 = _mm256_set1_pd(now_);
        __m256d lo4 = _mm256_set1_pd(zi), hi4 = lo4;
        const std::uint32_t* id = ids + base;
        for (std::uint32_t k = 0; k < m; k += 4) {
          const double* r0 = &p_[id[k]].x;
          const double* r1 = &p_[id[std::min(k + 1, m - 1)]].x;
          const double* r2 = &p_[id[std::min(k + 2, m - 1)]].x;
          const double* r3 = &p_[id[std::min(k + 3, m - 1)]].x;
          const __m256d a0 = _mm256_load_pd(r0), a1 = _mm256_load_pd(r1), a2 = _mm256_load_pd(r2),
                        a3 = _mm256_load_pd(r3);
          const __m256d b0 = _mm256_load_pd(r0 + 4), b1 = _mm256_load_pd(r1 + 4), b2 = _mm256_load_pd(r2 + 4),
                        b3 = _mm256_load_pd(r3 + 4);
          const __m256d s0 = _mm256_unpacklo_pd(a0, a1), s1 = _mm256_unpackhi_pd(a0, a1);  // x x z z, y y vx vx
          const __m256d s2 = _mm256_unpacklo_pd(a2, a3), s3 = _mm256_unpackhi_pd(a2, a3);
          const __m256d u0 = _mm256_unpacklo_pd(b0, b1), u1 = _mm256_unpackhi_pd(b0, b1);  // vy vy t t, vz vz - -
          const __m256d u2 = _mm256_unpacklo_pd(b2, b3), u3 = _mm256_unpackhi_pd(b2, b3);
          const __m256d x = _mm256_permute2f128_pd(s0, s2, 0x20), z = _mm256_permute2f128_pd(s0, s2, 0x31);
          const __m256d y = _mm256_permute2f128_pd(s1, s3, 0x20), vx = _mm256_permute2f128_pd(s1, s3, 0x31);
          const __m256d vy = _mm256_permute2f128_pd(u0, u2, 0x20), tt = _mm256_permute2f128_pd(u0, u2, 0x31);
          const __m256d vz = _mm256_permute2f128_pd(u1, u3, 0x20);
          const __m256d tb = _mm256_sub_pd(now4, tt);
          const __m256d zn = _mm256_add_pd(z, _mm256_mul_pd(vz, tb));
          _mm256_store_pd(X + k, _mm256_add_pd(x, _mm256_mul_pd(vx, tb)));
          _mm256_store_pd(Y + k, _mm256_add_pd(y, _mm256_mul_pd(vy, tb)));
          _mm256_store_pd(Z + k, zn);
          _mm256_store_pd(VX + k, vx);
          _mm256_store_pd(VY + k, vy);
          _mm256_store_pd(VZ + k, vz);
          lo4 = _mm256_min_pd(lo4, zn);
          hi4 = _mm256_max_pd(hi4, zn);
        }
        alignas(32) double lo[4], hi[4];
        _mm256_store_pd(lo, lo4);
        _mm256_store_pd(hi, hi4);
        zlo = std::min(std::min(lo[0], lo[1]), std::min(lo[2], lo[3]));
        zhi = std::max(std::max(hi[0], hi[1]), std::max(hi[2], hi[3]));
      }
#else
      for (std::uint32_t k = 0; k < m; ++k) {
        const Particle& b = p_[ids[base + k]];
        const double tb = now_ - b.t;
        X[k] = b.x + b.vx * tb;
        Y[k] = b.y + b.vy * tb;
        Z[k] = b.z + b.vz * tb;
        VX[k] = b.vx;
        VY[k] = b.vy;
        VZ[k] = b.vz;
        zlo = std::min(zlo, Z[k]);
        zhi = std::max(zhi, Z[k]);
      }
#endif
      // Most particles have no partner through a z boundary: the kernel then skips the z image
      // (a fifth of its work). Decided from the partners' extent in z, exactly: rounding is
      // monotone, so every zi - Z[k] lies between zi - zhi and zi - zlo.
      std::uint32_t at;
      const double ta = zhi - zi < hz && zi - zlo < hz
                            ? earliest_pair<false, Grow>(m, X, Y, Z, VX, VY, VZ, T, kern, at)
                            : earliest_pair<true, Grow>(m, X, Y, Z, VX, VY, VZ, T, kern, at);
      offer(ta, base + at);
    }
  }
  // Pair or shell event: a coin toss, decided by selects.
  const double tp = now_ + t1;
  const bool pair = tp < t_ev;
  const std::uint32_t partner = pair ? ids[n ? k1 : 0] : i;
  return NextEvent{pair ? tp : t_ev, partner};
}

void Simulation::rebuild_list(std::uint32_t i) {
  ++counts_.list_rebuilds;
  calendar_.prefetch(i);
  if (now_ >= expiry(i)) ++counts_.list_expiries;
  Particle& a = p_[i];
  advance(a);
  wrap_particle(i);
  if (nl_.fragmented()) nl_.compact();
  // The old neighbours' lists (i leaves them below) are cache misses one per neighbour: start
  // them now, and do the grid query before touching them.
  {
    const std::uint32_t* blk = nl_.block(i);
    for (std::uint32_t k = 1, n = blk[0] & 0xFFFFu; k <= n; ++k) nl_.prefetch_block(blk[k]);
  }
  set_centre(i);
  grid_.remove(a.cell & kCellMask, i);
  double x, y, z;
  const std::uint32_t cell = centre_cell(i, x, y, z);
  a.cell = (a.cell & ~kCellMask) | cell;
  // The query before i re-enters the grid: i is not among its own candidates. (Inserted after,
  // i ends its cell's members either way, so every other query sees the same order.)
  const std::uint32_t n = collect_neighbours(i);
  // With the lookahead on (large N, as its other prefetches): the new neighbours' records (the
  // prediction below reads them) and list heads (the pushes) are cache misses there; start them
  // before the old neighbours' lists are walked.
  if (lookahead_ > 0)
    for (std::uint32_t k = 0; k < n; ++k) {
      __builtin_prefetch(&p_[scratch_[k]]);
      nl_.prefetch_head(scratch_[k]);
    }
  grid_.insert(cell, i);
  // Leave the lists of the old neighbours.
  {
    const std::uint32_t* blk = nl_.block(i);
    for (std::uint32_t k = 1, m = blk[0] & 0xFFFFu; k <= m; ++k) nl_.remove(blk[k], i);
  }
  counts_.list_candidates += last_candidates_;
  nl_.clear(i, n);
  for (std::uint32_t k = 0; k < n; ++k) {
    nl_.push(i, scratch_[k]);
    nl_.push(scratch_[k], i);
  }
  mid_stage();
  predict(i);
}

StopReason Simulation::run(const StopCondition& stop) {
  stop_collisions_ = stop.collisions == UINT64_MAX ? UINT64_MAX : counts_.collisions + stop.collisions;
  t_stop_ = stop.time == kNever ? kNever : stop.time - t_origin_;
  if (t_stop_ < now_) t_stop_ = now_;
  schedule_system();
  progress_events_ = counts_.events();
  progress_time_ = time();
  if (stop_collisions_ == counts_.collisions) {
    synchronise();
    return StopReason::collisions;
  }
  const auto nsys = static_cast<std::uint32_t>(p_.size());
  StopReason reason = StopReason::time;
  std::uint32_t started = nsys;  // the slot whose first links the lookahead started last round
  mid_ = nsys;
  // The collision count at which the loop must stop or re-order the particles (the one test of
  // both on the per-collision path).
  std::uint64_t alarm = std::min(stop_collisions_, next_sort_);
  for (;;) {
    const std::uint32_t i = calendar_.top();
    now_ = calendar_.top_time();
    if (i == nsys) {
      if (process_system(stop, reason)) return reason;
      continue;
    }
    // Large N: an event starts with a chain of cache misses (its prediction, the partner's
    // record, the list head, the list block, the neighbours' records), each waiting for the one
    // before. The next events are almost always the calendar's runner-ups, so the chain of the
    // next event is started early, in stages. Depth 1: its first links now, the second (which
    // need them) after this event's work, the third when it comes due (process_pair). Depth 2
    // (beyond the L3 cache): the first links of the third event now as well, so that the next
    // event's second links can start now and its neighbours' records after this event's work; and
    // the partner's chain one link further (its list head at the end of the event before, its
    // block half-way through this one: mid_stage), so that the partner's neighbours' records too
    // start after this event's work instead of after the next event's collision arithmetic
    // (-5% per collision at 1e6; the same mid-event stage at depth 1, N ~ 1e5 with the state in
    // L3, measured no gain).
    std::uint32_t ahead = nsys;
    bool staged = false;
    if (lookahead_ > 0) {
      if (lookahead_ > 1) {
        const auto g = calendar_.runner_ups(6, 2);
        ahead = g.second;
        staged = ahead == started && ahead < nsys;
        if (g.third < nsys && g.third != ahead) stage_prediction(g.third);
        started = g.third;
      } else {
        ahead = calendar_.runner_up(6);
      }
      // cppcheck-suppress knownConditionTrueFalse ; `started` is the last round's slot (not followed across rounds)
      if (staged) {
        stage_partner(ahead);
      } else if (ahead < nsys) {
        stage_prediction(ahead);
      }
    }
    mid_ = lookahead_ > 1 && ahead < nsys ? ahead : nsys;
    mid_full_ = !staged;
    mid_done_ = false;
    if (pred_[i].partner != i) {
      process_pair(i);
      if (counts_.collisions >= alarm) {
        if (counts_.collisions >= stop_collisions_) {
          synchronise();
          return StopReason::collisions;
        }
        sort_particles();
        alarm = std::min(stop_collisions_, next_sort_);
        started = nsys;
        mid_ = nsys;
        continue;  // the lookahead's slots name records that have moved
      }
    } else {
      rebuild_list(i);
    }
    if (ahead < nsys) {
      // Staged or partner-staged half-way (mid_done_): ahead's block is in; its partner's block
      // too only if both (staged, then the mid-event stage started it).
      if (staged || mid_done_) {
        prefetch_neighbours(ahead);
        if (staged && mid_done_)
          prefetch_neighbours(pred_[ahead].partner);
        else
          nl_.prefetch_block(pred_[ahead].partner);
      } else {
        stage_partner(ahead);
      }
    }
    // Depth 2: the event after next has its prediction record by now (started at the top of this
    // round): its partner's list head, for the block the next round's mid-event stage starts.
    if (lookahead_ > 1 && started < nsys) nl_.prefetch_head(pred_[started].partner);
    mid_ = nsys;
    if (((counts_.events() & 0xFFFF) == 0)) check_progress();
  }
}

void Simulation::mid_stage() noexcept {
  if (mid_ >= p_.size()) return;
  if (mid_full_)
    stage_partner(mid_);
  else
    nl_.prefetch_block(pred_[mid_].partner);
  mid_done_ = true;
}

void Simulation::stage_prediction(std::uint32_t e) const noexcept {
  __builtin_prefetch(&pred_[e]);
  __builtin_prefetch(&p_[e], 1);
  __builtin_prefetch(&centre_[e]);
  nl_.prefetch_head(e);
}

void Simulation::prefetch_neighbours(std::uint32_t e) const noexcept {
  const std::uint32_t* blk = nl_.block(e);
  for (std::uint32_t k = 1, n = blk[0] & 0xFFFFu; k <= n; ++k) __builtin_prefetch(&p_[blk[k]]);
}

void Simulation::stage_partner(std::uint32_t e) const noexcept {
  const std::uint32_t pj = pred_[e].partner;
  __builtin_prefetch(&p_[pj], 1);
  __builtin_prefetch(&centre_[pj]);
  // A shell exit or expiry: the grid around its old centre (which it leaves) is where it will query.
  if (pj == e) grid_.prefetch_near(p_[e].cell & kCellMask);
  nl_.prefetch_head(pj);
  nl_.prefetch_block(e);
  calendar_.prefetch_leaf(e);
}

void Simulation::check_progress() {
  // Inelastic collapse: infinitely many collisions in a finite time. A block of 100 events per
  // particle that advances the clock by less than 1e-9 cannot happen in a healthy state
  // (it would need a collision rate ~1e11 per particle per unit time).
  const std::uint64_t ev = counts_.events();
  if (ev - progress_events_ < 100 * p_.size() + 10000) return;
  if (time() - progress_time_ < 1e-9)
    throw PhysicsError(fmt::format(
        "inelastic collapse at t = {:.9g}: {} events advanced the clock by {:.3g} (try the TC model, --tc-time)",
        time(), ev - progress_events_, time() - progress_time_));
  progress_events_ = ev;
  progress_time_ = time();
}

void Simulation::process_pair(std::uint32_t i) {
  const Prediction q = pred_[i];
  const std::uint32_t j = q.partner;
  // i's list is needed whether the prediction is stale (re-predict i) or not.
  nl_.prefetch_block(i);
  nl_.prefetch_head(j);
  if (lookahead_ > 0) {
    // The lookahead of the previous event has (usually) brought i's list block and j's list
    // head: start i's neighbours and j's block now rather than after the collision arithmetic.
    prefetch_neighbours(i);
    nl_.prefetch_block(j);
    // The caller's indices for the collision record (a 4 MB table at 1e6): read after the
    // predictions.
    if (ids_ != nullptr) {
      __builtin_prefetch(&ids_[i]);
      __builtin_prefetch(&ids_[j]);
    }
  }
  calendar_.prefetch(i);
  calendar_.prefetch(j);
  Particle& a = p_[i];
  Particle& b = p_[j];
  advance(a);
  if (b.ncoll != q.partner_ncoll) {
    ++counts_.stale;
    mid_stage();
    predict(i);
    return;
  }
  // Large N: the neighbour lists of both and the neighbours' records are cache misses one behind
  // the other; start them all before the collision arithmetic (with the lookahead, j's block
  // was started above).
  if (lookahead_ == 0) nl_.prefetch_block(j);
  for (const Observer* o : prefetch_obs_) o->prefetch(caller_index(i), caller_index(j));
  advance(b);
  Collision c;
  c.t = time();
  // The minimum image exactly as in the prediction.
  double dx = a.x - b.x, dy = a.y - b.y, dz = a.z - b.z, dvx = a.vx - b.vx;
  const double sz = round_nearest(dz * inv_l_[2]);
  dz -= sz * box_.L[2];
  c.image = static_cast<int>(sz);
  if (box_.shear_rate != 0.0) {
    dx -= sz * le_.unwrapped(now_);
    dvx -= sz * box_.image_velocity();
  }
  dx -= box_.L[0] * round_nearest(dx * inv_l_[0]);
  dy -= box_.L[1] * round_nearest(dy * inv_l_[1]);
  const double r = std::sqrt(dx * dx + dy * dy + dz * dz);
  c.r = r;
  c.n[0] = dx / r;
  c.n[1] = dy / r;
  c.n[2] = dz / r;
  c.dv[0] = dvx;
  c.dv[1] = a.vy - b.vy;
  c.dv[2] = a.vz - b.vz;
  c.cn = c.n[0] * c.dv[0] + c.n[1] * c.dv[1] + c.n[2] * c.dv[2];
  const double g = params_.growth_rate;
  if (!(c.cn < g)) {
    // Round-off turned a grazing approach into a recession: nothing to do but re-predict.
    ++counts_.stale;
    mid_stage();
    predict(i);
    return;
  }
  double e = params_.restitution;
  if (params_.tc_time > 0.0 &&
      (now_ - last_collision_[i] < params_.tc_time || now_ - last_collision_[j] < params_.tc_time)) {
    e = 1.0;
    c.made_elastic = true;
    ++counts_.tc_elastic;
  }
  collide(a, b, e, g, c);
  ++a.ncoll;
  ++b.ncoll;
  if (!last_collision_.empty()) {
    last_collision_[i] = now_;
    last_collision_[j] = now_;
  }
  ++counts_.collisions;
  prefetch_neighbours(j);
  mid_stage();
  predict_both(i, j);
  // After the predictions, not before: an observer's first touch of its own per-pair memory is a
  // cache miss at large tables, and the predictions give the prefetch above time to land. The
  // observers see only `c` (a copy), so the order changes nothing they compute.
  c.i = caller_index(i);
  c.j = caller_index(j);
  for (Observer* o : collision_obs_) o->on_collision(c);
}

void Simulation::schedule_system() noexcept {
  calendar_.update(static_cast<std::uint32_t>(p_.size()), std::min({t_frame_, t_sample_, t_stop_}));
}

bool Simulation::process_system(const StopCondition& /*stop*/, StopReason& reason) {
  if (t_frame_ <= t_sample_ && t_frame_ <= t_stop_) {
    rebase_frame();
  } else if (t_sample_ <= t_stop_) {
    synchronise();
    ++counts_.samples;
    for (Observer* o : sample_obs_) o->on_sample(*this);
    rebase_clock();
    t_sample_ = sample_interval_;  // the clock origin is now the sample time
  } else {
    synchronise();
    reason = StopReason::time;
    t_stop_ = kNever;
    schedule_system();
    return true;
  }
  schedule_system();
  return false;
}

void Simulation::rebase_frame() {
  ++counts_.window_shifts;
  ++frame_index_;
  frame_time_ = now_;
  refresh_expiry_table();
  frame_shift_ = le_.at(now_);
  t_frame_ = now_ + frame_period_;
  grid_.clear();
  for (std::uint32_t i = 0; i < p_.size(); ++i) {
    double x, y, z;
    const std::uint32_t c = centre_cell(i, x, y, z);
    p_[i].cell = (p_[i].cell & ~kCellMask) | c;
    grid_.insert(c, i);
  }
}

void Simulation::rebase_clock() {
  const double t0 = now_;
  const double rate = box_.shear_rate;
  for (auto& a : p_) a.t -= t0;
  for (auto& c : centre_) {
    c.xr += rate * static_cast<double>(c.z) * t0;
  }
  for (auto& l : last_collision_) l -= t0;
  calendar_.shift(t0);
  params_.diameter += params_.growth_rate * t0;
  if (rate != 0.0) {
    const auto periods = static_cast<std::int64_t>(std::floor(le_.unwrapped(t0) / box_.L[0]));
    le_.rebase(t0, periods);
  }
  frame_time_ -= t0;
  refresh_expiry_table();
  // The boundary by the same formula as the lists' expiries (list_expiry of a list in its last
  // frame), not t_frame_ - t0: the two roundings can differ in the last bit, and with lists of a
  // single frame a list made in the gap would expire at once, again and again.
  if (t_frame_ != kNever) t_frame_ = frame_time_ + frame_period_;
  t_stop_ -= t0;
  t_origin_ += t0;
  now_ = 0.0;
}

void Simulation::save(ckpt::Writer& w, const std::string& prefix) const {
  w.put(prefix + "particles", p_);
  w.put(prefix + "predictions", pred_);
  w.put(prefix + "centres", centre_);
  w.put(prefix + "last_collision", last_collision_);
  w.put(prefix + "order", id_);
  nl_.save(w, prefix + "lists/");
  grid_.save(w, prefix + "grid/");
  calendar_.save(w, prefix + "calendar/");
  w.value(prefix + "params", params_);
  w.value(prefix + "tuning", tuning_);
  w.value(prefix + "counts", counts_);
  const double times[] = {skin_,        range_,      range2_,   lifetime_, frame_period_,    frame_time_,
                          frame_shift_, t_origin_,   now_,      le_.base(), t_frame_,        t_sample_,
                          t_stop_,      sample_interval_, progress_time_};
  w.put(prefix + "clocks", times, std::size(times));
  const std::uint64_t ints[] = {frame_index_,     frame_lives_,      stop_collisions_,
                                progress_events_, last_candidates_, next_sort_,
                                sorts_};
  w.put(prefix + "integers", ints, std::size(ints));
}

std::unique_ptr<Simulation> Simulation::load(const Box& box, const ckpt::Reader& r, const std::string& prefix) {
  auto particles = r.get<Particle>(prefix + "particles");
  const auto params = r.value<DynamicsParams>(prefix + "params");
  const std::size_t n = particles.size();
  auto sim = std::make_unique<Simulation>(box, particles, params);
  Simulation& s = *sim;
  s.tuning_ = r.value<EngineTuning>(prefix + "tuning");
  s.configure_lists();
  auto fit = [&](auto v, std::size_t want, const char* what) {
    if (v.size() != want) throw IoError(fmt::format("{}: checkpoint {} do not fit {} particles", r.source(), what, n));
    return v;
  };
  std::copy(particles.begin(), particles.end(), s.p_.begin());
  for (std::size_t i = 0; i < n; ++i) s.tag_[i] = static_cast<std::uint8_t>(s.p_[i].cell >> 24);
  const auto pred = fit(r.get<Prediction>(prefix + "predictions"), n, "predictions");
  std::copy(pred.begin(), pred.end(), s.pred_.begin());
  const auto centres = fit(r.get<Centre>(prefix + "centres"), n, "list centres");
  std::copy(centres.begin(), centres.end(), s.centre_.begin());
  s.last_collision_ = r.get<double>(prefix + "last_collision");
  if (!s.last_collision_.empty()) (void)fit(std::vector<double>(s.last_collision_), n, "collision times");
  s.nl_.load(r, prefix + "lists/", n);
  s.grid_.load(r, prefix + "grid/");
  s.calendar_.load(r, prefix + "calendar/", static_cast<std::uint32_t>(n + 1));
  s.params_ = params;
  s.counts_ = r.value<EventCounts>(prefix + "counts");
  const auto times = fit(r.get<double>(prefix + "clocks"), 15, "clocks");
  s.skin_ = times[0];
  s.range_ = times[1];
  s.range2_ = times[2];
  s.lifetime_ = times[3];
  s.frame_period_ = times[4];
  s.frame_time_ = times[5];
  s.frame_shift_ = times[6];
  s.t_origin_ = times[7];
  s.now_ = times[8];
  s.le_ = LeesEdwardsOffset(box, box.shear_rate != 0.0 ? times[9] : 0.0);
  s.t_frame_ = times[10];
  s.t_sample_ = times[11];
  s.t_stop_ = times[12];
  s.sample_interval_ = times[13];
  s.progress_time_ = times[14];
  const auto ints = fit(r.get<std::uint64_t>(prefix + "integers"), 7, "counters");
  s.frame_index_ = static_cast<std::uint32_t>(ints[0]);
  s.frame_lives_ = static_cast<std::uint32_t>(ints[1]);
  s.refresh_expiry_table();
  s.stop_collisions_ = ints[2];
  s.progress_events_ = ints[3];
  s.last_candidates_ = static_cast<std::uint32_t>(ints[4]);
  s.next_sort_ = ints[5];
  s.sorts_ = ints[6];
  s.id_ = r.get<std::uint32_t>(prefix + "order");
  if (!s.id_.empty()) {
    // A permutation of the caller's indices, or the records would alias one another.
    std::vector<bool> seen(n, false);
    bool ok = s.id_.size() == n;
    for (std::size_t k = 0; ok && k < n; ++k) {
      ok = s.id_[k] < n && !seen[s.id_[k]];
      if (ok) seen[s.id_[k]] = true;
    }
    if (!ok)
      throw IoError(fmt::format("{}: checkpoint memory order is not a permutation of {} particles", r.source(), n));
  }
  s.ids_ = s.id_.empty() ? nullptr : s.id_.data();
  return sim;
}

}  // namespace edmd
