#include "edmd/observers/profile.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <limits>
#include <numbers>

#include "edmd/error.hpp"
#include "edmd/h5md_writer.hpp"
#include "edmd/simulation.hpp"

namespace edmd {

ProfileObserver::ProfileObserver(const ObserverContext& ctx, const ProfileParams& p)
    : obs::BlockedObserver(ctx, 0), p_(p) {
  if (p.slabs < 2) throw InputError("profile: need at least 2 slabs");
  sums_ = BlockSums(kSlabs + kPerSlab * p.slabs);
}

void ProfileObserver::on_sample(const Simulation& sim) {
  const double need = p_.snapshot_collisions_per_particle * 0.5 * static_cast<double>(ctx_.n);
  if (!clock_.any || static_cast<double>(clock_.since) >= need) {
    add_snapshot(sim.records());  // slab sums: any order
    clock_.since = 0;
    clock_.any = true;
  }
  count_sample();
}

void ProfileObserver::add_snapshot(std::span<const Particle> p) {
  const Box& box = ctx_.box;
  const double lz = box.L[2], z0 = -0.5 * lz;
  const auto ns = static_cast<int>(p_.slabs);
  const double inv_w = static_cast<double>(ns) / lz;
  // Fourier sums in real arithmetic: std::complex products invite the vectoriser to fuse
  // multiply-adds (vfmaddsub) even under -ffp-contract=off, and every build must give the same bits.
  double rho_re[kModes] = {}, rho_im[kModes] = {}, u_re[kModes] = {}, u_im[kModes] = {};
  const double k1 = 2.0 * std::numbers::pi / lz;
  for (const Particle& a : p) {
    const double cx = peculiar_vx(box, a);
    const int s = std::clamp(static_cast<int>((a.z - z0) * inv_w), 0, ns - 1);
    double* row = &sums_[col(static_cast<std::size_t>(s), 0)];
    row[kCount] += 1.0;
    row[kSumCx] += cx;
    row[kSumCy] += a.vy;
    row[kSumCz] += a.vz;
    row[kSumC2] += cx * cx + a.vy * a.vy + a.vz * a.vz;
    row[kSumZ] += a.z;
    const double c1 = std::cos(k1 * a.z), s1 = std::sin(k1 * a.z);
    double er = c1, ei = s1;  // exp(i (m + 1) k1 z)
    for (int m = 0; m < kModes; ++m) {
      rho_re[m] += er;
      rho_im[m] += ei;
      u_re[m] += cx * er;
      u_im[m] += cx * ei;
      const double nr = er * c1 - ei * s1, ni = er * s1 + ei * c1;
      er = nr;
      ei = ni;
    }
  }
  const auto n = static_cast<double>(p.size());
  sums_[kSnapshots] += 1.0;
  count_sample();
  for (int m = 0; m < kModes; ++m) {
    sums_[kModeRho + m] += (rho_re[m] * rho_re[m] + rho_im[m] * rho_im[m]) / (n * n);
    sums_[kModeU + m] += (u_re[m] * u_re[m] + u_im[m] * u_im[m]) / (n * n);
  }
}

namespace {
// Mean lag-1 autocorrelation of per-block values, clamped, as an error inflation factor.
double inflation(const std::vector<double>& rhos) {
  double m = 0.0;
  std::size_t k = 0;
  for (double r : rhos)
    if (std::isfinite(r)) {
      m += r;
      ++k;
    }
  m = k ? std::clamp(m / static_cast<double>(k), 0.0, 0.9) : 0.0;
  return std::sqrt((1.0 + m) / (1.0 - m));
}
double deviation(double d, double err) {
  if (d == 0.0) return 0.0;
  if (!(err > 0.0)) return std::numeric_limits<double>::infinity();
  return std::abs(d) / err;
}
}  // namespace

ProfileObserver::Profiles ProfileObserver::profiles() const {
  Profiles r;
  const Box& box = ctx_.box;
  const std::size_t ns = p_.slabs;
  const double lz = box.L[2], w = lz / static_cast<double>(ns);
  const double vslab = box.L[0] * box.L[1] * w;
  const double nu = obs::packing_fraction(ctx_);
  const double rate = box.shear_rate;
  r.batches = sums_.blocks();
  std::vector<double> rho_nu, rho_ux;
  for (std::size_t s = 0; s < ns; ++s) {
    r.z.push_back(-0.5 * lz + (static_cast<double>(s) + 0.5) * w);
    const Estimate en = obs::ratio(sums_, col(s, kCount), kSnapshots, std::numbers::pi / 6.0 / vslab);
    const Estimate ed = obs::ratio(sums_, col(s, kSumCx), col(s, kCount));
    const std::size_t cu[3] = {col(s, kSumCx), col(s, kSumZ), col(s, kCount)};
    const Estimate eu = obs::select_columns(sums_, cu).estimate([rate](const double* v) {
      return v[2] > 0.0 ? (v[0] + rate * v[1]) / v[2] : std::numeric_limits<double>::quiet_NaN();
    });
    const std::size_t ct[5] = {col(s, kSumCx), col(s, kSumCy), col(s, kSumCz), col(s, kSumC2), col(s, kCount)};
    const Estimate et = obs::select_columns(sums_, ct).estimate([](const double* v) {
      if (!(v[4] > 0.0)) return std::numeric_limits<double>::quiet_NaN();
      const double m = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]) / (v[4] * v[4]);
      return (v[3] / v[4] - m) / 3.0;
    });
    r.nu.push_back(en.value);
    r.nu_err.push_back(en.error);
    r.du.push_back(ed.value);
    r.du_err.push_back(ed.error);
    r.ux.push_back(eu.value);
    r.ux_err.push_back(eu.error);
    r.T.push_back(et.value);
    r.T_err.push_back(et.error);
    rho_nu.push_back(en.batch_autocorrelation);
    rho_ux.push_back(ed.batch_autocorrelation);
  }
  const auto tot = sums_.totals();
  const double snaps = tot[kSnapshots];
  for (int m = 0; m < kModes; ++m) {
    r.mode_density.push_back(snaps > 0.0 ? std::sqrt(tot[kModeRho + m] / snaps) : 0.0);
    r.mode_velocity.push_back(snaps > 0.0 ? std::sqrt(tot[kModeU + m] / snaps) : 0.0);
  }
  r.inflation_nu = inflation(rho_nu);
  r.inflation_ux = inflation(rho_ux);
  const double vscale = rate * lz;  // velocity difference across the box
  // A slab is deviant when its deviation is both significant (> max_deviation errors) and
  // larger than the effect-size floor; the floors keep weak but resolved structure of a long run
  // (a few % modulation of the local shear rate) from counting as a band.
  bool deviant = false;
  for (std::size_t s = 0; s < ns; ++s) {
    const double snu = deviation(r.nu[s] - nu, r.nu_err[s] * r.inflation_nu);
    const double sux = deviation(r.du[s], r.du_err[s] * r.inflation_ux);
    const double anu = std::abs(r.nu[s] - nu) / nu;
    const double aux = vscale > 0.0 ? std::abs(r.du[s]) / vscale : 0.0;
    r.uniformity_nu = std::max(r.uniformity_nu, snu);
    r.uniformity_ux = std::max(r.uniformity_ux, sux);
    r.uniformity_nu_relative = std::max(r.uniformity_nu_relative, anu);
    r.uniformity_ux_relative = std::max(r.uniformity_ux_relative, aux);
    if (snu > p_.max_deviation && anu > p_.min_relative_nu) deviant = true;
    if (sux > p_.max_deviation && (vscale > 0.0 ? aux > p_.min_relative_ux : std::abs(r.du[s]) > 0.0)) deviant = true;
    if (!std::isfinite(r.nu[s]) || !std::isfinite(r.du[s])) deviant = true;  // an empty slab
  }
  for (int m = 0; m < kModes; ++m) {
    r.uniformity_mode_density = std::max(r.uniformity_mode_density, r.mode_density[m]);
    if (vscale > 0.0) r.uniformity_mode_velocity = std::max(r.uniformity_mode_velocity, r.mode_velocity[m] / vscale);
  }
  r.uniform = r.batches >= 2 && !deviant && r.uniformity_mode_density <= p_.max_mode_density &&
              r.uniformity_mode_velocity <= p_.max_mode_velocity;
  return r;
}

std::vector<NamedEstimate> ProfileObserver::results() const {
  const Profiles pr = profiles();
  auto est = [&](double v) {
    Estimate e;
    e.value = v;
    e.error = 0.0;
    e.batches = pr.batches;
    return e;
  };
  std::vector<NamedEstimate> r;
  r.push_back({"uniformity_nu", est(pr.uniformity_nu), "1",
               "max over z slabs of |nu_slab - nu| / error (error inflated for block correlation)"});
  r.push_back({"uniformity_ux", est(pr.uniformity_ux), "1",
               "max over z slabs of |<c_x - gammadot z>_slab| / error (error inflated for block correlation)"});
  r.push_back({"uniformity_mode_density", est(pr.uniformity_mode_density), "1",
               "max over m = 1..3 of the rms density modulation sqrt<|sum_i exp(i k_m z_i)|^2> / N along z"});
  r.push_back({"uniformity_mode_velocity", est(pr.uniformity_mode_velocity), "1",
               "max over m = 1..3 of the rms modulation sqrt<|sum_i c~_x,i exp(i k_m z_i)|^2> / N of u_x - gammadot z "
               "along z, over gammadot Lz (0 unsheared)"});
  r.push_back({"uniformity_nu_relative", est(pr.uniformity_nu_relative), "1",
               "max over z slabs of |nu_slab - nu| / nu"});
  r.push_back({"uniformity_ux_relative", est(pr.uniformity_ux_relative), "1",
               "max over z slabs of |<c_x - gammadot z>_slab| / (gammadot Lz) (0 unsheared)"});
  r.push_back({"uniform", est(pr.uniform ? 1.0 : 0.0), "1",
               fmt::format("0 if a slab deviates by more than {0} errors and by more than {1} (relative nu) or {2} "
                           "(u_x - gammadot z over gammadot Lz), or uniformity_mode_density > {3}, or "
                           "uniformity_mode_velocity > {4}, or fewer than 2 blocks; else 1",
                           p_.max_deviation, p_.min_relative_nu, p_.min_relative_ux, p_.max_mode_density,
                           p_.max_mode_velocity)});
  return r;
}

void ProfileObserver::write(io::H5Writer& w, const ScalarsObserver& /*scalars*/) const {
  const Profiles pr = profiles();
  const std::string g = "/observables/profile";
  w.create_group(g);
  w.set_attr(g, "description", std::string("profiles along z in equal slabs: packing fraction, mean c_x, mean c_x - "
                                           "gammadot z, temperature relative to the slab's mean flow"));
  w.set_attr(g, "unit", std::string("z in sigma; u in sigma gammadot; T in m sigma^2 gammadot^2"));
  w.set_attr(g, "slabs", static_cast<std::int64_t>(p_.slabs));
  w.set_attr(g, "snapshot_collisions_per_particle", p_.snapshot_collisions_per_particle);
  w.set_attr(g, "snapshots", sums_.totals()[kSnapshots]);
  w.set_attr(g, "shear_rate", ctx_.box.shear_rate);
  w.set_attr(g, "nu", obs::packing_fraction(ctx_));
  w.set_attr(g, "max_deviation", p_.max_deviation);
  w.set_attr(g, "min_relative_nu", p_.min_relative_nu);
  w.set_attr(g, "min_relative_ux", p_.min_relative_ux);
  w.set_attr(g, "max_mode_density", p_.max_mode_density);
  w.set_attr(g, "max_mode_velocity", p_.max_mode_velocity);
  w.set_attr(g, "error_inflation_nu", pr.inflation_nu);
  w.set_attr(g, "error_inflation_ux", pr.inflation_ux);
  const std::size_t ns = p_.slabs;
  w.write(g + "/z", pr.z, {ns});
  w.write(g + "/nu", pr.nu, {ns});
  w.write(g + "/nu_error", pr.nu_err, {ns});
  w.write(g + "/ux", pr.ux, {ns});
  w.write(g + "/ux_error", pr.ux_err, {ns});
  w.write(g + "/ux_minus_shear", pr.du, {ns});
  w.write(g + "/ux_minus_shear_error", pr.du_err, {ns});
  w.write(g + "/T", pr.T, {ns});
  w.write(g + "/T_error", pr.T_err, {ns});
  w.write(g + "/mode_density", pr.mode_density, {pr.mode_density.size()});
  w.write(g + "/mode_velocity", pr.mode_velocity, {pr.mode_velocity.size()});
  for (const auto& r : results()) {
    obs::write_result(w, r);
    if (r.name == "uniform") {
      w.set_attr("/results/uniform", "max_deviation", p_.max_deviation);
      w.set_attr("/results/uniform", "min_relative_nu", p_.min_relative_nu);
      w.set_attr("/results/uniform", "min_relative_ux", p_.min_relative_ux);
      w.set_attr("/results/uniform", "max_mode_density", p_.max_mode_density);
      w.set_attr("/results/uniform", "max_mode_velocity", p_.max_mode_velocity);
    }
  }
}

}  // namespace edmd
