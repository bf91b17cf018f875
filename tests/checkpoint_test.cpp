// Checkpoint files and engine/observer state: round trips must be exact, and a Simulation loaded
// from a checkpoint must continue bit for bit as the original does (the whole point of restart).
#include <gtest/gtest.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "edmd/checkpoint.hpp"
#include "edmd/observers/common.hpp"
#include "edmd/observers/registry.hpp"
#include "edmd/observers/scalars.hpp"
#include "edmd/prepare.hpp"
#include "edmd/random.hpp"
#include "edmd/simulation.hpp"
#include "scratch_dir.hpp"
#include "test_configs.hpp"

namespace edmd {
namespace {

namespace fs = std::filesystem;

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

void spit(const fs::path& p, const std::string& s) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out << s;
}

TEST(CheckpointFile, RoundTripIsExact) {
  const edmd::test::ScratchDir scratch("edmd_ckpt_test");
  const auto path = scratch.path() / "a.ckpt";
  ckpt::Writer w;
  const std::vector<double> v{0.1, -0.0, 1e-308, std::numeric_limits<double>::infinity(), 3.0 / 7.0};
  w.put("v", v);
  w.value("u", std::uint64_t{12345678901234ull});
  w.string("s", std::string("text with \0 nul", 15));
  w.put("empty", std::vector<float>{});
  ckpt::write_file(path.string(), w);
  const auto r = ckpt::read_file(path.string());
  const auto back = r.get<double>("v");
  ASSERT_EQ(back.size(), v.size());
  EXPECT_EQ(std::memcmp(back.data(), v.data(), v.size() * sizeof(double)), 0);
  EXPECT_EQ(r.value<std::uint64_t>("u"), 12345678901234ull);
  EXPECT_EQ(r.string("s"), std::string("text with \0 nul", 15));
  EXPECT_TRUE(r.get<float>("empty").empty());
  EXPECT_FALSE(r.has("missing"));
  EXPECT_THROW((void)r.get<double>("missing"), IoError);
  EXPECT_THROW((void)r.get<float>("v"), IoError);  // element size differs
  EXPECT_FALSE(fs::exists(path.string() + ".tmp"));
}

TEST(CheckpointFile, RefusesCorruptTruncatedAndForeignFiles) {
  const edmd::test::ScratchDir scratch("edmd_ckpt_test");
  const auto& dir = scratch.path();
  const auto path = dir / "b.ckpt";
  ckpt::Writer w;
  w.put("v", std::vector<double>(100, 1.5));
  ckpt::write_file(path.string(), w);
  const std::string good = slurp(path);
  // Every single flipped byte is detected (magic, length, payload or hash).
  for (std::size_t k = 0; k < good.size(); k += 7) {
    std::string bad = good;
    bad[k] = static_cast<char>(bad[k] ^ 0x5A);
    spit(path, bad);
    EXPECT_THROW((void)ckpt::read_file(path.string()), IoError) << "byte " << k;
  }
  for (std::size_t len : {std::size_t{0}, std::size_t{5}, std::size_t{16}, good.size() - 1}) {
    spit(path, good.substr(0, len));
    EXPECT_THROW((void)ckpt::read_file(path.string()), IoError) << "length " << len;
  }
  spit(path, good + "x");
  EXPECT_THROW((void)ckpt::read_file(path.string()), IoError);
  spit(path, "\x89HDF\r\n\x1a\n rest of some HDF5 file");
  try {
    (void)ckpt::read_file(path.string());
    FAIL() << "foreign file accepted";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("not an edmd checkpoint"), std::string::npos) << e.what();
  }
  EXPECT_THROW((void)ckpt::read_file((dir / "does-not-exist").string()), IoError);
}

TEST(CheckpointFile, FailedWriteKeepsThePreviousCheckpoint) {
  const edmd::test::ScratchDir scratch("edmd_ckpt_test");
  const auto dir = scratch.path() / "sub";
  fs::create_directories(dir);
  const auto path = dir / "c.ckpt";
  ckpt::Writer w1;
  w1.value("generation", 1);
  ckpt::write_file(path.string(), w1);
  const std::string before = slurp(path);
  // The temporary name is occupied by a directory: creating it fails like an unwritable dir.
  fs::create_directories(path.string() + ".tmp");
  ckpt::Writer w2;
  w2.value("generation", 2);
  EXPECT_THROW(ckpt::write_file(path.string(), w2), IoError);
  EXPECT_EQ(slurp(path), before);
  EXPECT_EQ(ckpt::read_file(path.string()).value<int>("generation"), 1);
}

// Bit-for-bit state of a simulation.
std::string fingerprint(const Simulation& s) {
  std::string f(reinterpret_cast<const char*>(s.particles().data()), s.particles().size() * sizeof(Particle));
  const EventCounts& c = s.counts();
  f.append(reinterpret_cast<const char*>(&c), sizeof c);
  const double t = s.time(), d = s.delta();
  f.append(reinterpret_cast<const char*>(&t), sizeof t);
  f.append(reinterpret_cast<const char*>(&d), sizeof d);
  return f;
}

struct Case {
  const char* name;
  double nu, e, shear, tc;
  double sort_every = 0;  // > 0: the spatial re-ordering forced on (EngineTuning::sort_every)
};

class SimulationCheckpoint : public ::testing::TestWithParam<Case> {};

TEST_P(SimulationCheckpoint, LoadedCopyContinuesBitForBit) {
  const Case c = GetParam();
  const Box box{{12.0, 10.0, 14.0}, c.shear};
  Rng rng(7);
  auto p = compress_lubachevsky_stillinger(box, particle_count(box, c.nu), rng, 0.05, nullptr);
  impose_shear_flow(box, p, 1.0, rng);
  Simulation a(box, std::move(p), DynamicsParams{.restitution = c.e, .tc_time = c.tc});
  if (c.sort_every > 0) a.set_tuning(EngineTuning{.sort_every = c.sort_every});
  a.set_sample_interval(0.037);
  const std::uint64_t n = a.size();
  a.run(StopCondition{.collisions = 30 * n});
  const edmd::test::ScratchDir scratch("edmd_ckpt_test");
  const auto path = scratch.path() / (std::string(c.name) + ".ckpt");
  {
    ckpt::Writer w;
    a.save(w, "sim/");
    ckpt::write_file(path.string(), w);
  }
  auto b = Simulation::load(box, ckpt::read_file(path.string()), "sim/");
  ASSERT_EQ(fingerprint(a), fingerprint(*b));
  // Both continue through samples (clock re-basings), frame re-basings and list rebuilds, and
  // stop on time as well as on collisions.
  for (int k = 0; k < 4; ++k) {
    a.run(StopCondition{.collisions = 17 * n + 13});
    b->run(StopCondition{.collisions = 17 * n + 13});
    ASSERT_EQ(fingerprint(a), fingerprint(*b)) << "chunk " << k;
  }
  a.run(StopCondition{.time = a.time() + 0.71});
  b->run(StopCondition{.time = b->time() + 0.71});
  EXPECT_EQ(fingerprint(a), fingerprint(*b));
  EXPECT_GT(a.counts().samples, 0u);
  EXPECT_GT(a.counts().list_rebuilds, 0u);
  if (c.shear != 0.0) EXPECT_GT(a.counts().window_shifts, 0u);
  if (c.tc > 0.0) EXPECT_GT(a.counts().tc_elastic, 0u);
  if (c.sort_every > 0) {
    EXPECT_TRUE(a.reordered());
    EXPECT_GT(a.reorderings(), 5u);
    EXPECT_EQ(a.reorderings(), b->reorderings());
  }
}

INSTANTIATE_TEST_SUITE_P(Cases, SimulationCheckpoint,
                         ::testing::Values(Case{"elastic", 0.30, 1.0, 0.0, 0.0}, Case{"sheared", 0.45, 0.9, 1.0, 0.0},
                                           Case{"dense_tc", 0.55, 0.7, 1.0, 1e-3},
                                           Case{"reordered_sheared_tc", 0.45, 0.9, 1.0, 1e-3, 12.0}),
                         [](const auto& info) { return std::string(info.param.name); });

TEST(SimulationCheckpoint, RefusesAStateOfAnotherSize) {
  const Box box{{12.0, 10.0, 14.0}, 1.0};
  Rng rng(3);
  auto p = compress_lubachevsky_stillinger(box, particle_count(box, 0.3), rng, 0.05, nullptr);
  Simulation a(box, std::move(p), DynamicsParams{.restitution = 0.9});
  ckpt::Writer w;
  a.save(w, "sim/");
  const edmd::test::ScratchDir scratch("edmd_ckpt_test");
  const auto path = scratch.path() / "size.ckpt";
  ckpt::write_file(path.string(), w);
  const Box other{{14.0, 10.0, 14.0}, 1.0};
  // The particles fit any box, but the shell grid of another box does not.
  EXPECT_THROW((void)Simulation::load(other, ckpt::read_file(path.string()), "sim/"), IoError);
}

TEST(SimulationCheckpoint, RefusesAMemoryOrderThatIsNoPermutation) {
  const Box box{{12.0, 10.0, 14.0}, 1.0};
  Rng rng(4);
  auto p = compress_lubachevsky_stillinger(box, particle_count(box, 0.3), rng, 0.05, nullptr);
  Simulation a(box, std::move(p), DynamicsParams{.restitution = 0.9});
  a.set_tuning(EngineTuning{.sort_every = 5.0});
  ASSERT_TRUE(a.reordered());
  const edmd::test::ScratchDir scratch("edmd_ckpt_test");
  const auto path = scratch.path() / "order.ckpt";
  std::vector<std::uint32_t> twice(a.size());
  for (std::uint32_t k = 0; k < a.size(); ++k) twice[k] = k;
  twice[5] = 6;  // 6 twice, 5 never
  std::vector<std::uint32_t> beyond = twice;
  beyond[5] = static_cast<std::uint32_t>(a.size());
  std::vector<std::uint32_t> short_one(twice.begin(), twice.end() - 1);
  short_one[5] = 5;
  for (const auto* bad : {&twice, &beyond, &short_one}) {
    ckpt::Writer w;
    a.save(w, "sim/");
    w.put("sim/order", *bad);  // a later entry of the same key replaces the first
    ckpt::write_file(path.string(), w);
    EXPECT_THROW((void)Simulation::load(box, ckpt::read_file(path.string()), "sim/"), IoError);
  }
}

// Observers: an observer restored from a checkpoint taken mid-production ends with the same
// output as one that ran through.
TEST(ObserverCheckpoint, EveryObserverRestoresExactly) {
  const Box box{{12.0, 10.0, 14.0}, 1.0};
  Rng rng(11);
  auto p = compress_lubachevsky_stillinger(box, particle_count(box, 0.5), rng, 0.05, nullptr);
  impose_shear_flow(box, p, 1.0, rng);
  Simulation sim(box, std::move(p), DynamicsParams{.restitution = 0.9});
  const std::size_t n = sim.size();
  sim.run(StopCondition{.collisions = 50 * n});
  const std::uint64_t per_block = 5 * n;
  const double dt = 0.02;
  const ObserverContext ctx{box, n, 0.9, sim.time(), per_block, dt, 0.0, {}};
  const std::vector<std::string> names{"tcoll", "cn", "rdf", "corr", "profile"};
  auto attach = [&](Simulation& s, ScalarsObserver& sc, std::vector<std::unique_ptr<MeasurementObserver>>& v) {
    s.clear_observers();
    s.add_collision_observer(&sc);
    s.add_sample_observer(&sc);
    for (auto& o : v) {
      if (o->wants_collisions()) s.add_collision_observer(o.get());
      if (o->wants_samples()) s.add_sample_observer(o.get());
    }
  };
  ScalarsObserver sa(box, n, sim.time(), per_block);
  std::vector<std::unique_ptr<MeasurementObserver>> oa;
  oa.reserve(names.size());
  for (const auto& name : names) oa.push_back(make_observer(name, ctx));
  sim.set_sample_interval(dt);
  attach(sim, sa, oa);
  sim.run(StopCondition{.collisions = 12 * n + 5});

  ckpt::Writer w;
  sim.save(w, "sim/");
  sa.save_state(w, "scalars/");
  for (std::size_t k = 0; k < names.size(); ++k) oa[k]->save_state(w, names[k] + "/");
  const edmd::test::ScratchDir scratch("edmd_ckpt_test");
  const auto path = scratch.path() / "obs.ckpt";
  ckpt::write_file(path.string(), w);
  const auto r = ckpt::read_file(path.string());
  auto sim_b = Simulation::load(box, r, "sim/");
  ScalarsObserver sb(box, n, 0.0, per_block);  // t_start is restored
  sb.load_state(r, "scalars/");
  std::vector<std::unique_ptr<MeasurementObserver>> ob;
  for (std::size_t k = 0; k < names.size(); ++k) {
    ob.push_back(make_observer(names[k], ctx));
    ob.back()->load_state(r, names[k] + "/");
  }
  attach(*sim_b, sb, ob);

  sim.run(StopCondition{.collisions = 20 * n});
  sim_b->run(StopCondition{.collisions = 20 * n});
  sa.finish(sim.time());
  sb.finish(sim_b->time());
  for (auto& o : oa) o->finish(sim.time());
  for (auto& o : ob) o->finish(sim_b->time());
  ASSERT_EQ(sa.sums().raw(), sb.sums().raw());
  ASSERT_GT(sa.sums().blocks(), 4u);
  for (std::size_t k = 0; k < names.size(); ++k) {
    ckpt::Writer x, y;
    oa[k]->save_state(x, "");
    ob[k]->save_state(y, "");
    EXPECT_EQ(x.payload(), y.payload()) << names[k];
    const auto& ba = dynamic_cast<obs::BlockedObserver&>(*oa[k]).sums().raw();
    EXPECT_FALSE(ba.empty()) << names[k];
  }
}

}  // namespace
}  // namespace edmd
