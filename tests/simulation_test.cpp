// Physics of the engine: exact conservation laws and identities, and known results
// (Carnahan–Starling, the collision-frequency identity, Haff's law).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

#include "edmd/error.hpp"
#include "edmd/observers/scalars.hpp"
#include "edmd/prepare.hpp"
#include "edmd/simulation.hpp"
#include "edmd/theory.hpp"

namespace edmd {
namespace {

std::vector<Particle> prepared(const Box& box, double nu, std::uint64_t seed, double T0) {
  Rng rng(seed);
  auto p = compress_lubachevsky_stillinger(box, particle_count(box, nu), rng, 0.05);
  impose_shear_flow(box, p, T0, rng);
  return p;
}

double peculiar_ke(const Simulation& sim) {
  double k = 0.0;
  for (const auto& a : sim.particles()) {
    const double cx = peculiar_vx(sim.box(), a);
    k += 0.5 * (cx * cx + a.vy * a.vy + a.vz * a.vz);
  }
  return k;
}

double min_distance_brute_force(const Simulation& sim) {
  const auto& p = sim.particles();
  double best = 1e300;
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      double dx = p[i].x - p[j].x, dy = p[i].y - p[j].y, dz = p[i].z - p[j].z, dvx = 0.0;
      minimum_image(sim.box(), sim.delta(), dx, dy, dz, dvx);
      best = std::min(best, std::sqrt(dx * dx + dy * dy + dz * dz));
    }
  return best;
}

struct CollisionChecks : Observer {
  double min_r = 1e300;
  double max_rule_error = 0.0;
  double sum_dE = 0.0;
  std::uint64_t approaching = 0, total = 0;
  void on_collision(const Collision& c) override {
    min_r = std::min(min_r, c.r);
    // Pair kinetic energy change from the momentum transfer: dp.dv + |dp|^2 (m = 1).
    const double dke = c.dp[0] * c.dv[0] + c.dp[1] * c.dv[1] + c.dp[2] * c.dv[2] +
                       c.dp[0] * c.dp[0] + c.dp[1] * c.dp[1] + c.dp[2] * c.dp[2];
    max_rule_error = std::max(max_rule_error, std::abs(-dke - c.dE) / std::max(1e-300, c.dE + 1e-16));
    sum_dE += c.dE;
    approaching += c.cn < 0.0;
    ++total;
  }
};

TEST(Conservation, MomentumUnderShearAccountingForBoundaryJumps) {
  const Box box{{8.0, 6.0, 10.0}, 1.0};
  Simulation sim(box, prepared(box, 0.35, 1, 1.0), DynamicsParams{.restitution = 0.8});
  auto momentum = [&] {
    std::array<double, 3> m{0, 0, 0};
    for (const auto& a : sim.particles()) {
      m[0] += a.vx;
      m[1] += a.vy;
      m[2] += a.vz;
    }
    return m;
  };
  const auto m0 = momentum();
  sim.run(StopCondition{.collisions = 50000});
  const auto m1 = momentum();
  const double n = static_cast<double>(sim.size());
  ASSERT_GT(sim.counts().boundary_crossings, 100u);
  EXPECT_NEAR(m1[0], m0[0] - box.image_velocity() * static_cast<double>(sim.counts().boundary_net_up), 1e-12 * n * 10);
  EXPECT_NEAR(m1[1], m0[1], 1e-12 * n);
  EXPECT_NEAR(m1[2], m0[2], 1e-12 * n);
}

TEST(Conservation, KineticEnergyOverMillionElasticCollisions) {
  const Box box{{10.0, 10.0, 10.0}, 0.0};
  Simulation sim(box, prepared(box, 0.40, 2, 1.0), DynamicsParams{.restitution = 1.0});
  const double k0 = peculiar_ke(sim);
  sim.run(StopCondition{.collisions = 1000000});
  EXPECT_NEAR(peculiar_ke(sim) / k0, 1.0, 1e-10);
}

TEST(Conservation, EnergyLostPerCollisionIsTheRule) {
  const Box box{{9.0, 9.0, 9.0}, 0.0};
  const double e = 0.8;
  Simulation sim(box, prepared(box, 0.30, 3, 1.0), DynamicsParams{.restitution = e});
  CollisionChecks chk;
  sim.add_collision_observer(&chk);
  const double k0 = peculiar_ke(sim);
  sim.run(StopCondition{.collisions = 100000});
  EXPECT_LT(chk.max_rule_error, 1e-9);
  EXPECT_EQ(chk.approaching, chk.total);
  // Unsheared: the kinetic energy falls by exactly the sum of (1 - e^2) cn^2 / 4.
  EXPECT_NEAR(k0 - peculiar_ke(sim), chk.sum_dE, 1e-10 * k0);
}

TEST(Conservation, NoPairCloserThanSigma) {
  for (auto [nu, e, rate] : {std::tuple{0.50, 1.0, 0.0}, {0.55, 0.7, 1.0}, {0.58, 0.92, 1.0}}) {
    const Box box{{8.0, 8.0, 8.0}, rate};
    Simulation sim(box, prepared(box, nu, 4, 1.0), DynamicsParams{.restitution = e});
    CollisionChecks chk;
    sim.add_collision_observer(&chk);
    EXPECT_GT(min_distance_brute_force(sim), 1.0 - 1e-9);
    sim.run(StopCondition{.collisions = 300000});
    EXPECT_GT(chk.min_r, 1.0 - 1e-9) << nu << " " << e;
    EXPECT_GT(min_distance_brute_force(sim), 1.0 - 1e-9) << nu << " " << e;
  }
}

// A Simulation started from another one's synchronised particles, time and offset holds the same
// state: the records' local times (the first engine's clock, not re-based here since it takes no
// samples) must not move them. Without the reset in the constructor every particle went back
// along its path by v t (and the restarted flow ran ~5x hotter).
TEST(Restart, FromAnotherSimulationsParticlesKeepsTheState) {
  const Box box{{12, 8, 16}, 1.0};
  Simulation a(box, prepared(box, 0.30, 5, 1.0), DynamicsParams{.restitution = 0.9});
  a.run(StopCondition{.time = 7.5});
  a.synchronise();
  ASSERT_GT(a.particles()[0].t, 1.0);  // what the constructor has to ignore
  const double ke = peculiar_ke(a);
  Simulation b(box, a.particles(), DynamicsParams{.restitution = 0.9}, a.time(), a.delta());
  b.synchronise();
  EXPECT_EQ(b.time(), a.time());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(b.particles()[i].x, a.particles()[i].x) << i;
    EXPECT_EQ(b.particles()[i].y, a.particles()[i].y) << i;
    EXPECT_EQ(b.particles()[i].z, a.particles()[i].z) << i;
  }
  EXPECT_GT(min_distance_brute_force(b), 1.0 - 1e-9);
  // The same flow afterwards: both run on (different list histories, so not bit for bit) and
  // keep the same temperature within the fluctuations of a short run.
  a.run(StopCondition{.time = a.time() + 2.0});
  b.run(StopCondition{.time = b.time() + 2.0});
  a.synchronise();
  b.synchronise();
  EXPECT_NEAR(peculiar_ke(b) / peculiar_ke(a), 1.0, 0.15) << "kinetic energy at the restart " << ke;
}

TEST(Preparation, CompressionReachesDensePackingWithoutOverlap) {
  const Box box{{12.0, 12.0, 12.0}, 0.0};
  Rng rng(5);
  const std::size_t n = particle_count(box, 0.62);
  auto p = compress_lubachevsky_stillinger(box, n, rng, 0.05);
  ASSERT_EQ(p.size(), n);
  Simulation sim(box, p, DynamicsParams{});
  EXPECT_GT(min_distance_brute_force(sim), 1.0 - 1e-9);
}

// Steady shear: the energy balance S gammadot = Gamma, and the sign of Sigma_xz.
TEST(SteadyShear, EnergyBalance) {
  const Box box{{10.0, 10.0, 12.0}, 1.0};
  Simulation sim(box, prepared(box, 0.30, 6, 10.0), DynamicsParams{.restitution = 0.9});
  sim.run(StopCondition{.time = 30.0});
  const std::size_t n = sim.size();
  const std::uint64_t total = 3000 * n / 2;
  ScalarsObserver obs(box, n, sim.time(), total / 40);
  sim.add_collision_observer(&obs);
  sim.add_sample_observer(&obs);
  sim.set_sample_interval(0.01);
  sim.run(StopCondition{.collisions = total});
  obs.finish(sim.time());
  const auto r = obs.results();
  auto get = [&](const std::string& name) {
    for (const auto& x : r)
      if (x.name == name) return x.estimate;
    ADD_FAILURE() << name;
    return Estimate{};
  };
  const Estimate sxz = get("pressure_xz"), gam = get("dissipation_rate"), bal = get("energy_balance");
  std::printf("shear: Sigma_xz %.5g +- %.3g, Gamma %.5g +- %.3g, S-Gamma %.3g +- %.3g\n", sxz.value, sxz.error, gam.value,
              gam.error, bal.value, bal.error);
  EXPECT_LT(sxz.value, 0.0);
  EXPECT_GT(sxz.value / sxz.error, -1e3);
  EXPECT_LT(gam.error / gam.value, 0.02);  // the balance test below must be sharp
  EXPECT_LT(std::abs(bal.value), 3.5 * bal.error) << "S gammadot - Gamma = " << bal.value << " +- " << bal.error;
}

// Elastic spheres under shear heat up: d(KE)/dt = -Sigma_xz gammadot V exactly.
TEST(SteadyShear, ElasticViscousHeating) {
  const Box box{{10.0, 10.0, 12.0}, 1.0};
  Simulation sim(box, prepared(box, 0.30, 7, 1.0), DynamicsParams{.restitution = 1.0});
  sim.run(StopCondition{.time = 0.5});
  const double k0 = peculiar_ke(sim), t0 = sim.time();
  ScalarsObserver obs(box, sim.size(), sim.time(), 0, 25);
  sim.add_collision_observer(&obs);
  sim.add_sample_observer(&obs);
  sim.set_sample_interval(0.0005);
  sim.run(StopCondition{.time = t0 + 1.0});
  obs.finish(sim.time());
  const double dk = peculiar_ke(sim) - k0;
  const Estimate sxz = obs.sums().estimate([&](const double* s) { return obs.stress(s, 0, 2); });
  const double predicted = -sxz.value * box.shear_rate * box.volume() * (sim.time() - t0);
  std::printf("heating: dKE %.6g predicted %.6g +- %.3g\n", dk, predicted, sxz.error * box.volume() * (sim.time() - t0));
  EXPECT_GT(dk, 0.0);
  // An identity for this trajectory, not a statistical statement: the collisional part is summed
  // exactly, the kinetic part is a Riemann sum over 2000 samples whose discretisation error is
  // bounded by ~(relative change of T over the interval) / 2000 < 1e-3.
  EXPECT_NEAR(dk / predicted, 1.0, 1e-3);
}

struct Equilibrium {
  double Z, Z_err, omega, omega_err, T;
};

Equilibrium equilibrium(double nu, std::uint64_t seed) {
  const Box box{{13.0, 13.0, 13.0}, 0.0};
  Simulation sim(box, prepared(box, nu, seed, 1.0), DynamicsParams{.restitution = 1.0});
  const std::size_t n = sim.size();
  sim.run(StopCondition{.collisions = 200 * n});
  const std::uint64_t total = 2000 * n;
  ScalarsObserver obs(box, n, sim.time(), total / 40);
  sim.add_collision_observer(&obs);
  sim.add_sample_observer(&obs);
  sim.set_sample_interval(0.05);
  sim.run(StopCondition{.collisions = total});
  obs.finish(sim.time());
  const double dens = static_cast<double>(n) / box.volume();
  const Estimate z = obs.sums().estimate([&](const double* s) {
    return (obs.stress(s, 0, 0) + obs.stress(s, 1, 1) + obs.stress(s, 2, 2)) / 3.0 / (dens * obs.temperature(s));
  });
  // The collision-frequency identity omega = 6 (Z - 1) sqrt(T / pi), as a ratio.
  const Estimate w = obs.sums().estimate([&](const double* s) {
    const double T = obs.temperature(s);
    const double zz = (obs.stress(s, 0, 0) + obs.stress(s, 1, 1) + obs.stress(s, 2, 2)) / 3.0 / (dens * T);
    return obs.collision_frequency(s) / (6.0 * (zz - 1.0) * std::sqrt(T / std::numbers::pi));
  });
  const Estimate t = obs.sums().estimate([&](const double* s) { return obs.temperature(s); });
  return {z.value, z.error, w.value, w.error, t.value};
}

TEST(Equilibrium, CarnahanStarlingAndCollisionFrequency) {
  for (double nu : {0.30, 0.45}) {
    const Equilibrium eq = equilibrium(nu, 8);
    const double zcs = (1 + nu + nu * nu - nu * nu * nu) / std::pow(1 - nu, 3);
    std::printf("nu %.2f: Z %.5f +- %.5f (CS %.5f), omega ratio %.5f +- %.5f\n", nu, eq.Z, eq.Z_err, zcs, eq.omega, eq.omega_err);
    EXPECT_NEAR(eq.Z / zcs, 1.0, 0.01) << "nu " << nu << " Z = " << eq.Z << " +- " << eq.Z_err << " CS " << zcs;
    EXPECT_LT(eq.Z_err / eq.Z, 0.003);
    EXPECT_NEAR(eq.omega, 1.0, 0.01) << "nu " << nu << " +- " << eq.omega_err;
    EXPECT_NEAR(eq.T, 1.0, 1e-9);  // elastic: the temperature is a constant of motion
  }
}

// Homogeneous cooling: T(t)^(-1/2) grows linearly with slope f3(nu) / (3 n) (Haff's law with the
// kinetic theory's cooling rate, g0 = Carnahan–Starling).
TEST(HomogeneousCooling, HaffsLaw) {
  const double nu = 0.10, e = 0.95;
  const Box box{{22.0, 22.0, 22.0}, 0.0};
  Simulation sim(box, prepared(box, nu, 9, 1.0), DynamicsParams{.restitution = e});
  ScalarsObserver obs(box, sim.size(), sim.time(), 0, 1);
  sim.add_collision_observer(&obs);
  sim.add_sample_observer(&obs);
  sim.set_sample_interval(0.5);
  sim.run(StopCondition{.time = 40.0});
  const auto& ends = obs.block_end_times();
  const auto temps = obs.sums().per_block([&](const double* s) { return obs.temperature(s); });
  // Least-squares line through (t, T^-1/2) after a short transient (velocity distribution settles).
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  int m = 0;
  for (std::size_t k = 0; k < ends.size(); ++k) {
    if (ends[k] < 2.0) continue;
    const double y = 1.0 / std::sqrt(temps[k]);
    sx += ends[k];
    sy += y;
    sxx += ends[k] * ends[k];
    sxy += ends[k] * y;
    ++m;
  }
  const double slope = (m * sxy - sx * sy) / (m * sxx - sx * sx);
  const double dens = static_cast<double>(sim.size()) / box.volume();
  const double nu_actual = dens * std::numbers::pi / 6.0;
  const double predicted = theory::f3(nu_actual, e, theory::g0_cs(nu_actual)) / (3.0 * dens);
  std::printf("Haff: slope %.5g theory %.5g ratio %.4f, T(end) %.3g\n", slope, predicted, slope / predicted, temps.back());
  EXPECT_GT(temps.back(), 0.1);  // still far from clustering
  EXPECT_LT(temps.back(), 0.5);  // but cooled substantially
  EXPECT_NEAR(slope / predicted, 1.0, 0.03) << "slope " << slope << " theory " << predicted;
}

}  // namespace
}  // namespace edmd
