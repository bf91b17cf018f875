#include "edmd/observers/rdf.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <numbers>

#include "edmd/error.hpp"
#include "edmd/h5md_writer.hpp"
#include "edmd/simulation.hpp"

namespace edmd {

namespace {
// Linear index of cell (x, y, z) of an n[0] x n[1] x n[2] grid (non-negative coordinates),
// computed in std::size_t.
std::size_t cell_index(int x, int y, int z, const int (&n)[3]) {
  const auto nx = static_cast<std::size_t>(n[0]), ny = static_cast<std::size_t>(n[1]);
  return static_cast<std::size_t>(x) + nx * (static_cast<std::size_t>(y) + ny * static_cast<std::size_t>(z));
}
std::size_t count_bins(double lo, double hi, double w) {
  return hi > lo ? static_cast<std::size_t>(std::llround(std::ceil((hi - lo) / w - 1e-9))) : 0;
}
// The inner pair loop of a snapshot: cells [a0, a1) against [b0, b1) (the same cell if `same`,
// then only b > a), cell b's images shifted by (shx, shy). Kept free of captures so that the
// compiler holds everything in registers.
struct Scan {
  const double* __restrict x;
  const double* __restrict y;
  const double* __restrict z;
  const std::uint8_t* __restrict ghost;
  std::uint32_t* __restrict hist;
  const double* __restrict edges;
  double rmax2, rmin, rfine, inv_fine, inv_coarse, lx, ly;
  std::size_t nfine, nb;
  bool fold_x, fold_y;

  void run(std::uint32_t a0, std::uint32_t a1, std::uint32_t b0, std::uint32_t b1, double shx, double shy,
           bool same) const {
    for (std::uint32_t a = a0; a < a1; ++a) {
      const double xa = x[a] - shx, ya = y[a] - shy, za = z[a];
      const bool ga = ghost[a] != 0;
      for (std::uint32_t b = same ? a + 1 : b0; b < b1; ++b) {
        if (ga && ghost[b]) continue;  // ghost-ghost: a duplicate
        double dx = xa - x[b], dy = ya - y[b];
        const double dz = za - z[b];
        if (fold_x) dx -= lx * std::nearbyint(dx / lx);
        if (fold_y) dy -= ly * std::nearbyint(dy / ly);
        const double r2 = dx * dx + dy * dy + dz * dz;
        if (r2 < rmax2) add(std::sqrt(r2));
      }
    }
  }
  void add(double r) const {
    if (r < rmin) {
      ++hist[nb];
      return;
    }
    std::size_t k = r < rfine ? static_cast<std::size_t>((r - rmin) * inv_fine)
                              : nfine + static_cast<std::size_t>((r - rfine) * inv_coarse);
    if (k >= nb) k = nb - 1;
    // Round-off at an edge: keep the bin consistent with the stored edges.
    if (k > 0 && r < edges[k]) --k;
    if (k + 1 < nb && r >= edges[k + 1]) ++k;
    ++hist[k];
  }
};
}  // namespace

RdfObserver::RdfObserver(const ObserverContext& ctx, const RdfParams& p)
    : obs::BlockedObserver(ctx, 0), p_(p) {
  const auto& L = ctx.box.L;
  r_max_ = std::min({p.r_max, 0.5 * L[0], 0.5 * L[1], 0.5 * L[2]});
  if (!(p.r_min >= 0.0 && p.r_min < p.r_fine && p.fine_bin > 0.0 && p.coarse_bin > 0.0 && r_max_ > p.r_min))
    throw InputError(fmt::format("rdf: need 0 <= r_min < r_fine, r_min < r_max = {} and positive bin widths", r_max_));
  const double r_fine = std::min(p.r_fine, r_max_);
  nfine_ = count_bins(p.r_min, r_fine, p.fine_bin);
  for (std::size_t k = 0; k <= nfine_; ++k)
    edges_.push_back(std::min(r_fine, p.r_min + static_cast<double>(k) * p.fine_bin));
  const std::size_t ncoarse = count_bins(r_fine, r_max_, p.coarse_bin);
  for (std::size_t k = 1; k <= ncoarse; ++k)
    edges_.push_back(std::min(r_max_, r_fine + static_cast<double>(k) * p.coarse_bin));
  r_max_ = edges_.back();
  contact_bin_ = 0;
  while (contact_bin_ + 1 < bins() && edges_[contact_bin_] < 1.0 - 1e-9) ++contact_bin_;
  sums_ = BlockSums(kBins + bins());
}

void RdfObserver::on_sample(const Simulation& sim) {
  const double need = p_.snapshot_collisions_per_particle * 0.5 * static_cast<double>(ctx_.n);
  if (!clock_.any || static_cast<double>(clock_.since) >= need) {
    add_snapshot(sim.delta(), sim.records());  // pair statistics: any order
    clock_.since = 0;
    clock_.any = true;
  }
  count_sample();
}

void RdfObserver::add_snapshot(double delta, std::span<const Particle> p) {
  const Box& box = ctx_.box;
  const double rmax = r_max_, rmax2 = rmax * rmax;
  snap_.build(box, delta, p, rmax);
  const std::size_t ne = snap_.size(), np = snap_.n;

  // Grid: x, y periodic over the box; z over [-Lz/2, Lz/2 + r_max) (primary box and ghosts).
  const double w0 = std::max(1.0, rmax / 2.0);
  const double ext[3] = {box.L[0], box.L[1], box.L[2] + rmax};
  int n[3], m[3];
  double w[3];
  for (int d = 0; d < 3; ++d) {
    n[d] = std::max(1, static_cast<int>(ext[d] / w0));
    w[d] = ext[d] / n[d];
    m[d] = static_cast<int>(std::ceil(rmax / w[d]));
    if (d < 2 && n[d] < 2 * m[d] + 1) {  // too few cells for distinct periodic neighbours
      n[d] = 1;
      w[d] = ext[d];
      m[d] = 0;
    }
  }
  const double z0 = -0.5 * box.L[2];
  const std::size_t ncell = static_cast<std::size_t>(n[0]) * n[1] * n[2];
  cell_.resize(ne);
  start_.assign(ncell + 1, 0);
  for (std::size_t a = 0; a < ne; ++a) {
    const int ix = std::min(n[0] - 1, static_cast<int>(snap_.x[a] / w[0]));
    const int iy = std::min(n[1] - 1, static_cast<int>(snap_.y[a] / w[1]));
    const int iz = std::clamp(static_cast<int>((snap_.z[a] - z0) / w[2]), 0, n[2] - 1);
    cell_[a] = static_cast<std::uint32_t>(ix + n[0] * (iy + n[1] * iz));
    ++start_[cell_[a] + 1];
  }
  for (std::size_t c = 0; c < ncell; ++c) start_[c + 1] += start_[c];
  order_.resize(ne);
  {
    std::vector<std::uint32_t> fill(start_.begin(), start_.end() - 1);
    for (std::size_t a = 0; a < ne; ++a) order_[fill[cell_[a]]++] = static_cast<std::uint32_t>(a);
  }
  sx_.resize(ne);
  sy_.resize(ne);
  sz_.resize(ne);
  ghost_.resize(ne);
  for (std::size_t k = 0; k < ne; ++k) {
    const std::uint32_t a = order_[k];
    sx_[k] = snap_.x[a];
    sy_[k] = snap_.y[a];
    sz_[k] = snap_.z[a];
    ghost_[k] = a >= np ? 1 : 0;
  }
  // Half shell of neighbour offsets whose cells can hold a pair closer than r_max.
  struct Off {
    int x, y, z;
  };
  std::vector<Off> offs;
  for (int oz = -m[2]; oz <= m[2]; ++oz)
    for (int oy = -m[1]; oy <= m[1]; ++oy)
      for (int ox = -m[0]; ox <= m[0]; ++ox) {
        if (!(oz > 0 || (oz == 0 && (oy > 0 || (oy == 0 && ox > 0))))) continue;
        const double gx = std::max(0, std::abs(ox) - 1) * w[0], gy = std::max(0, std::abs(oy) - 1) * w[1],
                     gz = std::max(0, std::abs(oz) - 1) * w[2];
        if (gx * gx + gy * gy + gz * gz < rmax2) offs.push_back({ox, oy, oz});
      }

  const double lx = box.L[0], ly = box.L[1];
  const std::size_t nb = bins();
  ihist_.assign(nb + 1, 0);  // last entry: underflow
  Scan sc{sx_.data(), sy_.data(), sz_.data(), ghost_.data(), ihist_.data(), edges_.data(), rmax2, p_.r_min,
          edges_[nfine_], 1.0 / p_.fine_bin, 1.0 / p_.coarse_bin, lx, ly, nfine_, nb, n[0] == 1, n[1] == 1};
  auto scan = [&sc](std::uint32_t a0, std::uint32_t a1, std::uint32_t b0, std::uint32_t b1, double shx, double shy,
                    bool same) { sc.run(a0, a1, b0, b1, shx, shy, same); };
  for (int cz = 0; cz < n[2]; ++cz)
    for (int cy = 0; cy < n[1]; ++cy)
      for (int cx = 0; cx < n[0]; ++cx) {
        const std::size_t ca = cell_index(cx, cy, cz, n);
        const std::uint32_t a0 = start_[ca], a1 = start_[ca + 1];
        if (a0 == a1) continue;
        scan(a0, a1, a0, a1, 0.0, 0.0, true);
        for (const Off& o : offs) {
          const int bz = cz + o.z;
          if (bz < 0 || bz >= n[2]) continue;
          int by = cy + o.y, bx = cx + o.x;
          double shy = 0.0, shx = 0.0;
          if (by < 0) {
            by += n[1];
            shy = -ly;
          } else if (by >= n[1]) {
            by -= n[1];
            shy = ly;
          }
          if (bx < 0) {
            bx += n[0];
            shx = -lx;
          } else if (bx >= n[0]) {
            bx -= n[0];
            shx = lx;
          }
          const std::size_t cb = cell_index(bx, by, bz, n);
          // The image of cell cb at offset o lies at positions shifted by (shx, shy): compare
          // a with b + sh, i.e. (a - sh) with b.
          scan(a0, a1, start_[cb], start_[cb + 1], shx, shy, false);
        }
      }
  double* hist = &sums_[kBins];
  for (std::size_t k = 0; k < nb; ++k) hist[k] += static_cast<double>(ihist_[k]);
  count_sample();
  sums_[kSnapshots] += 1.0;
  sums_[kUnderflow] += static_cast<double>(ihist_[nb]);
}

std::vector<Estimate> RdfObserver::g() const {
  const auto nn = static_cast<double>(ctx_.n);
  const double pair_density = nn * (nn - 1.0) / (2.0 * ctx_.box.volume());
  std::vector<Estimate> out;
  for (std::size_t k = 0; k < bins(); ++k) {
    const double shell = 4.0 * std::numbers::pi / 3.0 * (std::pow(edges_[k + 1], 3) - std::pow(edges_[k], 3));
    out.push_back(obs::ratio(sums_, kBins + k, kSnapshots, 1.0 / (pair_density * shell)));
  }
  return out;
}

Estimate RdfObserver::contact_peak() const {
  const auto nn = static_cast<double>(ctx_.n);
  const double pair_density = nn * (nn - 1.0) / (2.0 * ctx_.box.volume());
  const std::size_t k = contact_bin_;
  const double shell = 4.0 * std::numbers::pi / 3.0 * (std::pow(edges_[k + 1], 3) - std::pow(edges_[k], 3));
  return obs::ratio(sums_, kBins + k, kSnapshots, 1.0 / (pair_density * shell));
}

double RdfObserver::snapshots() const { return sums_.totals()[kSnapshots]; }
double RdfObserver::underflow() const { return sums_.totals()[kUnderflow]; }
std::vector<double> RdfObserver::counts() const {
  const auto t = sums_.totals();
  return {t.begin() + kBins, t.end()};
}

std::vector<NamedEstimate> RdfObserver::accuracy_estimates(const ScalarsObserver& /*scalars*/) const {
  return {{"rdf_contact_peak", contact_peak(), "1", "g(r) in the first bin at r >= 1"}};
}

void RdfObserver::write(io::H5Writer& w, const ScalarsObserver& /*scalars*/) const {
  const std::string g = "/observables/rdf";
  w.create_group(g);
  w.set_attr(g, "description", std::string("direction-averaged radial distribution g(r) from snapshots, "
                                           "Lees-Edwards minimum images; per-bin jackknife errors"));
  w.set_attr(g, "unit", std::string("r in sigma; g dimensionless"));
  w.set_attr(g, "r_min", p_.r_min);
  w.set_attr(g, "r_fine", edges_[nfine_]);
  w.set_attr(g, "r_max", r_max_);
  w.set_attr(g, "fine_bin", p_.fine_bin);
  w.set_attr(g, "coarse_bin", p_.coarse_bin);
  w.set_attr(g, "snapshot_collisions_per_particle", p_.snapshot_collisions_per_particle);
  w.set_attr(g, "snapshots", snapshots());
  w.set_attr(g, "underflow", underflow());
  w.set_attr(g, "contact_bin", static_cast<std::int64_t>(contact_bin_));
  w.write(g + "/edges", edges_, {edges_.size()});
  std::vector<double> v, e, c;
  const auto tot = sums_.totals();
  const auto est = this->g();
  for (std::size_t k = 0; k < bins(); ++k) {
    v.push_back(est[k].value);
    e.push_back(est[k].error);
    c.push_back(tot[kBins + k]);
  }
  w.write(g + "/g", v, {v.size()});
  w.write(g + "/g_error", e, {e.size()});
  w.write(g + "/counts", c, {c.size()});
  obs::write_result(w, {"rdf_contact_peak", contact_peak(), "1",
                        fmt::format("g(r) in the first bin at r >= 1, [{:.6g}, {:.6g})", edges_[contact_bin_],
                                    edges_[contact_bin_ + 1])});
}

}  // namespace edmd
