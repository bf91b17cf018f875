#pragma once
// `corr`: spatial velocity correlations C^(gamma)_{alpha beta}(R) of the paper (Fig. 7),
//
//   C^(g)_ab(R) = < sum_{i != j} c~_a,i c~_b,j Delta_g(R, r_ij) > / < sum_{i != j} Delta_g(R, r_ij) >,
//
// with c~ = c - (gammadot z, 0, 0) the peculiar velocity relative to the imposed mean flow, r_ij
// the Lees–Edwards minimum image, and the tube window Delta_g = 1 when |R - |r_ij . e_g|| < R_bin/2
// (0.05) and |r_ij . e_g'| < tube_radius (0.1) for both g' != g. R runs over k R_bin, k = 0..K_g,
// K_g R_bin <= min(R_max, L_g/2 - R_bin/2), R_max = 10. The sum over ordered pairs makes
// C_ab = C_ba. All 27 curves (g, a, b in x, y, z) with per-bin jackknife errors over blocks.
//
// Pair search: per direction, the particles (with the Lees–Edwards ghost layer) are sorted into
// columns of cross-section >= tube_radius^2 around the tube axis, so a snapshot costs O(N)
// (a few candidates per particle), never O(N^2). Snapshots are taken at samples, at most one per
// `snapshot_collisions_per_particle` collisions per particle.
//
// H5MD: /observables/corr with attributes R_bin, R_max, tube_radius, window_half_width,
// snapshot_collisions_per_particle, snapshots, components ("xx xy xz yx yy yz zx zy zz");
// per direction g in {x, y, z}: /observables/corr/<g>/{R [K+1], C [K+1, 9], C_error [K+1, 9],
// pairs [K+1]} (pairs = ordered pairs counted per snapshot, for the normalisation).
#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "edmd/observers/common.hpp"

namespace edmd {

struct CorrParams {
  double r_max = 10.0;
  double r_bin = 0.1;          // bin spacing; the window along the tube is |R - |r.e_g|| < r_bin/2
  double tube_radius = 0.1;    // |r.e_g'| < tube_radius for g' != g
  double snapshot_collisions_per_particle = 2.0;  // 0: every sample
};

class CorrObserver : public obs::BlockedObserver {
 public:
  explicit CorrObserver(const ObserverContext& ctx, const CorrParams& p = {});
  bool wants_samples() const override { return true; }
  void on_collision(const Collision& c) override {
    ++clock_.since;
    count_collision(c.t);
  }
  void on_sample(const Simulation& sim) override;
  void add_snapshot(double delta, std::span<const Particle> p);
  void write(io::H5Writer& w, const ScalarsObserver& scalars) const override;

  // Number of R points along direction g (K_g + 1) and R of point k.
  std::size_t points(int g) const noexcept { return npts_[g]; }
  double R(std::size_t k) const noexcept { return static_cast<double>(k) * p_.r_bin; }
  // C^(g)_ab at point k over the closed blocks (a, b in 0..2).
  Estimate C(int g, int a, int b, std::size_t k) const;
  // Ordered pairs counted at point k over all snapshots.
  double pairs(int g, std::size_t k) const;
  double snapshots() const;
  // Per direction g, the resolution of the longitudinal curve C^(g)_gg: value = its amplitude
  // (largest |C| for 1 <= R <= 4), error = its largest error for 0.5 <= R <= 4 (the range of the
  // paper's oscillations), so that error / value is the noise relative to the signal.
  std::vector<NamedEstimate> accuracy_estimates(const ScalarsObserver& scalars) const override;

 protected:
  void save_extra(ckpt::Writer& w, const std::string& prefix) const override { clock_.save(w, prefix); }
  void load_extra(const ckpt::Reader& r, const std::string& prefix) override { clock_.load(r, prefix); }

 private:
  std::size_t den_col(int g, std::size_t k) const noexcept { return offset_[g] + k; }
  std::size_t num_col(int g, int a, int b, std::size_t k) const noexcept {
    return offset_[g] + npts_[g] * (1 + 3 * a + b) + k;
  }
  CorrParams p_;
  std::array<std::size_t, 3> npts_{}, offset_{};
  double reach_ = 0.0;
  obs::SnapshotClock clock_;
  obs::GhostedSnapshot snap_;
  std::vector<std::uint32_t> col_, start_, order_;
};

}  // namespace edmd
