#pragma once
// `cn`: distributions of the pre-collisional normal relative speed |c_n| (paper Figs. 5, 6).
//
//   P_all(|c_n|)      over all production collisions;
//   P_interval(|c_n|) over the collisions whose pair did not collide with each other during the
//                     preceding time unit 1/gammadot (1 if unsheared). Pair memory is bounded: a
//                     pair's last collision is forgotten once it is older than that; the first
//                     time unit of the production only fills the memory (its collisions enter
//                     P_all but not P_interval, since their history is unknown).
// Both are normalised densities, sum_k P_k w = 1 - overflow fraction, with per-bin jackknife
// errors over the production blocks. Bins: `bins` equal bins of width
// w = width_over_sqrt_t * sqrt(T_cal) from 0; speeds beyond the last edge are counted as
// overflow. T_cal is given (`calibration_temperature`; the CLI passes the run's reference
// temperature, fixed by its parameters) or else <c_n^2>/4 over the first
// `calibration_collisions` collisions (they are binned once the edges are fixed). A given T_cal
// makes the bins the same for every trajectory of a state point, so that histograms of two
// runs (a baseline, the seeds of an ensemble) are compared bin by bin, each bin with its own
// batch-means error: with measured edges they must be re-binned, and the errors of the fine
// bins summed into a coarse one are correlated (a fluctuation of the temperature moves a whole
// tail at once), which no sum of independent errors describes.
//
// H5MD: /observables/cn with attributes bins, bin_width, c_max, calibration_collisions (0 when
// given), calibration_temperature, calibration, memory_time, warmup_time, collisional_temperature; datasets
// edges [bins+1], all/{density,density_error,counts}, interval/{...}, each group with attributes
// collisions, overflow. /results/{cn_interval_temperature, cn_interval_fraction}.
// Cost: two cache lines of recent partners per collision, prefetched when the pair is known
// (compare masks, no search loop), no samples.
#include <algorithm>
#include <cstdint>
#include <vector>

#include "edmd/observers/common.hpp"

namespace edmd {

struct CnParams {
  std::size_t bins = 600;
  double width_over_sqrt_t = 0.02;             // bin width in units of sqrt(T_cal): c_max = 12 sqrt(T_cal)
  std::size_t calibration_collisions = 4096;   // collisions used to fix the bin width (measured T_cal)
  double calibration_temperature = 0.0;        // > 0: T_cal given; 0: measured from the first collisions
  double memory_time = 0.0;                    // 0: one time unit (1/gammadot, or 1 unsheared)
};

class CnObserver : public obs::BlockedObserver {
 public:
  // Column layout of the block sums.
  enum Sum : std::size_t { kAll, kEligible, kInterval, kCn2All, kCn2Interval, kOverAll, kOverInterval, kBins };
  explicit CnObserver(const ObserverContext& ctx, const CnParams& p = {});
  bool wants_samples() const override { return false; }
  void on_collision(const Collision& c) override;
  bool wants_prefetch() const noexcept override { return true; }
  void prefetch(std::uint32_t i, std::uint32_t j) const noexcept override {
    __builtin_prefetch(&slots_[i], 1);
    __builtin_prefetch(&slots_[j], 1);
  }
  void finish(double t_end) override;
  void write(io::H5Writer& w, const ScalarsObserver& scalars) const override;

  struct Histogram {
    std::vector<double> edges, density, error, counts;
    double collisions = 0.0, overflow = 0.0;
  };
  Histogram histogram(bool interval) const;  // after finish()
  double bin_width() const noexcept { return width_; }
  std::size_t bins() const noexcept { return p_.bins; }
  std::size_t memory_entries() const noexcept { return entries_; }
  std::size_t memory_peak() const noexcept { return peak_entries_; }
  std::vector<NamedEstimate> results() const;
  // <c_n^2>/4 over P_interval: the width of the rarer of the two distributions.
  std::vector<NamedEstimate> accuracy_estimates(const ScalarsObserver& scalars) const override;

  // One line of the pair memory (see the private members) and its two hot operations, public
  // for the tests, which compare each build's vector form with the scalar reference.
  static constexpr std::uint32_t kSlots = 8;
  static constexpr std::uint32_t kEmpty = 0xFFFFFFFFu;
  struct alignas(64) Slots {
    std::uint32_t partner[kSlots];  // kEmpty: free
    float t[kSlots];                // time - base_ (-inf when free: always forgotten)
  };
  // Bit s of each mask is slot s of a line: hit, it holds partner `key`; free, it is free; old,
  // its pair is forgotten or it is free (now - t > mem in float arithmetic, as the slots hold
  // times: the slot may be reused); recent, its pair collided within the memory time (double
  // arithmetic: decides P_interval). SSE2 / AVX2: compares over the whole line, not per slot.
  struct LineMasks {
    std::uint32_t hit = 0, free = 0, old = 0, recent = 0;
  };
  static LineMasks line_masks(const Slots& l, std::uint32_t key, double rel, double memory) noexcept;
  static LineMasks line_masks_reference(const Slots& l, std::uint32_t key, double rel, double memory) noexcept;
  // The sweep of one line, re-based by `shift`: frees the slots older than `memory` (a free slot
  // stays free), returns how many held a pair.
  static std::uint32_t sweep_line(Slots& l, double shift, double memory) noexcept;
  static std::uint32_t sweep_line_reference(Slots& l, double shift, double memory) noexcept;

 protected:
  void save_extra(ckpt::Writer& w, const std::string& prefix) const override;
  void load_extra(const ckpt::Reader& r, const std::string& prefix) override;

 private:
  struct Recent {
    std::uint32_t partner;
    double t;
  };
  struct Pending {
    double c;
    bool eligible, interval;
    std::size_t block;
  };
  // Pairs that collided within the memory time: kSlots inline slots per particle in one cache
  // line and a rarely used overflow list. A pair sits in the line of its owner (owner()) or,
  // when that is full, in the other particle's line (two choices: at nu = 0.40, e = 0.92, with
  // ~5.6 live pairs per owner, 0.2% of the collisions look in the overflow list against 4.6%
  // with the owner's line only); beyond both, in the owner's overflow list. A collision looks
  // its pair up with compare masks over both lines (where the pair sits is a coin toss for a
  // branch predictor); an entry older than the memory time counts as forgotten and its slot is
  // reused; a sweep every quarter memory time empties the rest, so at most the pairs of the last
  // 1.25 memory times are held. Inline times are floats relative to the last sweep
  // (|t - base| < 1.25 memory: rounding below 1.5e-7 of the memory time, which only decides
  // pairs colliding that close to exactly one memory time apart).
  // The pair is kept by one of its particles chosen by parity (the lower index if i + j is odd,
  // else the higher): every particle keeps about half of its pairs, whatever its index (keeping
  // all at the lower index overflows the low indices' slots at nu = 0.40).
  static std::uint32_t owner(std::uint32_t i, std::uint32_t j) noexcept {
    return ((i ^ j) & 1u) != 0 ? std::min(i, j) : std::max(i, j);
  }
  void sweep(double t);
  bool overflows(std::size_t i) const noexcept { return ((has_overflow_[i / 64] >> (i % 64)) & 1u) != 0; }
  void add(double c, bool eligible, bool interval, double* row) const;
  void calibrate();

  CnParams p_;
  double memory_;
  double t_warm_;
  double width_ = 0.0;      // 0 until calibrated
  double inv_width_ = 0.0;  // 1 / width_
  double t_cal_ = 0.0;
  double base_;             // time origin of the inline slot times: the last sweep
  std::vector<Slots> slots_;
  std::vector<std::vector<Recent>> overflow_;  // absolute times
  std::vector<std::uint64_t> has_overflow_;    // bit i: overflow_[i] not empty (kB, stays in L1)
  double next_sweep_;
  std::size_t entries_ = 0, peak_entries_ = 0;
  std::vector<Pending> pending_;
};

}  // namespace edmd
