// The neighbour-list structures on their own (NeighbourTable, CentreGrid, the pair kernel) and
// the engine-level guarantees that rest on them: determinism, stable indices, overlap tolerance,
// positions back in the box, and the cell list offered to observers.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <vector>

#include "edmd/checkpoint.hpp"
#include "edmd/error.hpp"
#include "edmd/list_kernel.hpp"
#include "edmd/neighbour_list.hpp"
#include "edmd/pair_kernel.hpp"
#include "edmd/prepare.hpp"
#include "edmd/random.hpp"
#include "edmd/simulation.hpp"
#include "edmd/theory.hpp"
#include "test_configs.hpp"

namespace edmd {
namespace {

std::vector<std::uint32_t> list_of(const NeighbourTable& t, std::uint32_t i) {
  const std::uint32_t* b = t.block(i);
  return std::vector<std::uint32_t>(b + 1, b + 1 + t.count(i));
}

// compact() slides the blocks down in place: afterwards they must tile one range without a gap
// or an overlap, each holding its list, and no longer be fragmented.
void expect_compacted(const NeighbourTable& t) {
  EXPECT_FALSE(t.fragmented());
  std::vector<std::pair<const std::uint32_t*, std::uint32_t>> blocks;
  for (std::uint32_t q = 0; q < t.size(); ++q) {
    ASSERT_GE(t.capacity(q), t.count(q));
    blocks.emplace_back(t.block(q), t.capacity(q) + 1);
  }
  std::sort(blocks.begin(), blocks.end());
  for (std::size_t k = 1; k < blocks.size(); ++k)
    ASSERT_EQ(blocks[k].first, blocks[k - 1].first + blocks[k - 1].second) << "gap or overlap before block " << k;
}

TEST(NeighbourTable, PushRemoveGrowCompactAgainstAModel) {
  const std::size_t n = 300;
  NeighbourTable t;
  t.reset(n);
  std::vector<std::vector<std::uint32_t>> model(n);
  Rng rng(1);
  int compactions = 0;
  for (int step = 0; step < 200000; ++step) {
    const auto i = static_cast<std::uint32_t>(rng.uniform() * n);
    const auto j = static_cast<std::uint32_t>(rng.uniform() * n);
    auto& m = model[i];
    const double u = rng.uniform();
    if (u < 0.5 && m.size() < 60) {
      if (std::find(m.begin(), m.end(), j) == m.end()) {
        t.push(i, j);
        m.push_back(j);
      }
    } else if (u < 0.97) {
      t.remove(i, j);
      auto it = std::find(m.begin(), m.end(), j);
      if (it != m.end()) {
        *it = m.back();  // the same swap-with-last as the table
        m.pop_back();
      }
    } else if (u < 0.99) {
      t.clear(i, static_cast<std::uint32_t>(rng.uniform() * 30));
      m.clear();
    } else if (t.fragmented()) {
      t.compact();
      ++compactions;
      expect_compacted(t);
    }
    if (step % 997 == 0) {
      for (std::uint32_t q = 0; q < n; ++q) ASSERT_EQ(list_of(t, q), model[q]) << "particle " << q << " step " << step;
    }
  }
  EXPECT_GT(compactions, 10);  // the walk ran on many fragmented pools, not once
  t.compact();
  expect_compacted(t);
  for (std::uint32_t q = 0; q < n; ++q) ASSERT_EQ(list_of(t, q), model[q]);
  EXPECT_GE(t.max_capacity(), 40u);
}

TEST(NeighbourTable, CheckpointOfATableThatDoesNotTileThePoolIsRefused) {
  // compact() walks the blocks in place, so a loaded table must be a tiling of its pool: every
  // tampered variant of a valid checkpoint is refused with IoError, the valid one loads exactly.
  NeighbourTable t;
  t.reset(6);
  for (std::uint32_t i = 0; i < 6; ++i)
    for (std::uint32_t j = 0; j < 6; ++j)
      if (j != i && (i + j) % 2 == 1) t.push(i, j);
  t.clear(3, 20);  // a free block in the pool
  ckpt::Writer w0;
  t.save(w0, "nl/");
  const ckpt::Reader r0(w0.payload(), "valid");
  const auto pool = r0.get<std::uint32_t>("nl/pool");
  const auto head = r0.get<std::uint32_t>("nl/head");
  const auto fcount = r0.get<std::uint32_t>("nl/free_count");
  const auto fflat = r0.get<std::uint32_t>("nl/free");
  const auto live = r0.value<std::uint64_t>("nl/live");
  ASSERT_FALSE(fflat.empty());
  auto payload = [&](const std::vector<std::uint32_t>& p, const std::vector<std::uint32_t>& h, std::uint64_t l) {
    ckpt::Writer w;
    w.put("nl/pool", p);
    w.put("nl/head", h);
    w.value("nl/live", l);
    w.put("nl/free_count", fcount);
    w.put("nl/free", fflat);
    return w.payload();
  };
  NeighbourTable u;
  u.load(ckpt::Reader(payload(pool, head, live), "valid"), "nl/", 6);
  for (std::uint32_t q = 0; q < 6; ++q) EXPECT_EQ(list_of(u, q), list_of(t, q));
  auto refused = [&](const std::vector<std::uint32_t>& p, const std::vector<std::uint32_t>& h, std::uint64_t l) {
    NeighbourTable v;
    EXPECT_THROW(v.load(ckpt::Reader(payload(p, h, l), "tampered"), "nl/", 6), IoError);
  };
  {
    auto h = head;
    h[1] = h[0];  // two lists in one block
    refused(pool, h, live);
  }
  {
    auto h = head;
    h[0] += 1;  // a list starting inside a block
    refused(pool, h, live);
  }
  {
    auto p = pool;
    p[head[0] + 1] = 6;  // a neighbour that is no particle
    refused(p, head, live);
  }
  refused(pool, head, live + 2);  // words in use that the blocks do not hold
  {
    auto h = head;
    h[0] = fflat[0];  // a list in a free block
    refused(pool, h, live);
  }
  {
    // One list of 65535 entries in a block of capacity 65535 tiles its pool, but its header is
    // all ones, compact()'s mark of a free block: refused.
    std::vector<std::uint32_t> p(65536 + 17, 0u);
    p[0] = 0xFFFFFFFFu;
    ckpt::Writer w;
    w.put("nl/pool", p);
    w.put("nl/head", std::vector<std::uint32_t>{0u});
    w.value("nl/live", std::uint64_t{65536});
    w.put("nl/free_count", std::vector<std::uint32_t>{});
    w.put("nl/free", std::vector<std::uint32_t>{});
    NeighbourTable v;
    EXPECT_THROW(v.load(ckpt::Reader(w.payload(), "all-ones header"), "nl/", 1), IoError);
  }
  {
    // A list block of one word (capacity 0) followed by one of two words tiles its pool, but
    // compact() would park the first list's owner in the second block's header: refused.
    std::vector<std::uint32_t> p(3 + 17, 0u);
    p[1] = 1u << 16;
    ckpt::Writer w;
    w.put("nl/pool", p);
    w.put("nl/head", std::vector<std::uint32_t>{0u, 1u});
    w.value("nl/live", std::uint64_t{3});
    w.put("nl/free_count", std::vector<std::uint32_t>{});
    w.put("nl/free", std::vector<std::uint32_t>{});
    NeighbourTable v;
    EXPECT_THROW(v.load(ckpt::Reader(w.payload(), "one-word block"), "nl/", 2), IoError);
  }
}

TEST(NeighbourTable, RemoveOfAnAbsentNeighbourIsANoOp) {
  NeighbourTable t;
  t.reset(4);
  for (std::uint32_t j : {1u, 2u, 3u}) t.push(0, j);
  t.remove(0, 7);
  EXPECT_EQ(list_of(t, 0), (std::vector<std::uint32_t>{1, 2, 3}));
  t.remove(0, 1);
  EXPECT_EQ(list_of(t, 0), (std::vector<std::uint32_t>{3, 2}));
}

TEST(NeighbourTable, RelabelMovesListsToTheirNewOwnersAndRenamesEntriesInOrder) {
  // Lists of different lengths (some moved to larger blocks by pushes) under a permutation.
  NeighbourTable t;
  t.reset(6);
  const std::vector<std::vector<std::uint32_t>> lists = {
      {1, 2}, {0, 5, 4, 3}, {0}, {1, 4, 5, 0, 2, 1, 4, 5, 0, 2, 1, 4, 5, 0, 2, 3}, {}, {3, 1}};
  for (std::uint32_t i = 0; i < lists.size(); ++i)
    for (std::uint32_t j : lists[i]) t.push(i, j);
  const std::vector<std::uint32_t> from = {3, 0, 5, 1, 2, 4};  // new k is old from[k]
  std::vector<std::uint32_t> inv(from.size());
  for (std::uint32_t k = 0; k < from.size(); ++k) inv[from[k]] = k;
  t.relabel(from, inv);
  for (std::uint32_t k = 0; k < from.size(); ++k) {
    std::vector<std::uint32_t> want;
    for (std::uint32_t j : lists[from[k]]) want.push_back(inv[j]);
    EXPECT_EQ(list_of(t, k), want) << "new particle " << k;
  }
}

TEST(NeighbourTable, AListBeyondTheHeadersCapacityIsAnError) {
  // Count and capacity share a 32-bit header whose all-ones value marks free blocks in
  // compact(): capacity 65533 is the largest a block gets, a list that needs more is refused.
  NeighbourTable t;
  t.reset(2);
  t.clear(0, 65532);
  EXPECT_EQ(t.capacity(0), 65533u);
  EXPECT_THROW(t.clear(1, 65534), PhysicsError);
}

// Every centre that comes within reach of the query point at some time of the window, through
// any periodic or Lees–Edwards image, must be among the query's candidates.
// clustered: 40% of the centres in eight small clusters (cells whose chains run over one to
// many blocks, at every block size).
// yscale: the cells' y edge relative to x (the engine's large sheared grids are range-wide along y).
void check_grid_superset(const Box& box, double width, double reach, int trials, std::uint64_t seed,
                         bool clustered = false, std::uint32_t want_per_block = 0, double yscale = 1.0) {
  const std::size_t n = 400;
  CentreGrid g;
  g.reset(box, {width, yscale * width, 0.75 * width}, n);
  g.set_reach(reach);
  if (want_per_block != 0) ASSERT_EQ(g.per_block(), want_per_block);
  Rng rng(seed);
  std::vector<std::array<double, 3>> c(n);
  std::vector<std::uint32_t> cell(n);
  for (std::uint32_t i = 0; i < n; ++i) {
    c[i] = {rng.uniform() * box.L[0], rng.uniform() * box.L[1], (rng.uniform() - 0.5) * box.L[2]};
    if (clustered && i % 5 < 2) {
      // Eight clusters of 20 centres, cubes of edge 0.4 ... 2.5: cells of every chain length.
      const std::uint32_t k = (i / 5) % 8;
      const double a = 0.4 + 0.3 * k;
      c[i] = {(0.1 + 0.11 * k) * box.L[0] + a * (rng.uniform() - 0.5), (0.2 + 0.08 * k) * box.L[1] + a * (rng.uniform() - 0.5),
              (0.1 * k - 0.35) * box.L[2] + a * (rng.uniform() - 0.5)};
    }
    cell[i] = g.cell_of(c[i][0], c[i][1], c[i][2]);
    g.insert(cell[i], i);
  }
  // Move some centres around (remove + insert), as rebuilds do.
  for (int k = 0; k < 300; ++k) {
    const auto i = static_cast<std::uint32_t>(rng.uniform() * n);
    g.remove(cell[i], i);
    c[i] = {rng.uniform() * box.L[0], rng.uniform() * box.L[1], (rng.uniform() - 0.5) * box.L[2]};
    cell[i] = g.cell_of(c[i][0], c[i][1], c[i][2]);
    g.insert(cell[i], i);
  }
  std::vector<std::uint32_t> out, ref;
  for (int t = 0; t < trials; ++t) {
    const double q[3] = {rng.uniform() * box.L[0], rng.uniform() * box.L[1], (rng.uniform() - 0.5) * box.L[2]};
    // The Lees–Edwards shift of the frame (0 without shear) and a validity window.
    const double shift = box.shear_rate != 0.0 ? rng.uniform() * box.L[0] : 0.0;
    const double u0 = 0.3 * rng.uniform(), u1 = u0 + 0.5 * rng.uniform();
    const CentreGrid::Query qq{q[0], q[1], q[2], reach, shift, box.shear_rate, u0, u1};
    const std::size_t m = g.query(qq, out);
    // The build's query (whole rows in AVX-512 registers in the v4 build) gives the ids of the
    // cell-by-cell reference in the same order: the candidates' order is the lists' order.
    const std::size_t m1 = g.query_cell_by_cell(qq, ref);
    ASSERT_EQ(m, m1) << "trial " << t;
    for (std::size_t k = 0; k < m; ++k) ASSERT_EQ(out[k], ref[k]) << "trial " << t << ", candidate " << k;
    std::multiset<std::uint32_t> got(out.begin(), out.begin() + static_cast<std::ptrdiff_t>(m));
    if (!g.small())
      for (std::uint32_t j : got) ASSERT_EQ(got.count(j), 1u) << "cell visited twice";
    for (std::uint32_t j = 0; j < n; ++j) {
      bool wanted = false;
      for (int iz = -1; iz <= 1 && !wanted; ++iz)
        for (int iy = -1; iy <= 1 && !wanted; ++iy)
          for (int ix = -3; ix <= 3 && !wanted; ++ix) {
            const double dz = q[2] - (c[j][2] + iz * box.L[2]);
            const double dy = q[1] - (c[j][1] + iy * box.L[1]);
            const double dx0 = q[0] - (c[j][0] + iz * (box.shear_rate != 0.0 ? shift : 0.0) + ix * box.L[0]);
            const double a = dx0 + box.shear_rate * dz * u0, b = dx0 + box.shear_rate * dz * u1;
            const double mx = a * b <= 0.0 ? 0.0 : std::min(std::abs(a), std::abs(b));
            wanted = mx * mx + dy * dy + dz * dz < reach * reach;
          }
      if (wanted) ASSERT_TRUE(got.count(j)) << "centre " << j << " missed, trial " << t;
    }
  }
}

// The shell exit on its own: the first time |e + w s| = skin, checked against the distance
// itself (not against the formula) for offsets anywhere inside the shell and both directions of
// motion, in long double.
TEST(ShellExit, FirstTimeTheParticleIsSkinAwayFromItsCentre) {
  Rng rng(21);
  const double skin = 0.3, now = 17.25;
  for (int trial = 0; trial < 20000; ++trial) {
    double e[3], w[3];
    // Inside the shell: a random direction, radius up to 0.999 skin (some right at the wall).
    double u[3] = {rng.normal(), rng.normal(), rng.normal()};
    const double nu = std::sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
    const double r = skin * (trial % 10 == 0 ? 0.999 : 0.999 * std::cbrt(rng.uniform()));
    const double speed = std::exp(4.0 * rng.uniform() - 2.0);  // 0.14 .. 7.4 sigma per time unit
    for (int q = 0; q < 3; ++q) {
      e[q] = r * u[q] / nu;
      w[q] = speed * rng.normal();
    }
    const double t = shell_exit_time(now, e[0], e[1], e[2], w[0], w[1], w[2], skin);
    ASSERT_GT(t, now) << "trial " << trial;
    auto dist = [&](long double s) {
      long double d2 = 0;
      for (int q = 0; q < 3; ++q) {
        const long double x = static_cast<long double>(e[q]) + static_cast<long double>(w[q]) * s;
        d2 += x * x;
      }
      return std::sqrt(d2);
    };
    const long double s = static_cast<long double>(t) - now;
    // On the shell at the root, to round-off relative to the skin ...
    EXPECT_NEAR(static_cast<double>(dist(s)), skin, 1e-12) << "trial " << trial;
    // ... and inside it before (the motion is a straight line from inside: one crossing).
    EXPECT_LT(static_cast<double>(dist(0.5 * s)), skin) << "trial " << trial;
  }
}

TEST(ShellExit, OnOrOutsideTheShellIsNowAndAtRestIsNever) {
  const double now = 3.5;
  // Exactly on the shell and beyond it (round-off after a rebuild or a wrap): rebuild at once,
  // whichever way the particle moves.
  EXPECT_EQ(shell_exit_time(now, 0.3, 0.0, 0.0, -1.0, 0.0, 0.0, 0.3), now);
  EXPECT_EQ(shell_exit_time(now, 0.0, 0.2, 0.25, 0.0, 1.0, 1.0, 0.3), now);
  // At rest relative to its centre (under shear: moving with the affine flow) it never leaves.
  EXPECT_EQ(shell_exit_time(now, 0.1, -0.1, 0.05, 0.0, 0.0, 0.0, 0.3), kNever);
  // Straight out from the centre and straight back through it: skin / speed and (r + skin) / speed.
  EXPECT_DOUBLE_EQ(shell_exit_time(now, 0.0, 0.0, 0.0, 0.0, 0.0, 2.0, 0.3), now + 0.15);
  EXPECT_DOUBLE_EQ(shell_exit_time(now, 0.1, 0.0, 0.0, -0.5, 0.0, 0.0, 0.3), now + 0.8);
  EXPECT_DOUBLE_EQ(shell_exit_time(now, 0.1, 0.0, 0.0, 0.5, 0.0, 0.0, 0.3), now + 0.4);
}

TEST(CentreGrid, RelabelRenamesEveryMemberInPlaceAndInOrder) {
  // Cells of 2-id blocks: one member, one full block, and chains of two and four blocks.
  const Box box{{12.0, 9.0, 15.0}, 0.0};
  CentreGrid g;
  g.reset(box, {1.2, 1.2, 1.2}, 16);  // mean occupancy < 1.8: 2 ids per block
  ASSERT_EQ(g.per_block(), 2u);
  const std::uint32_t n = 16;
  const std::vector<std::uint32_t> cell_of = {0, 5, 5, 7, 7, 7, 7, 9, 9, 9, 9, 9, 9, 9, 9, 3};
  for (std::uint32_t i = 0; i < n; ++i) g.insert(cell_of[i], i);
  std::vector<std::uint32_t> inv(n);
  for (std::uint32_t i = 0; i < n; ++i) inv[i] = (7 * i + 3) % n;  // a permutation of 0 .. 15
  auto members = [&g](std::uint32_t c) {
    std::vector<std::uint32_t> m;
    g.for_each_member(c, [&m](std::uint32_t j) { m.push_back(j); });
    return m;
  };
  std::vector<std::vector<std::uint32_t>> before(g.ncells());
  for (std::uint32_t c = 0; c < g.ncells(); ++c) before[c] = members(c);
  g.relabel(inv);
  for (std::uint32_t c = 0; c < g.ncells(); ++c) {
    std::vector<std::uint32_t> want;
    for (std::uint32_t j : before[c]) want.push_back(inv[j]);
    ASSERT_EQ(members(c), want) << "cell " << c;
  }
  EXPECT_EQ(members(9).size(), 8u);
}

TEST(CentreGrid, QueryIsASupersetPeriodic) { check_grid_superset(Box{{12.0, 9.0, 15.0}, 0.0}, 1.5, 1.5, 400, 2); }
TEST(CentreGrid, QueryIsASupersetShearedWithDrift) {
  check_grid_superset(Box{{12.0, 9.0, 15.0}, 1.0}, 1.5, 1.5, 400, 3);
  check_grid_superset(Box{{12.0, 9.0, 15.0}, 2.5}, 0.7, 1.3, 400, 4);
  // Cells wider along y than along x and z, as in the engine's grids from 262144 particles.
  check_grid_superset(Box{{12.0, 9.0, 15.0}, 1.0}, 1.15, 1.6, 400, 7, false, 0, 1.6 / 1.15);
  check_grid_superset(Box{{12.0, 9.0, 15.0}, 1.0}, 1.15, 1.6, 200, 8, true, 2, 1.6 / 1.15);
}
TEST(CentreGrid, QueryIsASupersetWithLongChains) {
  // The query copies the first two blocks of a cell without looking at its count; chains of
  // three or more blocks take the slow path. Each block size (2, 6, 14 ids) with full cells.
  for (const double rate : {0.0, 1.0}) {
    check_grid_superset(Box{{12.0, 9.0, 15.0}, rate}, 1.5, 1.5, 200, 11, true, 2);
    check_grid_superset(Box{{12.0, 9.0, 15.0}, rate}, 2.6, 1.5, 200, 12, true, 6);
    check_grid_superset(Box{{12.0, 9.0, 15.0}, rate}, 4.0, 1.5, 200, 13, true, 14);
  }
}
TEST(CentreGrid, QueryIsASupersetInSmallBoxes) {
  // Fewer cells per edge than the reach spans: layers are visited through several images.
  check_grid_superset(Box{{4.6, 4.6, 4.6}, 1.0}, 1.5, 1.5, 300, 5);
  check_grid_superset(Box{{4.5, 4.2, 4.4}, 0.0}, 2.5, 1.6, 300, 6);
}

// Every kernel the build has (scalar; SSE2; AVX2 and AVX-512 in neighbour_list_test_v4, the
// first being the v4 build's choice) against the scalar rule of collision.hpp, lane by lane,
// bit for bit; some partners exactly in contact (|r| = sigma with no round-off: the touching
// branch). Kernel(m, X..VZ, T, f, at) returns the earliest time and its first index.
// Grow: the compression's kernels against pair_time with growing diameters (sigma 0.5, 0.75, 1 or
// random, growth rates up to 3 so that spheres also outgrow receding partners), every reachable
// branch of pair_time taken many times.
template <bool Grow, class Kernel>
void check_kernel_against_pair_rule(Kernel kernel) {
  Rng rng(Grow ? 8 : 7);
  std::size_t branch[6] = {0, 0, 0, 0, 0, 0};  // Grow: never / contact 0 / later root / vertex / met / missed
  for (int t = 0; t < 20000; ++t) {
    const auto m = 1 + static_cast<std::uint32_t>(rng.uniform() * 16);
    alignas(64) double X[16], Y[16], Z[16], VX[16], VY[16], VZ[16], T[16];
    const double pick = rng.uniform();
    const double sigma = !Grow ? 1.0 : pick < 0.25 ? 0.5 : pick < 0.5 ? 0.75 : pick < 0.75 ? 1.0 : 0.2 + 0.8 * rng.uniform();
    const double g = !Grow ? 0.0 : rng.uniform() < 0.7 ? 0.05 * rng.uniform() : 3.0 * rng.uniform();
    double xi = rng.uniform() * 9, yi = rng.uniform() * 7, zi = (rng.uniform() - 0.5) * 11;
    const double vxi = rng.normal(), vyi = rng.normal(), vzi = rng.normal(), delta = 20 * rng.uniform();
    for (std::uint32_t k = 0; k < m; ++k) {
      // Partners near i (often touching or overlapping slightly), some through an image.
      double u[3] = {rng.normal(), rng.normal(), rng.normal()};
      const double r = sigma * (rng.uniform() < 0.1 ? 1.0 - 1e-10 : 1.0 + 0.8 * rng.uniform()) /
                       std::sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
      X[k] = xi + r * u[0];
      Y[k] = yi + r * u[1];
      Z[k] = zi + r * u[2];
      if (rng.uniform() < 0.05) {  // exactly in contact along y (integers and halves: no rounding)
        X[k] = 4.5;
        Y[k] = 3.0;
        Z[k] = 0.5;
      }
      VX[k] = rng.normal();
      VY[k] = rng.normal();
      VZ[k] = rng.normal();
    }
    if (rng.uniform() < 0.2) {  // i in contact with those partners (sigma 0.5, 0.75, 1: exact)
      xi = 4.5;
      yi = 3.0 - sigma;
      zi = 0.5;
    }
    KernelFrame f{xi, yi, zi, vxi, vyi, vzi, 9.0, 7.0, 11.0, 1.0 / 9, 1.0 / 7, 1.0 / 11, delta, 11.0};
    f.sigma = sigma;
    f.g = g;
    std::uint32_t at = 99;
    const double best = kernel(m, X, Y, Z, VX, VY, VZ, T, f, at);
    double want = kNever;
    std::uint32_t want_at = 0;
    for (std::uint32_t k = 0; k < m; ++k) {
      double dx = xi - X[k], dy = yi - Y[k], dz = zi - Z[k], dvx = vxi - VX[k];
      const double sz = round_nearest(dz * (1.0 / 11));
      dz -= sz * 11.0;
      dx -= sz * delta;
      dvx -= sz * 11.0;
      dx -= 9.0 * round_nearest(dx * (1.0 / 9));
      dy -= 7.0 * round_nearest(dy * (1.0 / 7));
      const double dvy = vyi - VY[k], dvz = vzi - VZ[k];
      const double tk = Grow ? pair_time(dx, dy, dz, dvx, dvy, dvz, sigma, g) : pair_time_unit(dx, dy, dz, dvx, dvy, dvz);
      ASSERT_EQ(T[k], tk) << "lane " << k;
      if constexpr (Grow) {
        const double bb = dx * dvx + dy * dvy + dz * dvz - sigma * g;
        const double aa = dvx * dvx + dvy * dvy + dvz * dvz - g * g;
        const double c = dx * dx + dy * dy + dz * dz - sigma * sigma;
        const double disc = bb * bb - aa * c;
        ++branch[bb >= 0.0 && aa >= 0.0 ? 0 : c <= 0.0 ? (bb < 0.0 ? 1 : disc >= 0.0 ? 2 : 3) : disc >= 0.0 ? 4 : 5];
      }
      if (tk < want) {
        want = tk;
        want_at = k;
      }
    }
    ASSERT_EQ(best, want);
    if (want < kNever) ASSERT_EQ(at, want_at);
  }
  // Branches 2 and 3 (touching, receding, outgrown) are reached by round-off only: with c <= 0 and
  // aa < 0, b <= |r| |dv| < sigma g, so bb < 0. The others must all be exercised.
  if constexpr (Grow)
    for (int b : {0, 1, 4, 5}) EXPECT_GT(branch[b], 100u) << "branch " << b << " of pair_time barely tested";
}

template <class S, bool Grow = false>
double lanes_kernel(std::uint32_t m, double* X, double* Y, double* Z, double* VX, double* VY, double* VZ, double* T,
                    const KernelFrame& f, std::uint32_t& at) {
  pair_times_lanes<S, true, Grow>(m, X, Y, Z, VX, VY, VZ, T, f);
  return first_min_lanes<S>(T, m, at);
}
template <bool Grow>
double scalar_kernel(std::uint32_t m, double* X, double* Y, double* Z, double* VX, double* VY, double* VZ, double* T,
                     const KernelFrame& f, std::uint32_t& at) {
  pair_times_scalar<true, Grow>(m, X, Y, Z, VX, VY, VZ, T, f);
  return first_min_scalar(T, m, at);
}

TEST(PairKernel, SameBitsAsThePairRule) {
  check_kernel_against_pair_rule<false>([](auto&&... a) { return earliest_pair(a...); });
}
TEST(PairKernel, ScalarSameBitsAsThePairRule) { check_kernel_against_pair_rule<false>(scalar_kernel<false>); }
TEST(PairKernel, GrowingSpheresSameBitsAsThePairRule) {
  check_kernel_against_pair_rule<true>([](auto&&... a) { return earliest_pair<true, true>(a...); });
  check_kernel_against_pair_rule<true>(scalar_kernel<true>);
}
#if defined(__SSE2__)
TEST(PairKernel, Sse2SameBitsAsThePairRule) {
  check_kernel_against_pair_rule<false>(lanes_kernel<simd::Sse2>);
  check_kernel_against_pair_rule<true>(lanes_kernel<simd::Sse2, true>);
}
#endif
#if defined(__AVX2__)
TEST(PairKernel, Avx2SameBitsAsThePairRule) {
  check_kernel_against_pair_rule<false>(lanes_kernel<simd::Avx2>);
  check_kernel_against_pair_rule<true>(lanes_kernel<simd::Avx2, true>);
}
#endif
#if defined(__AVX512F__)
TEST(PairKernel, Avx512SameBitsAsThePairRule) {
  check_kernel_against_pair_rule<false>(lanes_kernel<simd::Avx512>);
  check_kernel_against_pair_rule<true>(lanes_kernel<simd::Avx512, true>);
}
#endif

// Without a z image (a particle far from both z boundaries, pair_kernel.hpp): the same bits as
// with it whenever no partner lies through a boundary, and a partner through it is missed (the
// engine decides from the partners' extent in z; the test shows the image matters there).
TEST(PairKernel, NoZImageGivesTheSameBitsForPartnersInsideTheBox) {
  Rng rng(9);
  const double lx = 9.0, ly = 7.0, lz = 11.0;
  std::size_t met = 0, through = 0, differs = 0;
  for (int t = 0; t < 20000; ++t) {
    const auto m = 1 + static_cast<std::uint32_t>(rng.uniform() * 16);
    alignas(64) double X[16], Y[16], Z[16], VX[16], VY[16], VZ[16], T0[16], T1[16];
    // i anywhere in z: partners within 2.6 sigma, some through the boundary when i is near it.
    const double xi = rng.uniform() * lx, yi = rng.uniform() * ly, zi = (rng.uniform() - 0.5) * lz;
    const double vxi = rng.normal(), vyi = rng.normal(), vzi = rng.normal(), delta = 20 * rng.uniform();
    bool crosses = false;
    for (std::uint32_t k = 0; k < m; ++k) {
      double u[3] = {rng.normal(), rng.normal(), rng.normal()};
      const double r = (1.0 + 1.6 * rng.uniform()) / std::sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
      X[k] = xi + r * u[0];
      Y[k] = yi + r * u[1];
      Z[k] = zi + r * u[2];
      if (Z[k] >= 0.5 * lz) Z[k] -= lz, X[k] -= delta;  // stored in the box: through the boundary
      if (Z[k] < -0.5 * lz) Z[k] += lz, X[k] += delta;
      crosses = crosses || std::abs(zi - Z[k]) > 0.5 * lz;
      VX[k] = rng.normal();
      VY[k] = rng.normal();
      VZ[k] = rng.normal();
    }
    const KernelFrame f{xi, yi, zi, vxi, vyi, vzi, lx, ly, lz, 1.0 / lx, 1.0 / ly, 1.0 / lz, delta, lz};
    std::uint32_t a0 = 99, a1 = 99;
    const double b0 = earliest_pair<true>(m, X, Y, Z, VX, VY, VZ, T0, f, a0);
    const double b1 = earliest_pair<false>(m, X, Y, Z, VX, VY, VZ, T1, f, a1);
    if (crosses) {
      ++through;
      bool same = true;
      for (std::uint32_t k = 0; k < m; ++k) same = same && T0[k] == T1[k];
      differs += same ? 0 : 1;
      continue;
    }
    for (std::uint32_t k = 0; k < m; ++k) ASSERT_EQ(T0[k], T1[k]) << "lane " << k;
    ASSERT_EQ(b0, b1);
    if (b0 < kNever) {
      ASSERT_EQ(a0, a1);
      ++met;
    }
  }
  EXPECT_GT(met, 5000u);
  EXPECT_GT(through, 1000u);
  EXPECT_GT(differs, 300u);  // the image matters for them
}

// The rebuild's range test (list_kernel.hpp): the SSE2 filter gives the scalar test's hits in
// the same order (the engine's trajectory rests on it), and both agree with a direct evaluation
// over all images and the whole validity window, away from the range's edge.
void check_list_filter(bool sheared) {
  Rng rng(sheared ? 31 : 32);
  const Box box{{20.0, 10.0, 40.0}, sheared ? 1.0 : 0.0};
  const double lx = box.L[0], ly = box.L[1], lz = box.L[2], range = 1.6, range2 = range * range;
  std::size_t hits = 0, edge = 0, crossings = 0, through = 0;
  for (int t = 0; t < 3000; ++t) {
    const double now = 2.0 * rng.uniform(), d0 = sheared ? 20.0 * rng.uniform() : 0.0;
    const double rate = box.shear_rate, delta = d0 + rate * lz * now;  // unwrapped offset now
    ListFrame f{0, 0, 0, lx, ly, lz, 1.0 / lx, 1.0 / ly, 1.0 / lz, range2};
    if (sheared) {
      f.rate = rate;
      f.d0 = d0;
      f.now = now;
      f.frame_period = 0.175;
      f.frame_time = now - f.frame_period * rng.uniform();
      f.frame_lives = 4;
      f.frame_index = static_cast<std::uint32_t>(rng.uniform() * 1000);
    }
    ExpiryTable expiries{};
    fill_expiry_table(f.frame_time, f.frame_period, f.frame_lives, f.frame_index, expiries);
    f.expiry_of_tag = expiries.data();
    const auto nc = static_cast<std::uint32_t>(1 + rng.uniform() * 90);
    std::vector<ListCentre> cs(nc + 1);
    std::vector<std::uint8_t> tags(nc + 1);
    // Centre 0 is the rebuilt one (not among the candidates: a rebuild queries the grid before
    // the particle re-enters it).
    auto place = [&](double x, double y, double z, ListCentre& c, bool may_stray = false) {
      // Into the primary box as the engine keeps centres: z in [-Lz/2, Lz/2) with the
      // Lees–Edwards shift, y periodic, then xr = x - gammadot z now.
      while (z >= 0.5 * lz) z -= lz, x -= delta;
      while (z < -0.5 * lz) z += lz, x += delta;
      // Or up to a skin (0.3) beyond a z boundary, as the centre of a particle that strayed
      // through it and was wrapped by a sample.
      if (may_stray && rng.uniform() < 0.5) {
        if (z > 0.5 * lz - 0.3) z -= lz, x -= delta;
        else if (z < -0.5 * lz + 0.3) z += lz, x += delta;
      }
      y -= ly * std::floor(y / ly);
      x -= lx * std::floor(x / lx);
      c.y = static_cast<float>(y);
      c.z = static_cast<float>(z);
      c.xr = x - rate * static_cast<double>(c.z) * now;
    };
    // A third of the queries within 3 sigma of a z boundary.
    const double zb = rng.uniform() < 0.5 ? 0.5 * lz - 3.0 * rng.uniform() : -0.5 * lz + 3.0 * rng.uniform();
    const double ax = lx * rng.uniform(), ay = ly * rng.uniform(), az = rng.uniform() < 0.33 ? zb : lz * (rng.uniform() - 0.5);
    place(ax, ay, az, cs[0]);
    f.xr = cs[0].xr;
    f.y = cs[0].y;
    f.z = cs[0].z;
    std::vector<std::uint32_t> cand(nc);
    for (std::uint32_t k = 1; k <= nc; ++k) {
      const double r = 3.0 * std::cbrt(rng.uniform());
      double u[3] = {rng.normal(), rng.normal(), rng.normal()};
      const double un = std::sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
      place(ax + r * u[0] / un, ay + r * u[1] / un, az + r * u[2] / un, cs[k], true);
      tags[k] = static_cast<std::uint8_t>(f.frame_index - static_cast<std::uint32_t>(rng.uniform() * 6) + 1u);
    }
    for (std::uint32_t k = 0; k < nc; ++k) cand[k] = 1 + static_cast<std::uint32_t>(rng.uniform() * nc);
    std::vector<std::uint32_t> got(cand), want(nc);
    const std::uint32_t n = sheared ? filter_candidates<true>(f, cs.data(), tags.data(), got.data(), nc, got.data())
                                    : filter_candidates<false>(f, cs.data(), tags.data(), got.data(), nc, got.data());
    const std::uint32_t m = sheared ? filter_candidates_scalar<true>(f, cs.data(), tags.data(), cand.data(), nc, want.data())
                                    : filter_candidates_scalar<false>(f, cs.data(), tags.data(), cand.data(), nc, want.data());
    ASSERT_EQ(n, m);
    for (std::uint32_t k = 0; k < n; ++k) ASSERT_EQ(got[k], want[k]) << "hit " << k;
    hits += n;
    // Direct: the closest approach over every image and the window [now, expiry of j].
    std::set<std::uint32_t> kept(want.begin(), want.begin() + m);
    for (std::uint32_t k = 0; k < nc; ++k) {
      const std::uint32_t j = cand[k];
      const ListCentre& b = cs[j];
      const double age = static_cast<std::int8_t>(static_cast<std::uint8_t>(f.frame_index - tags[j]));
      const double t1 = sheared ? f.frame_time + (f.frame_lives - age) * f.frame_period : now;
      double best = 1e300;
      bool best_crosses = false;
      int best_mz = 0;
      for (int mz = -1; mz <= 1; ++mz)
        for (int my = -1; my <= 1; ++my)
          for (int mx = -7; mx <= 7; ++mx) {  // |delta| < 100 here
            const double dz = static_cast<double>(cs[0].z) - (static_cast<double>(b.z) + mz * lz);
            const double dy = static_cast<double>(cs[0].y) - (static_cast<double>(b.y) + my * ly);
            // Lab x of j's image at time s: xr_j + mz d0 + gammadot (z_j + mz Lz) s + mx Lx.
            const double x0 = cs[0].xr - (b.xr + mz * d0 + mx * lx);
            const double xa = x0 + rate * dz * now, xb = x0 + rate * dz * t1;
            const double closest = xa * xb <= 0.0 ? 0.0 : std::min(std::abs(xa), std::abs(xb));
            const double d2 = closest * closest + dy * dy + dz * dz;
            if (d2 < best) {
              best = d2;
              best_crosses = xa * xb <= 0.0 && xa != xb;
              best_mz = mz;
            }
          }
      if (std::abs(best - range2) < 1e-9) {
        ++edge;
        continue;
      }
      EXPECT_EQ(kept.count(j) == 1, best < range2) << "candidate " << j << " at squared distance " << best;
      if (best < range2 && best_crosses) ++crossings;  // kept only because dx changes sign
      if (best < range2 && best_mz != 0) ++through;    // a neighbour through the z boundary
    }
  }
  // The inputs exercise both outcomes (and, sheared, hits whose dx changes sign in the window).
  EXPECT_GT(hits, 10000u);
  if (sheared) EXPECT_GT(crossings, 1000u);
  EXPECT_GT(through, 500u);
  EXPECT_LT(edge, 10u);
}

TEST(ListKernel, StillFilterMatchesScalarAndDirectTest) { check_list_filter(false); }
TEST(ListKernel, ShearedFilterMatchesScalarAndDirectTest) { check_list_filter(true); }

struct Recorder : Observer {
  std::vector<Collision> ev;
  void on_collision(const Collision& c) override { ev.push_back(c); }
};

std::vector<Collision> run_events(const Box& box, const std::vector<Particle>& p, double e, std::uint64_t n,
                                  const EngineTuning* tuning = nullptr) {
  Simulation sim(box, p, DynamicsParams{.restitution = e});
  if (tuning) sim.set_tuning(*tuning);
  Recorder rec;
  sim.add_collision_observer(&rec);
  sim.set_sample_interval(0.01);  // samples re-base the clock and wrap the particles: part of the path
  sim.run(StopCondition{.collisions = n});
  return rec.ev;
}

// The same collisions, bit for bit (pairs, times, energy changes).
void expect_same_events(const std::vector<Collision>& a, const std::vector<Collision>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 0; k < a.size(); ++k) {
    ASSERT_EQ(a[k].i, b[k].i) << k;
    ASSERT_EQ(a[k].j, b[k].j) << k;
    ASSERT_EQ(a[k].t, b[k].t) << k;  // exact
    ASSERT_EQ(a[k].dE, b[k].dE) << k;
  }
}

TEST(Engine, BitIdenticalTrajectoryForTheSameInput) {
  Rng rng(8);
  const Box box = test::cubic_box(std::size_t{4} * 27, 0.45, 1.0);
  auto p = test::fcc(box, 3, rng);
  test::thermalise(box, p, 1.0, rng);
  const auto a = run_events(box, p, 0.8, 20000), b = run_events(box, p, 0.8, 20000);
  expect_same_events(a, b);
}

// The prefetch hook names each collision's pair before on_collision does, and only for the
// observers that ask for it.
TEST(Engine, PrefetchHookNamesEachCollidingPairFirst) {
  struct Hooked : Observer {
    bool want;
    explicit Hooked(bool w) : want(w) {}
    mutable std::vector<std::pair<std::uint32_t, std::uint32_t>> named;
    std::size_t collisions = 0, matched = 0;
    bool wants_prefetch() const noexcept override { return want; }
    void prefetch(std::uint32_t i, std::uint32_t j) const noexcept override { named.emplace_back(i, j); }
    void on_collision(const Collision& c) override {
      ++collisions;
      matched += !named.empty() && named.back() == std::make_pair(c.i, c.j) ? 1 : 0;
    }
  };
  Rng rng(10);
  const Box box = test::cubic_box(std::size_t{4} * 27, 0.45, 1.0);
  auto p = test::fcc(box, 3, rng);
  test::thermalise(box, p, 1.0, rng);
  Simulation sim(box, p, DynamicsParams{.restitution = 0.9});
  Hooked yes(true), no(false);
  sim.add_collision_observer(&yes);
  sim.add_collision_observer(&no);
  sim.run(StopCondition{.collisions = 2000});
  EXPECT_EQ(yes.collisions, 2000u);
  EXPECT_EQ(yes.named.size(), 2000u);  // after the stale check: not for outdated predictions
  EXPECT_EQ(yes.matched, 2000u);
  EXPECT_EQ(no.collisions, 2000u);
  EXPECT_TRUE(no.named.empty());
}

// The lookahead only prefetches: the same collisions bit for bit with it off, one and two deep.
TEST(Engine, LookaheadChangesNoBit) {
  Rng rng(12);
  const Box box = test::cubic_box(std::size_t{4} * 125, 0.45, 1.0);
  auto p = test::fcc(box, 5, rng);
  test::thermalise(box, p, 1.0, rng);
  const EngineTuning off{.lookahead = 0}, on{.lookahead = 1}, deep{.lookahead = 2};
  const auto a = run_events(box, p, 0.8, 20000, &off), b = run_events(box, p, 0.8, 20000, &on),
             c = run_events(box, p, 0.8, 20000, &deep);
  expect_same_events(a, b);
  expect_same_events(a, c);
}

// Lists that live a single frame expire at the next frame boundary. Samples re-base the clock;
// the boundary and the lists' expiry must stay the same number through it, else a list made
// just before the boundary expires at once, again and again (that was an endless loop of
// rebuilds at one instant, reported as an inelastic collapse, at the first boundary).
TEST(Engine, SingleFrameListsSurviveBoundariesAtSampleTimes) {
  Rng rng(14);
  const Box box = test::cubic_box(std::size_t{4} * 125, 0.50, 1.0);
  auto p = test::fcc(box, 5, rng);
  test::thermalise(box, p, 1.0, rng);
  Simulation sim(box, p, DynamicsParams{.restitution = 0.92});
  sim.set_tuning(EngineTuning{.list_lifetime = 0.25, .frame_period = 0.175});
  sim.set_sample_interval(0.05);
  EXPECT_NO_THROW(sim.run(StopCondition{.time = 60.0}));
  EXPECT_GT(sim.counts().list_expiries, 1000u);
  EXPECT_GE(sim.counts().window_shifts, 300u);
}

// After thousands of rebuilds (shell exits and, sheared, expiries) the lists are what the
// engine's proof needs: symmetric, without duplicates, never a particle in its own list (a
// rebuild queries the grid before the particle re-enters it), and every pair that touches now
// in both lists.
TEST(Engine, ListsStaySymmetricWithoutSelfAndHoldEveryTouchingPair) {
  for (const double rate : {0.0, 1.0}) {
    Rng rng(16);
    const Box box = test::cubic_box(std::size_t{4} * 125, 0.50, rate);
    auto p = test::fcc(box, 5, rng);
    test::thermalise(box, p, 1.0, rng);
    Simulation sim(box, p, DynamicsParams{.restitution = 0.8});
    sim.set_sample_interval(0.05);
    for (int round = 0; round < 4; ++round) {
      sim.run(StopCondition{.collisions = 5000});  // stops right after a collision: a touching pair
      const NeighbourTable& nl = sim.neighbour_lists();
      const auto n = static_cast<std::uint32_t>(sim.size());
      std::set<std::pair<std::uint32_t, std::uint32_t>> listed;
      for (std::uint32_t i = 0; i < n; ++i) {
        const std::uint32_t* b = nl.block(i);
        for (std::uint32_t k = 1; k <= nl.count(i); ++k) {
          ASSERT_NE(b[k], i) << "particle " << i << " lists itself";
          ASSERT_TRUE(listed.emplace(i, b[k]).second) << "pair " << i << "," << b[k] << " listed twice";
        }
      }
      for (const auto& [i, j] : listed) ASSERT_TRUE(listed.count({j, i})) << "asymmetric pair " << i << "," << j;
      const auto& q = sim.particles();
      std::size_t touching = 0;
      for (std::uint32_t i = 0; i < n; ++i)
        for (std::uint32_t j = i + 1; j < n; ++j) {
          double dx = q[i].x - q[j].x, dy = q[i].y - q[j].y, dz = q[i].z - q[j].z;
          const double sz = std::round(dz / box.L[2]);
          dz -= sz * box.L[2];
          dx -= sz * sim.delta();
          dx -= box.L[0] * std::round(dx / box.L[0]);
          dy -= box.L[1] * std::round(dy / box.L[1]);
          if (dx * dx + dy * dy + dz * dz < 1.0 + 1e-9) {
            ++touching;
            EXPECT_TRUE(listed.count({i, j})) << "touching pair " << i << "," << j << " not listed";
          }
        }
      EXPECT_GE(touching, 1u);
    }
    EXPECT_GT(sim.counts().list_rebuilds, 2000u);
    if (rate != 0.0) EXPECT_GT(sim.counts().list_expiries, 100u);
  }
}

TEST(Engine, TuningChangesNothingButRoundOff) {
  // Different skins, lifetimes and cells give different event orders of the lists, never a
  // different collision: the first collisions agree (hard spheres amplify round-off later).
  Rng rng(9);
  const Box box = test::cubic_box(std::size_t{4} * 27, 0.45, 1.0);
  auto p = test::fcc(box, 3, rng);
  test::thermalise(box, p, 1.0, rng);
  const auto ref = run_events(box, p, 0.9, 300);
  for (EngineTuning t : {EngineTuning{.skin = 0.05}, EngineTuning{.skin = 0.4, .cell_width = 2.2},
                         EngineTuning{.list_lifetime = 0.02, .frame_period = 0.01}}) {
    const auto got = run_events(box, p, 0.9, 300, &t);
    ASSERT_EQ(got.size(), ref.size());
    for (std::size_t k = 0; k < ref.size(); ++k) {
      const bool same = (got[k].i == ref[k].i && got[k].j == ref[k].j) || (got[k].i == ref[k].j && got[k].j == ref[k].i);
      ASSERT_TRUE(same) << "collision " << k << " skin " << t.skin;
      ASSERT_NEAR(got[k].t, ref[k].t, 1e-9) << k;
    }
  }
}

TEST(Engine, OverlappingPairCollidesAtOnceIfApproachingAndIsLeftAloneIfReceding) {
  const Box box{{8.0, 8.0, 8.0}, 0.0};
  for (double sign : {-1.0, 1.0}) {
    std::vector<Particle> p(2);
    p[0].x = 4.0;
    p[1].x = 4.0 + 1.0 - 1e-11;  // inside contact by round-off
    p[0].y = p[1].y = 4.0;
    p[0].vx = -sign * 0.5;  // sign -1: approaching
    p[1].vx = sign * 0.5;
    p[0].vy = 0.3;
    p[1].vy = 0.3;
    Simulation sim(box, p, DynamicsParams{});
    Recorder rec;
    sim.add_collision_observer(&rec);
    sim.run(StopCondition{.time = 1.0});
    if (sign < 0) {
      ASSERT_GE(rec.ev.size(), 1u);
      EXPECT_EQ(rec.ev[0].t, 0.0);
      EXPECT_LT(rec.ev[0].cn, 0.0);
    } else {
      EXPECT_TRUE(rec.ev.empty()) << "a receding overlapping pair collided at t = " << rec.ev[0].t;
    }
  }
}

TEST(Engine, SynchronisedParticlesAreInTheBoxWithStableIndices) {
  Rng rng(10);
  const Box box = test::cubic_box(std::size_t{4} * 27, 0.40, 2.0);
  auto p = test::fcc(box, 3, rng);
  test::thermalise(box, p, 1.0, rng);
  Simulation sim(box, p, DynamicsParams{.restitution = 0.9});
  // Tag each particle by its collision count as seen by an observer: indices must match the
  // engine's own counters after the run.
  struct Count : Observer {
    std::map<std::uint32_t, std::uint32_t> n;
    void on_collision(const Collision& c) override {
      ++n[c.i];
      ++n[c.j];
    }
  } count;
  sim.add_collision_observer(&count);
  for (int k = 0; k < 20; ++k) {
    sim.run(StopCondition{.collisions = 2000});
    for (const auto& a : sim.particles()) {
      ASSERT_GE(a.x, 0.0);
      ASSERT_LT(a.x, box.L[0]);
      ASSERT_GE(a.y, 0.0);
      ASSERT_LT(a.y, box.L[1]);
      ASSERT_GE(a.z, -0.5 * box.L[2]);
      ASSERT_LT(a.z, 0.5 * box.L[2]);
    }
  }
  for (std::uint32_t i = 0; i < sim.size(); ++i) EXPECT_EQ(sim.particles()[i].ncoll, count.n[i]) << i;
  EXPECT_GT(sim.counts().boundary_crossings, 0u);
}

TEST(Engine, CellListForObserversHoldsEveryParticleInItsCell) {
  Rng rng(11);
  const Box box = test::cubic_box(std::size_t{4} * 64, 0.40, 1.0);
  auto p = test::fcc(box, 4, rng);
  test::thermalise(box, p, 1.0, rng);
  Simulation sim(box, p, DynamicsParams{.restitution = 0.9});
  sim.run(StopCondition{.collisions = 5000});
  const CellList& cl = sim.cells();
  std::size_t total = 0;
  for (std::uint32_t c = 0; c < static_cast<std::uint32_t>(cl.ncells()); ++c) {
    total += static_cast<std::size_t>(cl.count(c));
    for (int k = 0; k < cl.count(c); ++k) {
      const Particle& a = sim.particles()[cl.members(c)[k]];
      EXPECT_EQ(cl.cell_of(a.x, a.y, a.z), c);
    }
  }
  EXPECT_EQ(total, sim.size());
  // Every pair at contact distance is found through for_each_neighbour.
  const auto& ps = sim.particles();
  std::size_t close = 0, found = 0;
  for (std::uint32_t i = 0; i < ps.size(); ++i) {
    std::set<std::uint32_t> nb;
    cl.for_each_neighbour(cl.cell_of(ps[i].x, ps[i].y, ps[i].z), [&](std::uint32_t c) {
      for (int k = 0; k < cl.count(c); ++k) nb.insert(cl.members(c)[k]);
    });
    for (std::uint32_t j = 0; j < ps.size(); ++j) {
      if (j == i) continue;
      double dx = ps[i].x - ps[j].x, dy = ps[i].y - ps[j].y, dz = ps[i].z - ps[j].z, dvx = 0;
      minimum_image(box, sim.delta(), dx, dy, dz, dvx);
      if (dx * dx + dy * dy + dz * dz < 1.0) {
        ++close;
        found += nb.count(j);
      }
    }
  }
  EXPECT_EQ(found, close);
}

// Issue 6's budget: at most 200 bytes of engine state per particle (observers off) on the paper's
// workload, 20 x 10 x 40 at nu = 0.40, elastic and sheared at e = 0.92 and 0.70 (the sheared
// lists are the longest), the largest at the start and every 20 of 120 collisions per particle
// from a fresh start. A fresh start needs no more than the steady state: its first lists start
// with the spread of ages of later ones (laid out with full lives instead, e = 0.92 peaked at
// 199.6 in its first 20 collisions per particle against 197.3 later). The engine's bytes are the
// same on every build (the v3 and v4 copies of this test).
TEST(Engine, MemoryWithinBudgetOnThePapersWorkload) {
  for (const double e : {1.0, 0.92, 0.70}) {
    const double rate = e < 1.0 ? 1.0 : 0.0;
    const Box box{{20.0, 10.0, 40.0}, rate};
    Rng rng(31);
    auto p = compress_lubachevsky_stillinger(box, particle_count(box, 0.40), rng, 0.05);
    const double T0 = e < 1.0 ? theory::steady_temperature(0.40, e, theory::g0_torquato(0.40), rate) : 1.0;
    impose_shear_flow(box, p, T0, rng);
    Simulation sim(box, p, DynamicsParams{.restitution = e});
    const auto n = static_cast<std::uint64_t>(sim.size());
    double worst = static_cast<double>(sim.memory_bytes()) / static_cast<double>(n), first = 0.0, last = 0.0;
    for (int block = 0; block < 6; ++block) {
      sim.run(StopCondition{.collisions = 10 * n});  // 20 collisions per particle per block
      last = static_cast<double>(sim.memory_bytes()) / static_cast<double>(n);
      if (block == 0) first = std::max(worst, last);
      worst = std::max(worst, last);
    }
    EXPECT_LE(first, last + 0.5) << "e = " << e << ": the fresh start's lists need more than the steady state's";
    double listed = 0.0;
    for (std::uint32_t i = 0; i < sim.size(); ++i) listed += sim.neighbour_lists().count(i);
    std::printf("e = %.2f: engine memory at most %.1f bytes per particle (N = %zu, mean list %.1f)\n", e, worst,
                sim.size(), listed / static_cast<double>(n));
    EXPECT_LE(worst, 200.0) << "e = " << e;
    EXPECT_GT(worst, 64.0) << "e = " << e;  // at least the particle records
  }
}

}  // namespace
}  // namespace edmd
