#pragma once
// What the paper observers (tcoll, cn, rdf, corr, profile) share: production blocks that close
// at exactly the collision counts of the core scalars, jackknife estimates of columns of block
// sums, /results output in the form of ScalarsObserver::write, and the Lees–Edwards ghost layer
// used by the pair searches of rdf and corr.
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "edmd/lees_edwards.hpp"
#include "edmd/observers/registry.hpp"
#include "edmd/observers/scalars.hpp"
#include "edmd/particle.hpp"
#include "edmd/statistics.hpp"

namespace edmd {
namespace io {
class H5Writer;
}

namespace obs {

// Block bookkeeping identical to ScalarsObserver's: a block closes right after every
// `block_collisions`-th production collision, and finish() closes a last partial block if any
// collision or sample arrived since the last close. An observer that keeps per-block sums in
// `sums` must call count_collision() from on_collision (after adding the collision's
// contributions) and count_sample() from on_sample; its rows then line up one to one with the
// rows of ScalarsObserver::sums() and can be combined with them (concat()).
class BlockedObserver : public MeasurementObserver {
 public:
  BlockedObserver(const ObserverContext& ctx, std::size_t width);
  bool wants_collisions() const override { return true; }
  void finish(double t_end) override;
  const BlockSums& sums() const noexcept { return sums_; }
  const std::vector<double>& block_end_times() const noexcept { return block_end_; }
  void save_state(ckpt::Writer& w, const std::string& prefix) const final;
  void load_state(const ckpt::Reader& r, const std::string& prefix) final;

 protected:
  // The observer's own state beyond the block sums (snapshot counters, pair memory, ...).
  virtual void save_extra(ckpt::Writer& /*w*/, const std::string& /*prefix*/) const {}
  virtual void load_extra(const ckpt::Reader& /*r*/, const std::string& /*prefix*/) {}
  void count_collision(double t) {
    if (++in_block_collisions_ >= block_collisions_) close_block(t);
  }
  void count_sample() { ++in_block_samples_; }
  // Hook for observers that keep extra per-block data (called just before the row is closed).
  virtual void before_close() {}
  void close_block(double t);

  ObserverContext ctx_;
  BlockSums sums_;

 private:
  std::uint64_t block_collisions_;
  std::uint64_t in_block_collisions_ = 0;
  std::uint64_t in_block_samples_ = 0;
  std::vector<double> block_end_;
};

// The columns `cols` of `s`, block by block (the same number of closed blocks).
BlockSums select_columns(const BlockSums& s, std::span<const std::size_t> cols);
// Rows of a followed by rows of b, block by block. Throws std::logic_error if the number of
// closed blocks differs (the observers' blocks did not line up with the scalars').
BlockSums concat(const BlockSums& a, const BlockSums& b);
// scale * (sum of column num) / (sum of column den) with its jackknife error over blocks.
// A zero denominator gives NaN value and error.
Estimate ratio(const BlockSums& s, std::size_t num, std::size_t den, double scale = 1.0);

// /results/<name>: scalar dataset with attributes error, batches, batch_autocorrelation, unit,
// description, exactly as ScalarsObserver::write.
void write_result(io::H5Writer& w, const NamedEstimate& r);

// Packing fraction of the context.
double packing_fraction(const ObserverContext& ctx);
// Time unit of the run: 1/gammadot if sheared, else 1.
double time_unit(const Box& box);

// When the snapshot observers (rdf, corr, profile) last took a snapshot: samples since, and
// whether any was taken. Part of their checkpointed state.
struct SnapshotClock {
  std::uint64_t since = 0;
  bool any = false;
  void save(ckpt::Writer& w, const std::string& prefix) const;
  void load(const ckpt::Reader& r, const std::string& prefix);
};

// A configuration prepared for pair searches under Lees–Edwards boundaries: positions in the
// primary box and peculiar velocities c - (gammadot z, 0, 0), followed by ghosts, i.e. the images
// above the box (z + Lz, x + delta mod Lx, same peculiar velocity) of every particle with
// z < -Lz/2 + reach. With ghosts above only, every pair (primary, primary) and (primary, ghost)
// at separation < reach along z is an unordered pair of the system in its minimum image exactly
// once, provided reach <= Lz/2; pairs (ghost, ghost) are duplicates and must be skipped.
struct GhostedSnapshot {
  std::size_t n = 0;  // primary particles come first: index < n
  std::vector<double> x, y, z, cx, cy, cz;
  std::vector<std::uint32_t> origin;  // particle index of every entry
  void build(const Box& box, double delta, std::span<const Particle> p, double reach);
  std::size_t size() const noexcept { return x.size(); }
};

}  // namespace obs
}  // namespace edmd
