#pragma once
// `rdf`: the direction-averaged radial distribution g(r) from configuration snapshots (Fig. 2a).
//
// Bins: width fine_bin (0.001) on [r_min, r_fine) = [0.9, 1.1), width coarse_bin (0.01) on
// [r_fine, r_max) with r_max = 4 (reduced to half the shortest box edge if needed). Pairs closer
// than r_min (overlaps) are counted as underflow. Minimum images across the Lees–Edwards boundary
// come from a ghost layer (obs::GhostedSnapshot) and a cell grid of its own, so a snapshot costs
// O(N r_max^3), never O(N^2).
//   g_k = <pairs in bin k> / ((N(N-1)/2V) V_shell,k), per-bin jackknife errors over blocks.
// Snapshots are taken at samples, at most one per `snapshot_collisions_per_particle` collisions
// per particle (the first sample always).
//
// H5MD: /observables/rdf with attributes r_min, r_fine, r_max, fine_bin, coarse_bin,
// snapshot_collisions_per_particle, snapshots, underflow; datasets edges [bins+1], g, g_error,
// counts [bins]. /results/rdf_contact_peak = g of the first bin at r >= 1.
#include <cstdint>
#include <span>
#include <vector>

#include "edmd/observers/common.hpp"

namespace edmd {

struct RdfParams {
  double r_min = 0.9;
  double r_fine = 1.1;
  double r_max = 4.0;
  double fine_bin = 0.001;
  double coarse_bin = 0.01;
  double snapshot_collisions_per_particle = 20.0;  // 0: every sample
};

class RdfObserver : public obs::BlockedObserver {
 public:
  explicit RdfObserver(const ObserverContext& ctx, const RdfParams& p = {});
  bool wants_samples() const override { return true; }
  void on_collision(const Collision& c) override {
    ++clock_.since;
    count_collision(c.t);
  }
  void on_sample(const Simulation& sim) override;
  // Adds one configuration (positions in the primary box, Lees–Edwards offset delta) to the
  // current block, regardless of the snapshot schedule.
  void add_snapshot(double delta, std::span<const Particle> p);
  void write(io::H5Writer& w, const ScalarsObserver& scalars) const override;

  std::size_t bins() const noexcept { return edges_.size() - 1; }
  const std::vector<double>& edges() const noexcept { return edges_; }
  double r_max() const noexcept { return r_max_; }
  // g per bin (value, error) over the closed blocks.
  std::vector<Estimate> g() const;
  Estimate contact_peak() const;
  // The contact value.
  std::vector<NamedEstimate> accuracy_estimates(const ScalarsObserver& scalars) const override;
  std::size_t contact_bin() const noexcept { return contact_bin_; }
  double snapshots() const;
  double underflow() const;
  std::vector<double> counts() const;  // pairs per bin over the closed blocks

 protected:
  void save_extra(ckpt::Writer& w, const std::string& prefix) const override { clock_.save(w, prefix); }
  void load_extra(const ckpt::Reader& r, const std::string& prefix) override { clock_.load(r, prefix); }

 private:
  enum : std::size_t { kSnapshots, kUnderflow, kBins };
  RdfParams p_;
  double r_max_;
  std::size_t nfine_;
  std::vector<double> edges_;
  std::size_t contact_bin_ = 0;
  obs::SnapshotClock clock_;
  obs::GhostedSnapshot snap_;
  std::vector<std::uint32_t> cell_, start_, order_;
  std::vector<double> sx_, sy_, sz_;
  std::vector<std::uint8_t> ghost_;
  std::vector<std::uint32_t> ihist_;
};

}  // namespace edmd
