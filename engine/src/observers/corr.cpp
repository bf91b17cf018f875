#include "edmd/observers/corr.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>

#include "edmd/error.hpp"
#include "edmd/h5md_writer.hpp"
#include "edmd/simulation.hpp"

namespace edmd {

namespace {

// Linear index of column (a, b) of a grid with nx columns along a (non-negative coordinates),
// computed in std::size_t.
std::size_t cell_index(int a, int b, int nx) {
  return static_cast<std::size_t>(a) + static_cast<std::size_t>(nx) * static_cast<std::size_t>(b);
}
constexpr std::size_t kSnapshots = 0;
}

CorrObserver::CorrObserver(const ObserverContext& ctx, const CorrParams& p) : obs::BlockedObserver(ctx, 0), p_(p) {
  if (!(p.r_bin > 0.0 && p.tube_radius > 0.0 && p.r_max >= 0.0))
    throw InputError("corr: R_bin and the tube radius must be positive, R_max non-negative");
  std::size_t col = 1;
  double rz = 0.0;
  for (int g = 0; g < 3; ++g) {
    const double lim = std::min(p.r_max, 0.5 * ctx.box.L[g] - 0.5 * p.r_bin);
    const auto k = lim >= 0.0 ? static_cast<std::size_t>(std::floor(lim / p.r_bin + 1e-9)) : 0;
    npts_[g] = k + 1;
    offset_[g] = col;
    col += 10 * npts_[g];
    if (g == 2) rz = static_cast<double>(k) * p.r_bin + 0.5 * p.r_bin;
  }
  for (int d = 0; d < 3; ++d)
    if (ctx.box.L[d] < 3.0 * p.tube_radius) throw InputError("corr: box edge shorter than three tube radii");
  reach_ = std::min(std::max(rz, p.tube_radius), 0.5 * ctx.box.L[2]);
  sums_ = BlockSums(col);
}

void CorrObserver::on_sample(const Simulation& sim) {
  const double need = p_.snapshot_collisions_per_particle * 0.5 * static_cast<double>(ctx_.n);
  if (!clock_.any || static_cast<double>(clock_.since) >= need) {
    add_snapshot(sim.delta(), sim.records());  // pair statistics: any order
    clock_.since = 0;
    clock_.any = true;
  }
  count_sample();
}

void CorrObserver::add_snapshot(double delta, std::span<const Particle> p) {
  const Box& box = ctx_.box;
  snap_.build(box, delta, p, reach_);
  const std::size_t ne = snap_.size(), np = snap_.n;
  const std::vector<double>* pos[3] = {&snap_.x, &snap_.y, &snap_.z};
  const double rt = p_.tube_radius, bin = p_.r_bin;
  const double z0 = -0.5 * box.L[2];
  col_.resize(ne);
  order_.resize(ne);
  for (int g = 0; g < 3; ++g) {
    const int ta = g == 0 ? 1 : 0, tb = g == 2 ? 1 : 2;  // transverse dimensions, ta < tb
    const double lo[2] = {ta == 2 ? z0 : 0.0, tb == 2 ? z0 : 0.0};
    const double ext[2] = {box.L[ta] + (ta == 2 ? reach_ : 0.0), box.L[tb] + (tb == 2 ? reach_ : 0.0)};
    const bool per[2] = {ta != 2, tb != 2};
    int n[2];
    double w[2];
    for (int d = 0; d < 2; ++d) {
      n[d] = std::max(1, static_cast<int>(ext[d] / rt));
      w[d] = ext[d] / n[d];
    }
    const auto& A = *pos[ta];
    const auto& B = *pos[tb];
    const auto& G = *pos[g];
    const std::size_t ncol = static_cast<std::size_t>(n[0]) * n[1];
    start_.assign(ncol + 1, 0);
    for (std::size_t e = 0; e < ne; ++e) {
      const int ia = std::clamp(static_cast<int>((A[e] - lo[0]) / w[0]), 0, n[0] - 1);
      const int ib = std::clamp(static_cast<int>((B[e] - lo[1]) / w[1]), 0, n[1] - 1);
      col_[e] = static_cast<std::uint32_t>(ia + n[0] * ib);
      ++start_[col_[e] + 1];
    }
    for (std::size_t c = 0; c < ncol; ++c) start_[c + 1] += start_[c];
    {
      std::vector<std::uint32_t> fill(start_.begin(), start_.end() - 1);
      for (std::size_t e = 0; e < ne; ++e) order_[fill[col_[e]]++] = static_cast<std::uint32_t>(e);
    }
    const double la = box.L[ta], lb = box.L[tb], lg = box.L[g];
    const bool gper = g != 2;
    const std::size_t K = npts_[g];
    double* den = &sums_[den_col(g, 0)];
    double* num[3][3];
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) num[a][b] = &sums_[num_col(g, a, b, 0)];
    auto pair = [&](std::uint32_t i, std::uint32_t j) {
      if (i >= np && j >= np) return;  // ghost-ghost: a duplicate
      double da = A[i] - A[j], db = B[i] - B[j], dg = G[i] - G[j];
      if (per[0]) da -= la * std::nearbyint(da / la);
      if (per[1]) db -= lb * std::nearbyint(db / lb);
      if (!(std::abs(da) < rt && std::abs(db) < rt)) return;
      if (gper) dg -= lg * std::nearbyint(dg / lg);
      const auto k = static_cast<std::size_t>(std::floor(std::abs(dg) / bin + 0.5));
      if (k >= K) return;
      den[k] += 2.0;
      const double ci[3] = {snap_.cx[i], snap_.cy[i], snap_.cz[i]};
      const double cj[3] = {snap_.cx[j], snap_.cy[j], snap_.cz[j]};
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) num[a][b][k] += ci[a] * cj[b] + cj[a] * ci[b];
    };
    // Same column (j after i) and the half neighbourhood (+1, -1..1), (0, +1).
    static constexpr int kHalf[4][2] = {{1, -1}, {1, 0}, {1, 1}, {0, 1}};
    for (int ib = 0; ib < n[1]; ++ib)
      for (int ia = 0; ia < n[0]; ++ia) {
        const std::size_t c = cell_index(ia, ib, n[0]);
        const std::uint32_t a0 = start_[c], a1 = start_[c + 1];
        if (a0 == a1) continue;
        for (std::uint32_t s = a0; s < a1; ++s)
          for (std::uint32_t t = s + 1; t < a1; ++t) pair(order_[s], order_[t]);
        for (const auto& [oa, ob] : kHalf) {
          int ja = ia + oa, jb = ib + ob;
          if (ja < 0 || ja >= n[0]) {
            if (!per[0]) continue;
            ja += ja < 0 ? n[0] : -n[0];
          }
          if (jb < 0 || jb >= n[1]) {
            if (!per[1]) continue;
            jb += jb < 0 ? n[1] : -n[1];
          }
          const std::size_t cb = cell_index(ja, jb, n[0]);
          if (cb == c) continue;  // fewer than 2 columns along a periodic edge
          for (std::uint32_t s = a0; s < a1; ++s)
            for (std::uint32_t t = start_[cb]; t < start_[cb + 1]; ++t) pair(order_[s], order_[t]);
        }
      }
  }
  sums_[kSnapshots] += 1.0;
  count_sample();
}

Estimate CorrObserver::C(int g, int a, int b, std::size_t k) const {
  return obs::ratio(sums_, num_col(g, a, b, k), den_col(g, k));
}

std::vector<NamedEstimate> CorrObserver::accuracy_estimates(const ScalarsObserver& /*scalars*/) const {
  std::vector<NamedEstimate> r;
  for (int g = 0; g < 3; ++g) {
    double amplitude = 0.0, noise = 0.0;
    for (std::size_t k = 0; k < npts_[g]; ++k) {
      const double R = this->R(k);
      if (R < 0.5 - 1e-9 || R > 4.0 + 1e-9) continue;
      const Estimate c = C(g, g, g, k);
      if (std::isnan(c.value)) continue;  // no pairs at this R (inside contact)
      if (R >= 1.0 - 1e-9) amplitude = std::max(amplitude, std::abs(c.value));
      noise = std::isnan(c.error) ? c.error : std::max(noise, c.error);  // NaN: not yet estimable
      if (std::isnan(noise)) break;
    }
    r.push_back({std::string("corr_resolution_") + "xyz"[g], Estimate{amplitude, noise}, "sigma^2 gammadot^2",
                 "amplitude of C^(g)_gg for 1 <= R <= 4 (value) and its largest error for 0.5 <= R <= 4"});
  }
  return r;
}

double CorrObserver::pairs(int g, std::size_t k) const {
  double s = 0.0;
  for (std::size_t b = 0; b < sums_.blocks(); ++b) s += sums_.block(b)[den_col(g, k)];
  return s;
}

double CorrObserver::snapshots() const {
  double s = 0.0;
  for (std::size_t b = 0; b < sums_.blocks(); ++b) s += sums_.block(b)[kSnapshots];
  return s;
}

void CorrObserver::write(io::H5Writer& w, const ScalarsObserver& /*scalars*/) const {
  const std::string g0 = "/observables/corr";
  w.create_group(g0);
  w.set_attr(g0, "description",
             std::string("spatial velocity correlations C^(g)_ab(R) of peculiar velocities c - gammadot z e_x in a "
                         "tube along e_g: |R - |r.e_g|| < R_bin/2, |r.e_g'| < tube_radius; ordered pairs i != j"));
  w.set_attr(g0, "unit", std::string("R in sigma; C in sigma^2 gammadot^2"));
  w.set_attr(g0, "R_bin", p_.r_bin);
  w.set_attr(g0, "window_half_width", 0.5 * p_.r_bin);
  w.set_attr(g0, "tube_radius", p_.tube_radius);
  w.set_attr(g0, "R_max", p_.r_max);
  w.set_attr(g0, "snapshot_collisions_per_particle", p_.snapshot_collisions_per_particle);
  w.set_attr(g0, "snapshots", snapshots());
  w.set_attr(g0, "components", std::string("xx xy xz yx yy yz zx zy zz"));
  for (int g = 0; g < 3; ++g) {
    const std::string s = g0 + "/" + std::string(1, "xyz"[g]);
    const std::size_t K = npts_[g];
    std::vector<double> R(K), c(9 * K), e(9 * K), np(K);
    for (std::size_t k = 0; k < K; ++k) {
      R[k] = this->R(k);
      np[k] = pairs(g, k);
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) {
          const Estimate v = C(g, a, b, k);
          const std::size_t at = 9 * k + 3 * static_cast<std::size_t>(a) + static_cast<std::size_t>(b);
          c[at] = v.value;
          e[at] = v.error;
        }
    }
    w.write(s + "/R", R, {K});
    w.write(s + "/C", c, {K, 9});
    w.write(s + "/C_error", e, {K, 9});
    w.write(s + "/pairs", np, {K});
    w.set_attr(s, "R_max", R.back());
  }
}

}  // namespace edmd
