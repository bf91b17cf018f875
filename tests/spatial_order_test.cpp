// The Z-order permutation: exact keys, a sorted permutation, deterministic ties, and what the
// engine does with it (re-ordered memory seen from outside in the caller's order).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numeric>

#include "edmd/prepare.hpp"
#include "edmd/simulation.hpp"
#include "edmd/spatial_order.hpp"
#include "test_configs.hpp"

namespace edmd {
namespace {

const Box kBox{{20.0, 10.0, 40.0}, 0.0};

TEST(ZOrderKey, InterleavesCellBitsXThenYThenZ) {
  // z is shifted by Lz/2 = 20 so that the bottom of the box is cell 0.
  EXPECT_EQ(z_order_key(kBox, 0.5, 0.5, -19.5), 0u);
  EXPECT_EQ(z_order_key(kBox, 0.5, 0.5, -18.5), 1u);  // z cell 1: the lowest bit
  EXPECT_EQ(z_order_key(kBox, 0.5, 1.5, -19.5), 2u);  // y cell 1
  EXPECT_EQ(z_order_key(kBox, 1.5, 0.5, -19.5), 4u);  // x cell 1
  EXPECT_EQ(z_order_key(kBox, 2.5, 0.5, -19.5), 32u);  // x cell 2: bit 1 of x, three places up
  EXPECT_EQ(z_order_key(kBox, 3.5, 3.5, -16.5), 63u);  // cells (3, 3, 3)
}

TEST(ZOrderKey, ClampsPositionsOutsideTheBoxAndNaN) {
  EXPECT_EQ(z_order_key(kBox, -0.25, 0.5, -19.5), z_order_key(kBox, 0.5, 0.5, -19.5));
  EXPECT_EQ(z_order_key(kBox, std::numeric_limits<double>::quiet_NaN(), 0.5, -19.5), 0u);
  const std::uint64_t far = z_order_key(kBox, 1e300, 0.5, -19.5);
  EXPECT_EQ(far, z_order_key(kBox, 2097151.5, 0.5, -19.5));  // the largest 21-bit cell
}

TEST(ZOrder, IsAPermutationSortedByKeyWithTiesInIndexOrder) {
  Rng rng(11);
  const Box box = test::cubic_box(500, 0.3, 0.0);
  auto p = test::random_insertion(box, 500, rng);
  // Duplicates in one cell, so that ties occur.
  p[17] = p[3];
  p[400] = p[3];
  const auto order = z_order(box, p);
  ASSERT_EQ(order.size(), p.size());
  std::vector<std::uint32_t> sorted(order);
  std::sort(sorted.begin(), sorted.end());
  std::vector<std::uint32_t> iota(p.size());
  std::iota(iota.begin(), iota.end(), 0u);
  EXPECT_EQ(sorted, iota);
  auto key = [&](std::uint32_t k) { return z_order_key(box, p[k].x, p[k].y, p[k].z); };
  for (std::size_t k = 1; k < order.size(); ++k) {
    const std::uint64_t a = key(order[k - 1]), b = key(order[k]);
    ASSERT_LE(a, b) << "place " << k;
    if (a == b) {
      EXPECT_LT(order[k - 1], order[k]) << "tie at place " << k;
    }
  }
  const auto at = [&](std::uint32_t i) { return std::find(order.begin(), order.end(), i) - order.begin(); };
  EXPECT_LT(at(3), at(17));
  EXPECT_LT(at(17), at(400));
}

// A re-ordered engine shows the caller's order: particles(), collision records and cells()
// name the caller's indices; records() is the memory order, a permutation of particles().
TEST(Reordering, OutsideViewsKeepTheCallersIndices) {
  Rng rng(5);
  const Box box{{12.0, 10.0, 14.0}, 1.0};
  auto p = compress_lubachevsky_stillinger(box, particle_count(box, 0.35), rng, 0.05, nullptr);
  impose_shear_flow(box, p, 1.0, rng);
  std::shuffle(p.begin(), p.end(), rng.engine());
  Simulation sim(box, p, DynamicsParams{.restitution = 0.9}, 0.0, 0.0);
  EXPECT_FALSE(sim.reordered());  // small N: automatic re-ordering is off
  sim.set_tuning(EngineTuning{.sort_every = 2.0});
  ASSERT_TRUE(sim.reordered());
  // Right after the re-ordering the records are the (unadvanced) caller's particles.
  for (std::uint32_t k = 0; k < sim.size(); ++k) {
    const Particle& r = sim.records()[k];
    const Particle& q = p[sim.caller_index(k)];
    EXPECT_EQ(r.x, q.x);
    EXPECT_EQ(r.vz, q.vz);
  }
  const std::uint64_t before = sim.reorderings();
  sim.run(StopCondition{.collisions = 10 * sim.size()});
  // 20 collisions per particle, re-ordered every 2: after N, 2N, ... 9N collisions (at 10N the run stops).
  EXPECT_EQ(sim.reorderings() - before, 9u);
  sim.synchronise();
  const auto& view = sim.particles();
  for (std::uint32_t k = 0; k < sim.size(); ++k) {
    const Particle& r = sim.records()[k];
    const Particle& q = view[sim.caller_index(k)];
    ASSERT_EQ(r.x, q.x);
    ASSERT_EQ(r.y, q.y);
    ASSERT_EQ(r.vx, q.vx);
  }
  // cells(): every caller index once, in the cell of its own position.
  const CellList& cl = sim.cells();
  std::vector<int> seen(sim.size(), 0);
  for (std::uint32_t c = 0; c < static_cast<std::uint32_t>(cl.ncells()); ++c)
    for (int q = 0; q < cl.count(c); ++q) {
      const std::uint32_t i = cl.members(c)[q];
      ++seen[i];
      double x = view[i].x, y = view[i].y, z = view[i].z, vx = view[i].vx;
      wrap_into_box(box, sim.delta(), x, y, z, vx);
      EXPECT_EQ(cl.cell_of(x, y, z), c) << "particle " << i;
    }
  EXPECT_EQ(std::count(seen.begin(), seen.end(), 1), static_cast<std::ptrdiff_t>(sim.size()));
  // mutable_particles(): the caller's order again, memory and all.
  const std::vector<Particle> kept = sim.particles();
  auto& m = sim.mutable_particles();
  EXPECT_FALSE(sim.reordered());
  for (std::uint32_t i = 0; i < sim.size(); ++i) {
    ASSERT_EQ(m[i].x, kept[i].x);
    ASSERT_EQ(m[i].vy, kept[i].vy);
  }
}

// A re-ordering relabels the state and nothing else: the same collisions (named by the caller's
// indices) at bit-identical times with bit-identical momentum transfers, and the same final
// state, as a run that never re-orders. Unsheared: no two events of different pairs fall at
// exactly the same time, so even the calendar's order of ties cannot differ.
struct Trace : Observer {
  std::vector<std::array<double, 6>> ev;
  void on_collision(const Collision& c) override {
    const auto lo = static_cast<double>(std::min(c.i, c.j)), hi = static_cast<double>(std::max(c.i, c.j));
    const double s = c.i < c.j ? 1.0 : -1.0;  // dp is i's: the same pair from the other side flips it
    ev.push_back({lo, hi, c.t, s * c.dp[0], s * c.dp[1], s * c.dp[2]});
  }
};

void expect_same_run_reordered(const Box& box, double nu, double e, double every) {
  Rng rng(21);
  auto p = compress_lubachevsky_stillinger(box, particle_count(box, nu), rng, 0.05, nullptr);
  impose_shear_flow(box, p, 1.0, rng);
  std::shuffle(p.begin(), p.end(), rng.engine());
  Simulation plain(box, p, DynamicsParams{.restitution = e});
  Simulation sorted(box, p, DynamicsParams{.restitution = e});
  plain.set_tuning(EngineTuning{.sort_every = -1});
  sorted.set_tuning(EngineTuning{.sort_every = every});
  // set_tuning re-sorted `sorted` before its rebuild; from here on both must agree bit for bit.
  Trace a, b;
  plain.add_collision_observer(&a);
  sorted.add_collision_observer(&b);
  const std::uint64_t n = plain.size();
  plain.run(StopCondition{.collisions = 40 * n});
  sorted.run(StopCondition{.collisions = 40 * n});
  EXPECT_GE(sorted.reorderings(), static_cast<std::uint64_t>(80.0 / every));
  ASSERT_EQ(a.ev.size(), b.ev.size());
  for (std::size_t k = 0; k < a.ev.size(); ++k) ASSERT_EQ(a.ev[k], b.ev[k]) << "collision " << k;
  const auto& pa = plain.particles();
  const auto& pb = sorted.particles();
  for (std::uint32_t i = 0; i < plain.size(); ++i) {
    ASSERT_EQ(pa[i].x, pb[i].x) << i;
    ASSERT_EQ(pa[i].vz, pb[i].vz) << i;
    ASSERT_EQ(pa[i].ncoll, pb[i].ncoll) << i;
  }
  EXPECT_EQ(plain.counts().list_rebuilds, sorted.counts().list_rebuilds);
  EXPECT_EQ(plain.counts().stale, sorted.counts().stale);
  if (box.shear_rate != 0.0) {
    // Lists that expire together at frame boundaries (events at exactly the same time) and
    // re-basings of the sheared frame happened in between.
    EXPECT_GT(sorted.counts().list_expiries, 0u);
    EXPECT_GT(sorted.counts().window_shifts, 0u);
    EXPECT_GT(sorted.counts().boundary_crossings, 0u);
  }
}

TEST(Reordering, ChangesNoEventUnsheared) { expect_same_run_reordered(Box{{12.0, 10.0, 14.0}, 0.0}, 0.40, 0.9, 2.0); }
TEST(Reordering, ChangesNoEventSheared) { expect_same_run_reordered(Box{{12.0, 10.0, 14.0}, 1.0}, 0.40, 0.9, 2.0); }

}  // namespace
}  // namespace edmd
