// Unit tests of the paper observers on hand-made configurations: the correlation tube window
// (with pairs across the Lees–Edwards boundary), g(r) and C(R) against a brute-force O(N^2)
// reference that uses edmd::minimum_image, the uniformity verdict, block alignment with the core
// scalars, and that attaching observers leaves the trajectory bit for bit unchanged.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <memory>
#include <numbers>
#include <vector>

#include "edmd/checkpoint.hpp"
#include "edmd/error.hpp"
#include "edmd/lees_edwards.hpp"
#include "edmd/observers/cn.hpp"
#include "edmd/observers/corr.hpp"
#include "edmd/observers/profile.hpp"
#include "edmd/observers/rdf.hpp"
#include "edmd/observers/registry.hpp"
#include "edmd/observers/scalars.hpp"
#include "edmd/observers/tcoll.hpp"
#include "edmd/random.hpp"
#include "edmd/simulation.hpp"
#include "test_configs.hpp"

namespace edmd {
namespace {

ObserverContext context(const Box& box, std::size_t n, std::uint64_t block_collisions = 1) {
  ObserverContext c;
  c.box = box;
  c.n = n;
  c.restitution = 1.0;
  c.t_start = 0.0;
  c.block_collisions = block_collisions;
  c.sample_interval = 0.1;
  return c;
}

Particle at(const Box& box, double x, double y, double z, double cx, double cy, double cz) {
  Particle p;
  p.x = x;
  p.y = y;
  p.z = z;
  p.vx = cx + box.shear_rate * z;  // lab frame
  p.vy = cy;
  p.vz = cz;
  return p;
}

void close_block(obs::BlockedObserver& o) { o.on_collision(Collision{}); }  // block_collisions = 1

// --- the tube window on a configuration with known answers ---------------------------------

TEST(CorrTube, HandMadePairsIncludingLeesEdwardsImages) {
  const Box box{{20.0, 10.0, 40.0}, 1.0};
  const double delta = 7.3;
  std::vector<Particle> p;
  // A: along x, R = 2.0 (|dx| = 2.02), transverse (0.05, 0.03): inside.
  p.push_back(at(box, 5.0, 5.0, 0.0, 1.0, 2.0, 3.0));
  p.push_back(at(box, 7.02, 5.05, 0.03, 4.0, 5.0, 6.0));
  // B: along x across the sheared boundary: top z = 19.97, bottom z = -19.98 (image above at
  // 20.02: dz = -0.05), dx = x2 - (x3 + delta) = 3.04 -> R = 3.0.
  p.push_back(at(box, 10.0, 2.0, 19.97, -1.0, 0.5, 2.0));
  p.push_back(at(box, wrap_periodic(10.0 - delta - 3.04, 20.0), 2.02, -19.98, 3.0, -2.0, 1.0));
  // C: along z across the boundary: z = 17 and -18 (minimum image dz = -5), dx = -0.03, dy = -0.06.
  p.push_back(at(box, 15.0, 8.0, 17.0, 2.0, 2.0, 2.0));
  p.push_back(at(box, wrap_periodic(15.0 - delta + 0.03, 20.0), 8.06, -18.0, -1.0, 1.0, 0.5));
  // D: along x but |dy| = 0.11: outside every tube.
  p.push_back(at(box, 15.0, 2.0, -10.0, 9.0, 9.0, 9.0));
  p.push_back(at(box, 17.0, 2.11, -10.0, 9.0, 9.0, 9.0));
  // E: along y with |dz| just above the tube radius: outside.
  p.push_back(at(box, 1.0, 1.0, 10.0, 9.0, 9.0, 9.0));
  p.push_back(at(box, 1.0, 3.5, 10.1000001, 9.0, 9.0, 9.0));

  CorrObserver corr(context(box, p.size()));
  corr.add_snapshot(delta, p);
  close_block(corr);
  auto C = [&](int g, int a, int b, double R) { return corr.C(g, a, b, static_cast<std::size_t>(std::lround(R / 0.1))); };
  auto pairs = [&](int g, double R) { return corr.pairs(g, static_cast<std::size_t>(std::lround(R / 0.1))); };
  // Only the three pairs A, B, C are counted, each as two ordered pairs.
  double total[3] = {0, 0, 0};
  for (int g = 0; g < 3; ++g)
    for (std::size_t k = 0; k < corr.points(g); ++k) total[g] += corr.pairs(g, k);
  EXPECT_EQ(total[0], 4.0);
  EXPECT_EQ(total[1], 0.0);
  EXPECT_EQ(total[2], 2.0);
  EXPECT_EQ(pairs(0, 2.0), 2.0);
  EXPECT_EQ(pairs(0, 3.0), 2.0);
  EXPECT_EQ(pairs(2, 5.0), 2.0);
  const double ca[3] = {1, 2, 3}, cb[3] = {4, 5, 6};
  const double cc[3] = {-1, 0.5, 2}, cd[3] = {3, -2, 1};
  const double ce[3] = {2, 2, 2}, cf[3] = {-1, 1, 0.5};
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) {
      EXPECT_NEAR(C(0, a, b, 2.0).value, 0.5 * (ca[a] * cb[b] + cb[a] * ca[b]), 1e-12) << a << b;
      EXPECT_NEAR(C(0, a, b, 3.0).value, 0.5 * (cc[a] * cd[b] + cd[a] * cc[b]), 1e-12) << a << b;
      EXPECT_NEAR(C(2, a, b, 5.0).value, 0.5 * (ce[a] * cf[b] + cf[a] * ce[b]), 1e-12) << a << b;
    }
  EXPECT_TRUE(std::isnan(C(0, 0, 0, 4.0).value));  // no pair: undefined
  // R range per direction: min(10, L/2 - 0.05).
  EXPECT_EQ(corr.points(0), 100u);  // R = 0 .. 9.9
  EXPECT_EQ(corr.points(1), 50u);   // R = 0 .. 4.9
  EXPECT_EQ(corr.points(2), 101u);  // R = 0 .. 10
}

// --- brute-force references with edmd::minimum_image --------------------------------------

struct Brute {
  std::vector<double> rdf;                          // per rdf bin
  std::vector<double> den[3];                       // [g][k]
  std::vector<std::vector<double>> num[3];          // [g][k][3a+b]
};

Brute brute(const Box& box, double delta, const std::vector<Particle>& p, const RdfObserver& rdf,
            const CorrObserver& corr) {
  Brute B;
  B.rdf.assign(rdf.bins(), 0.0);
  for (int g = 0; g < 3; ++g) {
    B.den[g].assign(corr.points(g), 0.0);
    B.num[g].assign(corr.points(g), std::vector<double>(9, 0.0));
  }
  const auto& e = rdf.edges();
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      double d[3] = {p[i].x - p[j].x, p[i].y - p[j].y, p[i].z - p[j].z}, dvx = 0.0;
      minimum_image(box, delta, d[0], d[1], d[2], dvx);
      const double r = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
      for (std::size_t k = 0; k < rdf.bins(); ++k)
        if (r >= e[k] && r < e[k + 1]) B.rdf[k] += 1.0;
      const double ci[3] = {peculiar_vx(box, p[i]), p[i].vy, p[i].vz};
      const double cj[3] = {peculiar_vx(box, p[j]), p[j].vy, p[j].vz};
      for (int g = 0; g < 3; ++g) {
        bool in = true;
        for (int q = 0; q < 3; ++q)
          if (q != g && !(std::abs(d[q]) < 0.1)) in = false;
        if (!in) continue;
        for (std::size_t k = 0; k < corr.points(g); ++k)
          if (std::abs(corr.R(k) - std::abs(d[g])) < 0.05) {
            B.den[g][k] += 2.0;
            for (int a = 0; a < 3; ++a)
              for (int b = 0; b < 3; ++b) B.num[g][k][3 * a + b] += ci[a] * cj[b] + cj[a] * ci[b];
          }
      }
    }
  return B;
}

// The resolution --target-error reads from corr: per direction, the amplitude of C^(g)_gg over
// 1 <= R <= 4 and its largest error over 0.5 <= R <= 4, bins without pairs left out.
TEST(Corr, AccuracyEstimateIsAmplitudeAndLargestErrorOfTheLongitudinalCurves) {
  const Box box{{12.0, 12.0, 12.0}, 1.0};
  Rng rng(5);
  CorrObserver corr(context(box, 700));
  const ScalarsObserver scalars(box, 700, 0.0, 1);
  for (int b = 0; b < 8; ++b) {
    auto p = test::random_insertion(box, 700, rng);
    for (auto& q : p) {
      q.vx = rng.normal() + box.shear_rate * q.z;
      q.vy = rng.normal();
      q.vz = rng.normal();
    }
    corr.add_snapshot(0.0, p);
    close_block(corr);
  }
  const auto est = corr.accuracy_estimates(scalars);
  ASSERT_EQ(est.size(), 3u);
  for (int g = 0; g < 3; ++g) {
    double amplitude = 0.0, noise = 0.0;
    int used = 0;
    for (std::size_t k = 0; k < corr.points(g); ++k) {
      const double R = corr.R(k);
      const Estimate c = corr.C(g, g, g, k);
      if (R < 0.5 - 1e-9 || R > 4.0 + 1e-9 || std::isnan(c.value)) continue;
      ++used;
      if (R >= 1.0 - 1e-9) amplitude = std::max(amplitude, std::abs(c.value));
      noise = std::max(noise, c.error);
    }
    EXPECT_GT(used, 20) << g;
    EXPECT_EQ(est[g].name, std::string("corr_resolution_") + "xyz"[g]);
    EXPECT_EQ(est[g].estimate.value, amplitude) << g;
    EXPECT_EQ(est[g].estimate.error, noise) << g;
    EXPECT_GT(noise, 0.0);
    // Uncorrelated velocities: the amplitude is noise, a few errors at most.
    EXPECT_LT(amplitude, 6.0 * noise) << g;
  }
}

TEST(PairSearch, RdfAndCorrMatchBruteForceAcrossTheShearedBoundary) {
  // Random points, no hard core (the observers do not care), dense enough that the thin tubes
  // hold pairs, in a box whose edges exercise the wrap of the cell grids.
  const Box box{{9.0, 8.5, 11.0}, 1.0};
  Rng rng(7);
  for (double delta : {0.0, 3.7, 8.95}) {
    std::vector<Particle> p;
    p.reserve(3000);
    for (int i = 0; i < 3000; ++i)
      p.push_back(at(box, 9.0 * rng.uniform(), 8.5 * rng.uniform(), 11.0 * (rng.uniform() - 0.5), rng.normal(),
                     rng.normal(), rng.normal()));
    RdfParams rp;
    rp.r_min = 0.0;
    rp.r_fine = 1.1;
    rp.fine_bin = 0.01;
    rp.coarse_bin = 0.1;
    RdfObserver rdf(context(box, p.size()), rp);
    CorrObserver corr(context(box, p.size()));
    rdf.add_snapshot(delta, p);
    corr.add_snapshot(delta, p);
    close_block(rdf);
    close_block(corr);
    ASSERT_NEAR(rdf.r_max(), 4.0, 1e-12);
    const Brute B = brute(box, delta, p, rdf, corr);
    const auto counts = rdf.counts();
    double total = 0.0;
    for (std::size_t k = 0; k < rdf.bins(); ++k) {
      EXPECT_EQ(counts[k], B.rdf[k]) << "delta " << delta << " bin " << k;
      total += counts[k];
    }
    EXPECT_GT(total, 1e5);
    double tube = 0.0;
    for (int g = 0; g < 3; ++g)
      for (std::size_t k = 0; k < corr.points(g); ++k) {
        ASSERT_EQ(corr.pairs(g, k), B.den[g][k]) << "delta " << delta << " g " << g << " k " << k;
        tube += B.den[g][k];
        if (B.den[g][k] == 0.0) continue;
        for (int a = 0; a < 3; ++a)
          for (int b = 0; b < 3; ++b)
            EXPECT_NEAR(corr.C(g, a, b, k).value, B.num[g][k][3 * a + b] / B.den[g][k], 1e-10);
      }
    EXPECT_GT(tube, 500.0);
  }
}

TEST(Rdf, IdealGasIsOneAndContactBinStartsAtOne) {
  const Box box{{12.0, 12.0, 12.0}, 0.0};
  Rng rng(3);
  const std::size_t n = 2000;
  RdfParams rp;
  rp.fine_bin = 0.01;
  RdfObserver rdf(context(box, n), rp);
  for (int b = 0; b < 10; ++b) {
    for (int s = 0; s < 5; ++s) {
      std::vector<Particle> p;
      for (std::size_t i = 0; i < n; ++i)
        p.push_back(at(box, 12 * rng.uniform(), 12 * rng.uniform(), 12 * (rng.uniform() - 0.5), 0, 0, 0));
      rdf.add_snapshot(0.0, p);
    }
    close_block(rdf);
  }
  EXPECT_NEAR(rdf.edges()[rdf.contact_bin()], 1.0, 1e-12);
  const auto g = rdf.g();
  double chi2 = 0.0;
  std::size_t m = 0;
  for (std::size_t k = 0; k < rdf.bins(); ++k) {
    if (rdf.edges()[k] < 1.0) continue;
    chi2 += std::pow((g[k].value - 1.0) / g[k].error, 2);
    ++m;
  }
  EXPECT_LT(chi2 / static_cast<double>(m), 1.5);
  EXPECT_GT(chi2 / static_cast<double>(m), 0.5);
}

// --- uniformity verdict --------------------------------------------------------------------

enum class Shape { uniform, density_band, shear_band, wandering_cluster, weak_modulation };

ProfileObserver::Profiles profile_of(Shape shape, std::uint64_t seed) {
  const Box box{{10.0, 10.0, 40.0}, 1.0};
  const std::size_t n = 2000;
  ProfileObserver prof(context(box, n));
  Rng rng(seed);
  for (int b = 0; b < 20; ++b) {
    for (int s = 0; s < 5; ++s) {
      const double centre = 40.0 * (rng.uniform() - 0.5);
      std::vector<Particle> p;
      for (std::size_t i = 0; i < n; ++i) {
        double z = 40.0 * (rng.uniform() - 0.5);
        if ((shape == Shape::density_band || shape == Shape::wandering_cluster) && rng.uniform() < 0.3) {
          const double c = shape == Shape::density_band ? 0.0 : centre;
          z = wrap_periodic(c + 8.0 * (rng.uniform() - 0.5) + 20.0, 40.0) - 20.0;
        }
        double cx = rng.normal();
        if (shape == Shape::shear_band) cx += z > 0.0 ? 0.5 : -0.5;
        if (shape == Shape::weak_modulation) cx += 0.16 * std::sin(2.0 * std::numbers::pi * z / 40.0);
        p.push_back(at(box, 10 * rng.uniform(), 10 * rng.uniform(), z, cx, rng.normal(), rng.normal()));
      }
      prof.add_snapshot(p);
    }
    close_block(prof);
  }
  return prof.profiles();
}

TEST(Uniformity, UniformConfigurationsPass) {
  for (std::uint64_t seed : {1, 2, 3}) {
    const auto pr = profile_of(Shape::uniform, seed);
    EXPECT_TRUE(pr.uniform) << "seed " << seed << " nu " << pr.uniformity_nu << " ux " << pr.uniformity_ux
                            << " modes " << pr.uniformity_mode_density << " " << pr.uniformity_mode_velocity;
    EXPECT_EQ(pr.batches, 20u);
    EXPECT_NEAR(pr.T[3], 1.0, 0.1);
  }
}

TEST(Uniformity, DensityBandIsFlagged) {
  const auto pr = profile_of(Shape::density_band, 4);
  EXPECT_FALSE(pr.uniform);
  EXPECT_GT(pr.uniformity_nu, 20.0);
  EXPECT_GT(pr.uniformity_mode_density, 0.05);
}

TEST(Uniformity, ShearBandIsFlagged) {
  const auto pr = profile_of(Shape::shear_band, 5);
  EXPECT_FALSE(pr.uniform);
  EXPECT_GT(pr.uniformity_ux, 20.0);
  EXPECT_LT(pr.uniformity_nu, 5.0);
}

TEST(Uniformity, WeakResolvedModulationIsNoBand) {
  // +-0.16 in u_x - gammadot z (0.4% of gammadot Lz): many errors away from zero, below the floor.
  const auto pr = profile_of(Shape::weak_modulation, 7);
  EXPECT_GT(pr.uniformity_ux, 5.0);
  EXPECT_LT(pr.uniformity_ux_relative, 0.01);
  EXPECT_TRUE(pr.uniform);
}

TEST(Uniformity, WanderingClusterIsFlaggedByItsModes) {
  const auto pr = profile_of(Shape::wandering_cluster, 6);
  EXPECT_FALSE(pr.uniform);
  EXPECT_GT(pr.uniformity_mode_density, 0.1);
}

// --- with the engine -----------------------------------------------------------------------

struct Engine {
  Box box;
  std::vector<Particle> p;
};

Engine sheared_state() {
  Engine e;
  Rng rng(11);
  e.box = Box{{8.0, 8.0, 8.0}, 1.0};
  e.p = test::fcc(e.box, 5, rng);  // 500 spheres, nu ~ 0.51
  test::thermalise(e.box, e.p, 2.0, rng);
  return e;
}

TEST(Observers, AttachingThemLeavesTheTrajectoryBitForBitUnchanged) {
  const Engine e = sheared_state();
  const DynamicsParams dp{.restitution = 0.9};
  auto run = [&](bool with) {
    Simulation sim(e.box, e.p, dp);
    ScalarsObserver scalars(e.box, e.p.size(), sim.time(), 500);
    sim.add_collision_observer(&scalars);
    sim.add_sample_observer(&scalars);
    sim.set_sample_interval(0.01);
    std::vector<std::unique_ptr<MeasurementObserver>> extra;
    if (with) {
      ObserverContext ctx = context(e.box, e.p.size(), 500);
      ctx.restitution = 0.9;
      for (const auto& o : observer_catalogue()) {
        extra.push_back(make_observer(o.name, ctx));
        if (extra.back()->wants_collisions()) sim.add_collision_observer(extra.back().get());
        if (extra.back()->wants_samples()) sim.add_sample_observer(extra.back().get());
      }
    }
    sim.run(StopCondition{.collisions = 20000});
    sim.synchronise();
    return sim.particles();
  };
  const auto a = run(false);
  const auto b = run(true);
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(Particle)), 0);
}

TEST(Observers, BlocksLineUpWithTheScalars) {
  const Engine e = sheared_state();
  Simulation sim(e.box, e.p, DynamicsParams{.restitution = 0.9});
  ScalarsObserver scalars(e.box, e.p.size(), sim.time(), 777);
  ObserverContext ctx = context(e.box, e.p.size(), 777);
  ctx.restitution = 0.9;
  ctx.t_start = sim.time();
  TcollObserver tcoll(ctx);
  ProfileObserver prof(ctx);
  for (Observer* o : std::initializer_list<Observer*>{&scalars, &tcoll, &prof}) sim.add_collision_observer(o);
  sim.add_sample_observer(&scalars);
  sim.add_sample_observer(&prof);
  sim.set_sample_interval(0.005);
  sim.run(StopCondition{.collisions = 777 * 9 + 123});
  scalars.finish(sim.time());
  tcoll.finish(sim.time());
  prof.finish(sim.time());
  ASSERT_EQ(scalars.sums().blocks(), 10u);
  ASSERT_EQ(tcoll.sums().blocks(), 10u);
  ASSERT_EQ(prof.sums().blocks(), 10u);
  for (std::size_t b = 0; b < 10; ++b) {
    EXPECT_EQ(scalars.sums().block(b)[ScalarsObserver::kCollisions], tcoll.sums().block(b)[TcollObserver::kCollisions]);
    EXPECT_EQ(scalars.block_end_times()[b], tcoll.block_end_times()[b]);
    EXPECT_EQ(scalars.block_end_times()[b], prof.block_end_times()[b]);
  }
  // The Gamma identity of the paper, Eq. (GammaEx), to round-off.
  const auto r = tcoll.results(scalars);
  auto find = [&](const std::string& n) {
    for (const auto& x : r)
      if (x.name == n) return x.estimate;
    ADD_FAILURE() << n;
    return Estimate{};
  };
  const double gamma = scalars.sums().estimate([&](const double* s) { return scalars.dissipation_rate(s); }).value;
  EXPECT_NEAR(find("dissipation_rate_tcoll").value, gamma, 1e-12 * gamma);
}

// The pair memory against a map of every pair's last collision: many partners per particle (the
// inline slots overflow), repeats at random gaps around the memory time, sweeps in between.
TEST(Cn, PairMemoryMatchesAMapOfLastCollisions) {
  const Box box{{10.0, 10.0, 10.0}, 1.0};
  CnParams cp;
  cp.calibration_collisions = 1;
  cp.bins = 4;
  cp.width_over_sqrt_t = 1.0;  // c_n = -1: T_cal = 1/4, width 1/2, every speed in bin 2
  const std::size_t n = 40;
  ObserverContext ctx = context(box, n, 1u << 30);
  CnObserver cn(ctx, cp);
  Rng rng(11);
  std::map<std::pair<std::uint32_t, std::uint32_t>, double> last;
  double t = 0.0, eligible = 0.0, interval = 0.0, all = 0.0;
  std::size_t peak = 0;
  for (int k = 0; k < 20000; ++k) {
    t += 0.004 * rng.uniform();
    // Particles 0..3 collide with everybody (their slots overflow), the rest with a few.
    const auto i = static_cast<std::uint32_t>(rng.uniform() < 0.5 ? rng.uniform() * 4 : rng.uniform() * n);
    auto j = static_cast<std::uint32_t>(rng.uniform() * n);
    if (j == i) j = (j + 1) % n;
    Collision c;
    c.i = i;
    c.j = j;
    c.t = t;
    c.cn = -1.0;
    cn.on_collision(c);
    const auto key = std::minmax(i, j);
    const auto it = last.find(key);
    all += 1.0;
    if (t >= 1.0) {
      eligible += 1.0;
      if (it == last.end() || t - it->second > 1.0) interval += 1.0;
    }
    last[key] = t;
    std::size_t live = 0;
    for (const auto& [pair, tl] : last) live += t - tl <= 1.0 ? 1 : 0;
    peak = std::max(peak, live);
  }
  cn.finish(t);
  const auto h_all = cn.histogram(false), h_in = cn.histogram(true);
  EXPECT_EQ(h_all.collisions, all);
  EXPECT_EQ(h_in.collisions, interval);
  EXPECT_GT(interval, 0.1 * eligible);  // both kinds occur
  EXPECT_LT(interval, 0.9 * eligible);
  EXPECT_GE(cn.memory_peak(), peak);        // nothing within the memory time is forgotten
  EXPECT_LE(cn.memory_peak(), 3 * peak);   // and older pairs are swept
}

// The vector forms of the slot-line look-up and sweep (SSE2 in the baseline build, AVX2 in the
// v3/v4 builds: observers_test_v3/_v4) against the scalar references, bit for bit, on random lines
// with free slots, the key present or absent, and times exactly at the memory boundary in float
// and in double arithmetic.
TEST(Cn, SlotLineMasksAndSweepMatchTheScalarReference) {
  using S = CnObserver::Slots;
  Rng rng(23);
  const double memory = 1.0;
  int boundary = 0;
  for (int trial = 0; trial < 20000; ++trial) {
    S l{};
    // Multiples of 1/64: rel - memory is exact in float, so the boundary is hit exactly in both.
    const double rel = std::floor(80.0 * rng.uniform()) / 64.0;
    const auto key = static_cast<std::uint32_t>(rng.uniform() * 12);
    for (std::uint32_t s = 0; s < CnObserver::kSlots; ++s) {
      const double u = rng.uniform();
      if (u < 0.25) {
        l.partner[s] = CnObserver::kEmpty;
        l.t[s] = -std::numeric_limits<float>::infinity();
        continue;
      }
      l.partner[s] = static_cast<std::uint32_t>(rng.uniform() * 12);
      // A quarter of the slots exactly one memory time before `rel` (the boundary of both tests).
      const double t = u < 0.45 ? rel - memory : rel - 1.5 * memory * rng.uniform();
      l.t[s] = static_cast<float>(t);
      boundary += u < 0.45 ? 1 : 0;
    }
    const auto a = CnObserver::line_masks(l, key, rel, memory);
    const auto b = CnObserver::line_masks_reference(l, key, rel, memory);
    ASSERT_EQ(a.hit, b.hit) << trial;
    ASSERT_EQ(a.free, b.free) << trial;
    ASSERT_EQ(a.old, b.old) << trial;
    ASSERT_EQ(a.recent, b.recent) << trial;
    S v = l, r = l;
    // Every third sweep exactly one memory time after a slot's time (the boundary of its test).
    const auto s0 = static_cast<std::uint32_t>(trial) % CnObserver::kSlots;
    const double shift = trial % 3 == 0 && l.partner[s0] != CnObserver::kEmpty
                             ? static_cast<double>(l.t[s0]) + memory
                             : 0.5 * rng.uniform() + (trial % 7 == 0 ? 0.0 : 0.25);
    ASSERT_EQ(CnObserver::sweep_line(v, shift, memory), CnObserver::sweep_line_reference(r, shift, memory)) << trial;
    // Bit for bit, floats included (-inf, -0): member comparison would call -0 == +0 equal.
    ASSERT_EQ(std::memcmp(&v, &r, sizeof v), 0) << trial;  // NOLINT(bugprone-suspicious-memory-comparison)
  }
  EXPECT_GT(boundary, 10000);
  // The masks mean what they say on one hand-made line.
  S l{};
  for (std::uint32_t s = 0; s < CnObserver::kSlots; ++s) {
    l.partner[s] = s < 6 ? s + 10 : CnObserver::kEmpty;
    l.t[s] = s < 6 ? 0.25f * static_cast<float>(s) : -std::numeric_limits<float>::infinity();
  }
  const auto m = CnObserver::line_masks(l, 13, 1.6, 1.0);  // slot 3 holds 13; t = 0, .25, .5 are older than 0.6
  EXPECT_EQ(m.hit, 1u << 3);
  EXPECT_EQ(m.free, 0xC0u);
  EXPECT_EQ(m.old, 0xC7u);
  EXPECT_EQ(m.recent, 0x38u);
  S w = l;
  EXPECT_EQ(CnObserver::sweep_line(w, 1.3, 1.0), 2u);  // t = 0 and 0.25 are older than 1 at 1.3
  EXPECT_EQ(w.partner[0], CnObserver::kEmpty);
  EXPECT_EQ(w.partner[1], CnObserver::kEmpty);
  EXPECT_EQ(w.partner[2], 12u);
  EXPECT_EQ(w.t[2], static_cast<float>(0.5 - 1.3));  // re-based on 1.3
  EXPECT_EQ(w.t[0], -std::numeric_limits<float>::infinity());
  EXPECT_EQ(w.partner[6], CnObserver::kEmpty);
}

TEST(Cn, PairMemoryForgetsPairsOlderThanTheTimeUnit) {
  const Box box{{10.0, 10.0, 10.0}, 1.0};
  CnParams cp;
  cp.calibration_collisions = 1;
  ObserverContext ctx = context(box, 4, 1000);
  CnObserver cn(ctx, cp);
  auto hit = [&](std::uint32_t i, std::uint32_t j, double t, double cnv) {
    Collision c;
    c.i = i;
    c.j = j;
    c.t = t;
    c.cn = cnv;
    cn.on_collision(c);
  };
  hit(0, 1, 0.5, -1.0);   // warm-up: P_all only
  hit(1, 0, 1.2, -1.0);   // 0.7 after the last one: a repeat, not in P_interval
  hit(2, 3, 1.3, -2.0);   // new pair: in P_interval
  hit(0, 1, 2.5, -3.0);   // 1.3 after the last: in P_interval
  hit(0, 2, 2.6, -1.0);   // new pair, and pair (2, 3) is forgotten now: 1.3 > 1 since
  EXPECT_LE(cn.memory_entries(), 2u);
  cn.finish(3.0);
  const auto all = cn.histogram(false), in = cn.histogram(true);
  EXPECT_EQ(all.collisions, 5.0);
  EXPECT_EQ(in.collisions, 3.0);
  double s = 0.0;
  for (std::size_t k = 0; k < in.density.size(); ++k) s += in.density[k] * cn.bin_width();
  EXPECT_NEAR(s, 1.0, 1e-12);
}

TEST(Cn, CheckpointWithAPartnerThatIsNoParticleIsRefused) {
  const Box box{{10.0, 10.0, 10.0}, 1.0};
  CnParams cp;
  cp.calibration_collisions = 1;
  const ObserverContext ctx = context(box, 4, 1000);
  CnObserver cn(ctx, cp);
  for (std::uint32_t k = 0; k < 3; ++k) {
    Collision c;
    c.i = k;
    c.j = k + 1;
    c.t = 0.1 * (k + 1);
    c.cn = -1.0;
    cn.on_collision(c);
  }
  ckpt::Writer w;
  cn.save_state(w, "cn/");
  {
    CnObserver back(ctx, cp);
    EXPECT_NO_THROW(back.load_state(ckpt::Reader(w.payload(), "valid"), "cn/"));
  }
  const ckpt::Reader r(w.payload(), "valid");
  ASSERT_TRUE(r.has("cn/slot_partner"));
  auto partner = r.get<std::uint32_t>("cn/slot_partner");
  const auto used = std::find_if(partner.begin(), partner.end(), [](std::uint32_t p) { return p != 0xFFFFFFFFu; });
  ASSERT_NE(used, partner.end());
  *used = 4;  // no particle of 4
  w.put("cn/slot_partner", partner);  // the last entry of a key is the one read
  CnObserver tampered(ctx, cp);
  EXPECT_THROW(tampered.load_state(ckpt::Reader(w.payload(), "tampered"), "cn/"), IoError);
}

TEST(Registry, KnowsTheFiveObserversAndRejectsOthers) {
  std::vector<std::string> names;
  for (const auto& o : observer_catalogue()) names.push_back(o.name);
  EXPECT_EQ(names, (std::vector<std::string>{"tcoll", "cn", "rdf", "corr", "profile"}));
  const Box box{{10.0, 10.0, 10.0}, 1.0};
  EXPECT_THROW(make_observer("nope", context(box, 10)), InputError);
  EXPECT_FALSE(make_observer("tcoll", context(box, 10))->wants_samples());
  EXPECT_TRUE(make_observer("rdf", context(box, 10))->wants_samples());
}

}  // namespace
}  // namespace edmd
