// The fast engine against the brute-force reference: same pairs at the same times.
#include <gtest/gtest.h>

#include <cmath>
#include <fmt/format.h>

#include "edmd/simulation.hpp"
#include "reference_engine.hpp"
#include "test_configs.hpp"

namespace edmd {
namespace {

struct Recorder : Observer {
  std::vector<test::RefEvent> ev;
  void on_collision(const Collision& c) override { ev.push_back({c.i, c.j, c.t}); }
};

struct Case {
  const char* name;
  double nu;
  double e;
  double shear;
  int fcc_m;        // 0: random insertion
  std::size_t n;
  std::size_t events;
  EngineTuning tuning{};  // the neighbour-list knobs: any choice must give the same events
  double box_edge = 0;    // > 0: this cubic edge instead of the one from n and nu
};

class ReferenceEngineTest : public ::testing::TestWithParam<Case> {};

TEST_P(ReferenceEngineTest, SameCollisionSequence) {
  const Case k = GetParam();
  Rng rng(12345);
  const std::size_t n = k.fcc_m ? 4 * static_cast<std::size_t>(k.fcc_m * k.fcc_m * k.fcc_m) : k.n;
  const Box box = k.box_edge > 0 ? Box{{k.box_edge, k.box_edge, k.box_edge}, k.shear} : test::cubic_box(n, k.nu, k.shear);
  auto p = k.fcc_m ? test::fcc(box, k.fcc_m, rng) : test::random_insertion(box, n, rng);
  test::thermalise(box, p, 1.0, rng);

  // Hard-sphere dynamics is chaotic: round-off differences between two correct engines grow by a
  // factor ~(1 + 2 l/sigma) per collision, so independent runs drift apart after a few hundred
  // events. The reference therefore restarts from the engine's synchronised state every
  // `chunk` collisions and must find the same next events from scratch.
  constexpr std::size_t chunk = 200;
  Simulation sim(box, p, DynamicsParams{.restitution = k.e});
  sim.set_tuning(k.tuning);
  Recorder rec;
  sim.add_collision_observer(&rec);
  std::size_t done = 0;
  while (done < k.events) {
    sim.synchronise();
    test::ReferenceEngine ref(box, sim.particles(), k.e, sim.time(), sim.delta());
    rec.ev.clear();
    sim.run(StopCondition{.collisions = chunk});
    ASSERT_EQ(rec.ev.size(), chunk);
    for (std::size_t m = 0; m < chunk; ++m, ++done) {
      const test::RefEvent r = ref.step();
      const auto& g = rec.ev[m];
      const bool same_pair = (r.i == g.i && r.j == g.j) || (r.i == g.j && r.j == g.i);
      ASSERT_TRUE(same_pair) << fmt::format(
          "{}: collision {}: engine pair ({},{}) at t={:.15g}, reference ({},{}) at t={:.15g}", k.name, done, g.i,
          g.j, g.t, r.i, r.j, r.t);
      ASSERT_NEAR(g.t, r.t, 1e-9 * std::max(1.0, std::abs(r.t))) << k.name << " collision " << done;
    }
  }
  // The engine must also have exercised what it is meant to: list rebuilds, and under shear the
  // sheared boundary and the re-basing of the sheared frame.
  EXPECT_GT(sim.counts().list_rebuilds, 0u);
  if (k.shear != 0.0) {
    EXPECT_GT(sim.counts().boundary_crossings, 0u);
    EXPECT_GT(sim.counts().window_shifts, 0u);
  }
  if (k.tuning.list_lifetime > 0 && k.tuning.list_lifetime < 0.1) EXPECT_GT(sim.counts().list_expiries, 0u);
  if (k.tuning.sort_every > 0) {
    const double cpp = 2.0 * static_cast<double>(k.events) / static_cast<double>(n);  // collisions per particle
    EXPECT_GE(sim.reorderings(), static_cast<std::uint64_t>(cpp / k.tuning.sort_every));
    EXPECT_TRUE(sim.reordered());
  } else {
    EXPECT_EQ(sim.reorderings(), 0u);
  }
}

INSTANTIATE_TEST_SUITE_P(
    Systems, ReferenceEngineTest,
    ::testing::Values(Case{"elastic_dilute_periodic", 0.10, 1.0, 0.0, 0, 128, 3000},
                      Case{"inelastic_dilute_periodic", 0.10, 0.8, 0.0, 0, 128, 3000},
                      Case{"elastic_dense_periodic", 0.50, 1.0, 0.0, 3, 0, 3000},
                      Case{"inelastic_dense_sheared", 0.50, 0.9, 1.0, 3, 0, 3000},
                      Case{"elastic_dense_sheared", 0.45, 1.0, 2.0, 3, 0, 4000},
                      Case{"inelastic_dilute_sheared", 0.10, 0.7, 1.0, 0, 128, 3000},
                      Case{"elastic_dilute_sheared_fast", 0.15, 1.0, 3.0, 0, 200, 3000},
                      // Neighbour-list edge cases: thin and thick skins, lists that expire after a
                      // hundredth of a strain unit, the sheared frame re-based every 0.01 strain,
                      // tiny and huge grid cells, long strains across the sheared boundary at a
                      // high shear rate, and a box barely larger than the lists allow.
                      Case{"thin_skin_sheared", 0.45, 0.9, 1.0, 3, 0, 3000, EngineTuning{.skin = 0.03}},
                      Case{"thick_skin_sheared", 0.30, 0.9, 1.0, 3, 0, 3000, EngineTuning{.skin = 0.45}},
                      Case{"expiring_lists", 0.40, 0.8, 1.5, 3, 0, 3000,
                           EngineTuning{.list_lifetime = 0.01, .frame_period = 0.01}},
                      Case{"tiny_cells", 0.50, 0.9, 1.0, 3, 0, 2000, EngineTuning{.cell_width = 0.3}},
                      Case{"huge_cells", 0.50, 1.0, 0.0, 3, 0, 2000, EngineTuning{.cell_width = 3.0}},
                      Case{"long_strain_fast_shear", 0.10, 0.95, 8.0, 0, 150, 6000},
                      Case{"small_box_sheared", 0.30, 0.9, 1.0, 0, 40, 3000, EngineTuning{}, 4.6},
                      Case{"small_box_periodic", 0.35, 1.0, 0.0, 0, 45, 3000, EngineTuning{}, 4.5},
                      // Lists that live one frame (they expire at the next frame boundary).
                      Case{"single_frame_lists", 0.45, 0.9, 1.0, 3, 0, 3000,
                           EngineTuning{.list_lifetime = 0.25, .frame_period = 0.175}},
                      // The large-N lookahead prefetches forced on at small N (one and two
                      // events deep).
                      Case{"lookahead_sheared", 0.45, 0.9, 1.0, 3, 0, 3000, EngineTuning{.lookahead = 1}},
                      Case{"lookahead2_sheared", 0.45, 0.9, 1.0, 3, 0, 3000, EngineTuning{.lookahead = 2}},
                      // The large-N spatial re-ordering forced on: the engine's memory permuted
                      // every one or two collisions per particle, events named by the caller's
                      // indices.
                      Case{"reordered_sheared", 0.45, 0.9, 1.0, 3, 0, 3000, EngineTuning{.sort_every = 1.5}},
                      Case{"reordered_dilute_periodic", 0.10, 0.8, 0.0, 0, 128, 3000,
                           EngineTuning{.lookahead = 2, .sort_every = 1.0}}),
    [](const auto& info) { return std::string(info.param.name); });

}  // namespace
}  // namespace edmd
