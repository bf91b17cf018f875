#include "edmd/observers/common.hpp"

#include <cmath>
#include <fmt/format.h>
#include <limits>
#include <numbers>
#include <stdexcept>

#include "edmd/checkpoint.hpp"
#include "edmd/h5md_writer.hpp"
#include "edmd/simulation.hpp"

namespace edmd::obs {

BlockedObserver::BlockedObserver(const ObserverContext& ctx, std::size_t width)
    : ctx_(ctx), sums_(width), block_collisions_(ctx.block_collisions ? ctx.block_collisions : 1) {}

void BlockedObserver::close_block(double t) {
  before_close();
  sums_.close_block();
  block_end_.push_back(t);
  in_block_collisions_ = 0;
  in_block_samples_ = 0;
}

void BlockedObserver::save_state(ckpt::Writer& w, const std::string& prefix) const {
  sums_.save(w, prefix);
  w.put(prefix + "block_end", block_end_);
  w.value(prefix + "in_block_collisions", in_block_collisions_);
  w.value(prefix + "in_block_samples", in_block_samples_);
  save_extra(w, prefix);
}

void BlockedObserver::load_state(const ckpt::Reader& r, const std::string& prefix) {
  sums_.load(r, prefix);
  block_end_ = r.get<double>(prefix + "block_end");
  in_block_collisions_ = r.value<std::uint64_t>(prefix + "in_block_collisions");
  in_block_samples_ = r.value<std::uint64_t>(prefix + "in_block_samples");
  load_extra(r, prefix);
}

void SnapshotClock::save(ckpt::Writer& w, const std::string& prefix) const {
  w.value(prefix + "since_snapshot", since);
  w.value(prefix + "any_snapshot", static_cast<std::uint8_t>(any));
}

void SnapshotClock::load(const ckpt::Reader& r, const std::string& prefix) {
  since = r.value<std::uint64_t>(prefix + "since_snapshot");
  any = r.value<std::uint8_t>(prefix + "any_snapshot") != 0;
}

void BlockedObserver::finish(double t_end) {
  if (in_block_collisions_ > 0 || in_block_samples_ > 0) close_block(t_end);
}

BlockSums select_columns(const BlockSums& s, std::span<const std::size_t> cols) {
  BlockSums out(cols.size());
  const std::size_t nb = s.blocks();
  std::vector<double> raw;
  raw.reserve(nb * cols.size());
  for (std::size_t b = 0; b < nb; ++b)
    for (std::size_t c : cols) raw.push_back(s.block(b)[c]);
  out.restore(std::move(raw), std::vector<double>(cols.size(), 0.0));
  return out;
}

BlockSums concat(const BlockSums& a, const BlockSums& b) {
  const std::size_t nb = a.blocks();
  if (b.blocks() != nb)
    throw std::logic_error(fmt::format("observer blocks do not line up: {} against {} blocks", nb, b.blocks()));
  const std::size_t wa = a.width(), wb = b.width();
  BlockSums out(wa + wb);
  std::vector<double> raw;
  raw.reserve(nb * (wa + wb));
  for (std::size_t k = 0; k < nb; ++k) {
    raw.insert(raw.end(), a.block(k), a.block(k) + wa);
    raw.insert(raw.end(), b.block(k), b.block(k) + wb);
  }
  out.restore(std::move(raw), std::vector<double>(wa + wb, 0.0));
  return out;
}

Estimate ratio(const BlockSums& s, std::size_t num, std::size_t den, double scale) {
  const std::size_t cols[2] = {num, den};
  const BlockSums sub = select_columns(s, cols);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  return sub.estimate([scale, nan](const double* v) { return v[1] != 0.0 ? scale * v[0] / v[1] : nan; });
}

void write_result(io::H5Writer& w, const NamedEstimate& r) {
  const std::string path = "/results/" + r.name;
  w.write_scalar(path, r.estimate.value);
  w.set_attr(path, "error", r.estimate.error);
  w.set_attr(path, "batches", static_cast<std::int64_t>(r.estimate.batches));
  w.set_attr(path, "batch_autocorrelation", r.estimate.batch_autocorrelation);
  w.set_attr(path, "unit", r.unit);
  w.set_attr(path, "description", r.description);
}

double packing_fraction(const ObserverContext& ctx) {
  return static_cast<double>(ctx.n) * std::numbers::pi / 6.0 / ctx.box.volume();
}

double time_unit(const Box& box) { return box.shear_rate > 0.0 ? 1.0 / box.shear_rate : 1.0; }

void GhostedSnapshot::build(const Box& box, double delta, std::span<const Particle> p, double reach) {
  n = p.size();
  for (auto* v : {&x, &y, &z, &cx, &cy, &cz}) v->clear();
  origin.clear();
  const double lx = box.L[0], lz = box.L[2];
  auto push = [&](const Particle& a, std::uint32_t i, double px, double pz) {
    x.push_back(px);
    y.push_back(a.y);
    z.push_back(pz);
    cx.push_back(peculiar_vx(box, a));
    cy.push_back(a.vy);
    cz.push_back(a.vz);
    origin.push_back(i);
  };
  for (std::size_t i = 0; i < n; ++i) push(p[i], static_cast<std::uint32_t>(i), p[i].x, p[i].z);
  const double zcut = -0.5 * lz + reach;
  for (std::size_t i = 0; i < n; ++i)
    if (p[i].z < zcut) push(p[i], static_cast<std::uint32_t>(i), wrap_periodic(p[i].x + delta, lx), p[i].z + lz);
}

}  // namespace edmd::obs
