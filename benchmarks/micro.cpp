// Micro-benchmarks of the hot pieces: pair prediction (scalar rule and the batch kernel), the
// event calendar, the shell exit and the re-binning of a shell centre (this engine's cell
// crossing), the shell-centre grid query and the rebuild's range test, neighbour-table updates,
// the collision rule, and whole engine events (one rebuild, one prediction) measured through the
// public API.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "edmd/collision.hpp"
#include "edmd/event_calendar.hpp"
#include "edmd/list_kernel.hpp"
#include "edmd/neighbour_list.hpp"
#include "edmd/pair_kernel.hpp"
#include "edmd/random.hpp"
#include "edmd/simulation.hpp"
#include "test_configs.hpp"

using namespace edmd;

static void BM_PairTime(benchmark::State& st) {
  Rng rng(1);
  std::vector<double> v(6 * 4096);
  for (auto& x : v) x = 2.0 * rng.uniform() - 1.0;
  std::size_t k = 0;
  for (auto _ : st) {
    const double* q = &v[6 * (k++ & 4095)];
    benchmark::DoNotOptimize(pair_time(1.5 * q[0], 1.5 * q[1], 1.5 * q[2], q[3], q[4], q[5], 1.0, 0.0));
  }
}
BENCHMARK(BM_PairTime);

// The branch-free batch kernel on m neighbours within the list range (per call; divide by m).
static void BM_PairKernel(benchmark::State& st) {
  const auto m = static_cast<std::uint32_t>(st.range(0));
  Rng rng(2);
  constexpr int kSets = 256;
  std::vector<double> data(static_cast<std::size_t>(kSets) * 6 * 16);
  for (int s = 0; s < kSets; ++s)
    for (std::uint32_t k = 0; k < 16; ++k) {
      double* d = &data[(static_cast<std::size_t>(s) * 16 + k) * 6];
      // A neighbour 1 .. 1.6 sigma away in a random direction, thermal relative velocity.
      double u[3] = {rng.normal(), rng.normal(), rng.normal()};
      const double r = 1.0 + 0.6 * rng.uniform(), nn = std::sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
      for (int q = 0; q < 3; ++q) d[q] = 5.0 + r * u[q] / nn;
      for (int q = 3; q < 6; ++q) d[q] = rng.normal();
    }
  const KernelFrame f{5.0, 5.0, 5.0, 0.0, 0.0, 0.0, 20.0, 10.0, 40.0, 1.0 / 20, 1.0 / 10, 1.0 / 40, 0.0, 0.0};
  alignas(64) double X[16], Y[16], Z[16], VX[16], VY[16], VZ[16], T[16];
  int s = 0;
  for (auto _ : st) {
    const double* d = &data[static_cast<std::size_t>(s) * 16 * 6];
    for (std::uint32_t k = 0; k < m; ++k) {
      X[k] = d[6 * k];
      Y[k] = d[6 * k + 1];
      Z[k] = d[6 * k + 2];
      VX[k] = d[6 * k + 3];
      VY[k] = d[6 * k + 4];
      VZ[k] = d[6 * k + 5];
    }
    std::uint32_t at;
    benchmark::DoNotOptimize(earliest_pair(m, X, Y, Z, VX, VY, VZ, T, f, at));
    s = (s + 1) % kSets;
  }
  st.SetItemsProcessed(static_cast<std::int64_t>(st.iterations()) * m);
}
BENCHMARK(BM_PairKernel)->Arg(8)->Arg(12)->Arg(16);

static void BM_CalendarUpdate(benchmark::State& st) {
  const auto n = static_cast<std::uint32_t>(st.range(0));
  EventCalendar cal(n);
  Rng rng(2);
  for (std::uint32_t s = 0; s < n; ++s) cal.update(s, rng.uniform());
  double t = 0.0;
  for (auto _ : st) {
    const std::uint32_t s = cal.top();
    t = cal.top_time();
    cal.update(s, t + rng.uniform());
  }
  benchmark::DoNotOptimize(t);
}
BENCHMARK(BM_CalendarUpdate)->Arg(1000)->Arg(10000)->Arg(100000)->Arg(1000000);

// Shell-centre grid query (the first phase of a list rebuild): random centres at the density of
// nu = 0.40, reach 1.6 (skin 0.3), elastic (no drift) and sheared (drift window 1 strain unit).
static void BM_GridQuery(benchmark::State& st) {
  const bool sheared = st.range(0) != 0;
  const Box box{{20.0, 10.0, 40.0}, sheared ? 1.0 : 0.0};
  const std::size_t n = 6112;
  CentreGrid g;
  g.reset(box, {1.6, 1.6, 1.6}, n);
  g.set_reach(1.6);
  Rng rng(3);
  std::vector<std::array<double, 3>> c(n);
  for (std::uint32_t i = 0; i < n; ++i) {
    c[i] = {rng.uniform() * 20.0, rng.uniform() * 10.0, (rng.uniform() - 0.5) * 40.0};
    g.insert(g.cell_of(c[i][0], c[i][1], c[i][2]), i);
  }
  std::uint32_t k = 0;
  std::size_t found = 0;
  std::vector<std::uint32_t> buf(256);
  for (auto _ : st) {
    const auto& q = c[k++ % n];
    const CentreGrid::Query qq{q[0], q[1], q[2], 1.6, 7.3, box.shear_rate, 0.1, sheared ? 1.1 : 0.0};
    found += g.query(qq, buf);
  }
  benchmark::DoNotOptimize(found);
}
BENCHMARK(BM_GridQuery)->Arg(0)->Arg(1);

// The rebuild's range test (second phase of a list rebuild) on 80 candidates around a centre at
// the density of nu = 0.40, range 1.6: args (sheared, SSE2). Per call; divide by 80.
static void BM_FilterCandidates(benchmark::State& st) {
  const bool sheared = st.range(0) != 0, simd = st.range(1) != 0;
  const std::size_t n = 6112, nc = 80;
  Rng rng(4);
  std::vector<ListCentre> cs(n);
  std::vector<std::uint8_t> tags(n);
  for (std::size_t i = 0; i < n; ++i) {
    cs[i].xr = rng.uniform() * 20.0;
    cs[i].y = static_cast<float>(rng.uniform() * 10.0);
    cs[i].z = static_cast<float>((rng.uniform() - 0.5) * 40.0);
    tags[i] = static_cast<std::uint8_t>(rng.uniform() * 5);
  }
  // Query sets: a centre and 80 candidates within 2.2 sigma of it (about a sixth within range).
  constexpr int kSets = 64;
  std::vector<std::uint32_t> cand(kSets * nc);
  std::vector<ListFrame> frames(kSets);
  ExpiryTable expiries{};
  fill_expiry_table(0.2, 0.175, 4, 4, expiries);
  for (int s = 0; s < kSets; ++s) {
    const auto self = static_cast<std::uint32_t>(rng.uniform() * n);
    ListFrame& f = frames[s];
    f = ListFrame{cs[self].xr, cs[self].y, cs[self].z, 20.0, 10.0, 40.0, 1.0 / 20, 1.0 / 10, 1.0 / 40, 1.6 * 1.6};
    if (sheared) {
      f.rate = 1.0;
      f.d0 = 3.7;
      f.now = 0.3;
      f.frame_time = 0.2;
      f.frame_period = 0.175;
      f.frame_lives = 4;
      f.frame_index = 4;
      f.expiry_of_tag = expiries.data();
    }
    for (std::size_t k = 0; k < nc; ++k) {
      const auto j = static_cast<std::uint32_t>(rng.uniform() * n);
      cs[j].xr = cs[self].xr + 4.4 * (rng.uniform() - 0.5);
      cs[j].y = static_cast<float>(cs[self].y + 4.4 * (rng.uniform() - 0.5));
      cs[j].z = static_cast<float>(cs[self].z + 4.4 * (rng.uniform() - 0.5));
      cand[s * nc + k] = j;
    }
  }
  std::vector<std::uint32_t> out(nc);
  std::size_t k = 0, hits = 0;
  for (auto _ : st) {
    const int s = static_cast<int>(k++ % kSets);
    const std::uint32_t* c = &cand[s * nc];
    if (sheared)
      hits += simd ? filter_candidates<true>(frames[s], cs.data(), tags.data(), c, nc, out.data())
                   : filter_candidates_scalar<true>(frames[s], cs.data(), tags.data(), c, nc, out.data());
    else
      hits += simd ? filter_candidates<false>(frames[s], cs.data(), tags.data(), c, nc, out.data())
                   : filter_candidates_scalar<false>(frames[s], cs.data(), tags.data(), c, nc, out.data());
  }
  benchmark::DoNotOptimize(hits);
  st.counters["hits"] = benchmark::Counter(static_cast<double>(hits) / static_cast<double>(k));
}
BENCHMARK(BM_FilterCandidates)->ArgsProduct({{0, 1}, {0, 1}});

// Shell exit (this engine's counterpart of a cell crossing: a particle's next non-collision
// event): the root for offsets inside a shell of skin 0.3 and thermal relative velocities.
static void BM_ShellExit(benchmark::State& st) {
  Rng rng(6);
  std::vector<double> v(6 * 4096);
  for (std::size_t k = 0; k < 4096; ++k) {
    for (int q = 0; q < 3; ++q) v[6 * k + q] = 0.17 * (2.0 * rng.uniform() - 1.0);  // |e| < 0.3
    for (int q = 3; q < 6; ++q) v[6 * k + q] = rng.normal();
  }
  std::size_t k = 0;
  for (auto _ : st) {
    const double* q = &v[6 * (k++ & 4095)];
    benchmark::DoNotOptimize(shell_exit_time(0.0, q[0], q[1], q[2], q[3], q[4], q[5], 0.3));
  }
}
BENCHMARK(BM_ShellExit);

// A centre re-binned at its list rebuild (the grid's side of a cell crossing): the centre moves
// by up to a skin, leaves its cell and enters the one it now falls in (often the same one), as
// Simulation::rebuild_list does. Args: sheared (cells of 1.15 sigma) or not (1.6).
static void BM_CentreMove(benchmark::State& st) {
  const bool sheared = st.range(0) != 0;
  const Box box{{20.0, 10.0, 40.0}, sheared ? 1.0 : 0.0};
  const std::size_t n = 6112;
  const double w = sheared ? 1.15 : 1.6;
  CentreGrid g;
  g.reset(box, {w, w, w}, n);
  Rng rng(7);
  std::vector<std::array<double, 3>> c(n);
  std::vector<std::uint32_t> cell(n);
  for (std::uint32_t i = 0; i < n; ++i) {
    c[i] = {rng.uniform() * 20.0, rng.uniform() * 10.0, (rng.uniform() - 0.5) * 40.0};
    cell[i] = g.cell_of(c[i][0], c[i][1], c[i][2]);
    g.insert(cell[i], i);
  }
  std::vector<std::array<double, 3>> step(4096);
  for (auto& d : step)
    for (auto& x : d) x = 0.17 * (2.0 * rng.uniform() - 1.0);
  std::uint32_t k = 0;
  for (auto _ : st) {
    const std::uint32_t i = (k * 2654435761u) % static_cast<std::uint32_t>(n);  // spread over the grid
    const auto& d = step[k++ & 4095];
    auto& p = c[i];
    auto wrap = [](double x, double l) { return x < 0.0 ? x + l : (x >= l ? x - l : x); };
    p = {wrap(p[0] + d[0], 20.0), wrap(p[1] + d[1], 10.0), std::clamp(p[2] + d[2], -19.999, 19.999)};
    g.remove(cell[i], i);
    cell[i] = g.cell_of(p[0], p[1], p[2]);
    g.insert(cell[i], i);
  }
  benchmark::DoNotOptimize(cell.data());
}
BENCHMARK(BM_CentreMove)->Arg(0)->Arg(1);

// Neighbour-table traffic of one rebuild: drop i from 12 lists, push i into 12 others.
static void BM_NeighbourTableRebuild(benchmark::State& st) {
  const std::size_t n = 8862;
  NeighbourTable t;
  t.reset(n);
  Rng rng(4);
  std::vector<std::uint32_t> who(n * 12);
  for (auto& w : who) w = static_cast<std::uint32_t>(rng.uniform() * static_cast<double>(n));
  for (std::uint32_t i = 0; i < n; ++i)
    for (int k = 0; k < 12; ++k) t.push(who[i * 12 + k], i);
  std::uint32_t i = 0;
  for (auto _ : st) {
    for (int k = 0; k < 12; ++k) t.remove(who[i * 12 + k], i);
    for (int k = 0; k < 12; ++k) t.push(who[i * 12 + k], i);
    i = (i + 1) % static_cast<std::uint32_t>(n);
    if (t.fragmented()) t.compact();
  }
}
BENCHMARK(BM_NeighbourTableRebuild);

static void BM_Collide(benchmark::State& st) {
  Particle a, b;
  a.vx = 1.0;
  b.vx = -1.0;
  Collision c;
  c.n[0] = 1.0;
  for (auto _ : st) {
    c.cn = -2.0;
    collide(a, b, 0.9, 0.0, c);
    benchmark::DoNotOptimize(a.vx);
  }
}
BENCHMARK(BM_Collide);

// Whole engine: events per second of an equilibrated hard-sphere fluid (elastic, periodic,
// nu = 0.40 and 0.58 from an FCC start; 10 collisions per particle per iteration batch).

static void BM_EngineCollisions(benchmark::State& st) {
  const double nu = static_cast<double>(st.range(0)) / 100.0;
  const Box box = test::cubic_box(4 * 12 * 12 * 12, nu, 0.0);
  Rng rng(5);
  auto p = test::fcc(box, 12, rng);
  test::thermalise(box, p, 1.0, rng);
  Simulation sim(box, std::move(p), DynamicsParams{});
  sim.run(StopCondition{.collisions = 20 * sim.size()});
  for (auto _ : st) sim.run(StopCondition{.collisions = 5 * sim.size()});
  st.SetItemsProcessed(static_cast<std::int64_t>(st.iterations() * 5 * sim.size()));
  st.counters["ns_per_collision"] = benchmark::Counter(
      static_cast<double>(st.iterations() * 5 * sim.size()), benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_EngineCollisions)->Arg(40)->Arg(58)->Unit(benchmark::kMillisecond);
