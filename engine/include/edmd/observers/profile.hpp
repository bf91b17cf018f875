#pragma once
// `profile`: flow profiles along the gradient direction z and the uniformity verdict.
//
// In `slabs` equal slabs of z (20 over Lz), time-averaged over snapshots:
//   nu_s              packing fraction (pi/6) <N_s> / V_s
//   ux_s              <c_x> (lab frame, includes the mean flow)
//   ux_minus_shear_s  <c_x - gammadot z> (zero for the imposed linear profile)
//   T_s               (1/3) (<|c~|^2> - |<c~>|^2), c~ = c - gammadot z e_x: the temperature
//                     relative to the slab's own mean flow
// each with its jackknife error over the production blocks. Long-wave modes along z are also
// recorded per snapshot, as rms amplitudes over the snapshots,
//   mode_density(m)  = sqrt<|sum_i exp(i k_m z_i)|^2> / N           (a/2 for n(z) = n (1 + a cos k_m z))
//   mode_velocity(m) = sqrt<|sum_i c~_x,i exp(i k_m z_i)|^2> / N     (b/2 for u_x - gammadot z = b cos k_m z)
// with k_m = 2 pi m / Lz, m = 1..3: they catch a band or cluster even when it wanders, which the
// time-averaged profile would average out.
//
// Verdict (stored in /results):
//   uniformity_nu   = max_s |nu_s - nu| / err_s,   uniformity_ux = max_s |ux_minus_shear_s| / err_s,
//   uniformity_mode_density = max_m mode_density(m),
//   uniformity_mode_velocity = max_m mode_velocity(m) / (gammadot Lz)   (0 unsheared),
//   uniformity_nu_relative = max_s |nu_s - nu| / nu, uniformity_ux_relative = max_s |ux_minus_shear_s| / (gammadot Lz),
//   uniform = 0 if some slab deviates both by more than max_deviation (5) errors and by more than
//             the effect-size floor min_relative_nu (0.02) resp. min_relative_ux (0.01; no floor
//             unsheared), or a mode amplitude exceeds max_mode_density (0.05: a 10% density
//             modulation) or max_mode_velocity (0.02), or there are fewer than 2 blocks; else 1.
// The floors matter in long runs: a 20 x 10 x 40 box at nu = 0.55, e = 0.92 keeps a resolved,
// persistent sinusoidal deviation of u_x - gammadot z of +-0.16 (0.4% of gammadot Lz, a 2.5%
// modulation of the local shear rate) that is many errors away from zero but no shear band.
// err_s is the jackknife error inflated by sqrt((1 + rho)/(1 - rho)), rho the mean lag-1
// autocorrelation of the slab values between blocks (clamped to [0, 0.9]), so that correlated
// blocks do not make a uniform state look banded. The thresholds are attributes of
// /results/uniform.
//
// H5MD: /observables/profile with attributes slabs, snapshots, shear_rate, nu, max_deviation,
// min_relative_nu, min_relative_ux, max_mode_density, max_mode_velocity, error_inflation_nu, error_inflation_ux; datasets z, nu,
// nu_error, ux, ux_error, ux_minus_shear, ux_minus_shear_error, T, T_error [slabs],
// mode_density, mode_velocity [3]. Cost: O(N) per snapshot, at most one snapshot per collision per
// particle by default (taken at samples).
#include <cstdint>
#include <span>
#include <vector>

#include "edmd/observers/common.hpp"

namespace edmd {

struct ProfileParams {
  std::size_t slabs = 20;
  double snapshot_collisions_per_particle = 1.0;  // 0: every sample
  double max_deviation = 5.0;                     // verdict threshold on uniformity_nu/ux (errors)
  double min_relative_nu = 0.02;                  // effect-size floor: |nu_s - nu| / nu
  double min_relative_ux = 0.01;                  // effect-size floor: |u_x - gammadot z| / (gammadot Lz)
  double max_mode_density = 0.05;                 // verdict threshold on uniformity_mode_density
  double max_mode_velocity = 0.02;                // verdict threshold on uniformity_mode_velocity
};

class ProfileObserver : public obs::BlockedObserver {
 public:
  static constexpr int kModes = 3;
  explicit ProfileObserver(const ObserverContext& ctx, const ProfileParams& p = {});
  bool wants_samples() const override { return true; }
  void on_collision(const Collision& c) override {
    ++clock_.since;
    count_collision(c.t);
  }
  void on_sample(const Simulation& sim) override;
  void add_snapshot(std::span<const Particle> p);
  void write(io::H5Writer& w, const ScalarsObserver& scalars) const override;

  struct Profiles {
    std::vector<double> z, nu, nu_err, ux, ux_err, du, du_err, T, T_err;
    std::vector<double> mode_density, mode_velocity;
    double inflation_nu = 1.0, inflation_ux = 1.0;
    double uniformity_nu = 0.0, uniformity_ux = 0.0, uniformity_mode_density = 0.0, uniformity_mode_velocity = 0.0;
    double uniformity_nu_relative = 0.0, uniformity_ux_relative = 0.0;
    bool uniform = false;
    std::size_t batches = 0;
  };
  Profiles profiles() const;  // over the closed blocks
  std::vector<NamedEstimate> results() const;

 protected:
  void save_extra(ckpt::Writer& w, const std::string& prefix) const override { clock_.save(w, prefix); }
  void load_extra(const ckpt::Reader& r, const std::string& prefix) override { clock_.load(r, prefix); }

 private:
  enum : std::size_t { kSnapshots, kModeRho, kModeU = kModeRho + kModes, kSlabs = kModeU + kModes };
  enum : std::size_t { kCount, kSumCx, kSumCy, kSumCz, kSumC2, kSumZ, kPerSlab };
  static std::size_t col(std::size_t s, std::size_t q) noexcept { return kSlabs + kPerSlab * s + q; }
  ProfileParams p_;
  obs::SnapshotClock clock_;
};

}  // namespace edmd
