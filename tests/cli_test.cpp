// The command line as a user meets it: bad input gives one line and a non-zero exit and writes
// nothing; a run is fixed by its parameters and seed; --from continues a run.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "edmd/h5md_reader.hpp"
#include "edmd/theory.hpp"
#include "scratch_dir.hpp"

namespace fs = std::filesystem;

namespace {

struct Result {
  int code;
  std::string out;  // stdout + stderr
};

Result sh(const std::string& args) {
  const std::string cmd = std::string(EDMD_BINARY) + " " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  std::string out;
  std::array<char, 4096> buf{};
  while (std::fgets(buf.data(), buf.size(), p)) out += buf.data();
  const int st = pclose(p);
  return {WIFEXITED(st) ? WEXITSTATUS(st) : -1, out};
}

class Cli : public ::testing::Test {
 protected:
  void SetUp() override {
    scratch_ = std::make_unique<edmd::test::ScratchDir>(std::string("edmd_cli_") +
                                                  ::testing::UnitTest::GetInstance()->current_test_info()->name());
    dir_ = scratch_->path();
  }
  void TearDown() override { scratch_.reset(); }
  std::string file(const std::string& name) const { return (dir_ / name).string(); }
  bool dir_is_empty() const { return fs::is_empty(dir_); }
  std::unique_ptr<edmd::test::ScratchDir> scratch_;
  fs::path dir_;
};

constexpr const char* kSmall = "--box 6,5,7 --relax 2 --collisions-per-particle 20 --quiet";

TEST_F(Cli, BadInputIsOneLineNonZeroAndWritesNothing) {
  const std::string out = file("x.h5");
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"run --nu 0 --e 0.9 " + std::string(kSmall), "--nu"},
      {"run --nu 0.64 --e 0.9 " + std::string(kSmall), "--nu"},
      {"run --nu 0.3 --e 0 " + std::string(kSmall), "--e"},
      {"run --nu 0.3 --e 1.01 " + std::string(kSmall), "--e"},
      {"run --nu 0.3 --e 0.9 --sort-every nan " + std::string(kSmall), "--sort-every"},
      {"run --nu 0.3 --e 0.9 --box 3.5,10,10 --relax 1 --collisions-per-particle 1 --quiet", "box too small"},
      {"run --nu 0.3 --e 0.9 --box 10,10 --relax 1 --collisions-per-particle 1 --quiet", "--box"},
      {"run --nu 0.3 --e 0.9 --box 10,x,10 --relax 1 --collisions-per-particle 1 --quiet", "--box"},
      {"run --nu 0.3 --e 0.9 --shear-rate -1 " + std::string(kSmall), "--shear-rate"},
      {"run --nu 0.3 --e 0.9 --relax -1 --box 6,5,7 --collisions-per-particle 20 --quiet", "--relax"},
      {"run --nu 0.3 --e 0.9 --box 6,5,7 --relax 1 --collisions-per-particle 0 --quiet", "--collisions-per-particle"},
      {"run --nu 0.3 --e 0.9 --from " + file("missing.h5") + " " + kSmall, "no such file"},
      {"run --nu 0.3 --e 0.9 --observe bogus " + std::string(kSmall), "--observe"},
      {"run --nu abc --e 0.9 " + std::string(kSmall), "nu"},
      {"run --nu 0.3 --e 0.9 --temperature hot " + std::string(kSmall), "--temperature"},
      {"run --nu 0.3 --e 0.9 --temperature -1 " + std::string(kSmall), "--temperature"},
      {"run --nu 0.3 --e 1 --temperature theory " + std::string(kSmall), "--temperature theory"},
      {"run --nu 0.3 --e 0.9 --shear-rate 0 --temperature theory " + std::string(kSmall), "--temperature theory"},
  };
  for (const auto& [args, what] : cases) {
    const Result r = sh(std::string(args).append(" --out ").append(out));
    EXPECT_EQ(r.code, 2) << args << "\n" << r.out;
    EXPECT_NE(r.out.find(what), std::string::npos) << args << "\n" << r.out;
    EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << args << "\n" << r.out;
    EXPECT_TRUE(dir_is_empty()) << args;
  }
  // Missing output directory: fails before any work, nothing created.
  const Result r = sh("run --nu 0.3 --e 0.9 " + std::string(kSmall) + " --out " + file("no/such/dir/x.h5"));
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_TRUE(dir_is_empty());
}

TEST_F(Cli, SummaryAndReadersRejectForeignFiles) {
  {
    FILE* f = std::fopen(file("junk.h5").c_str(), "w");
    std::fputs("not hdf5\n", f);
    std::fclose(f);
  }
  for (const std::string sub : {"summary", "theory --from"}) {
    const Result r = sh(sub + " " + file("junk.h5"));
    EXPECT_NE(r.code, 0) << sub;
    EXPECT_NE(r.out.find("not a readable HDF5 file"), std::string::npos) << r.out;
    EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
  }
  const Result m = sh("summary " + file("missing.h5"));
  EXPECT_NE(m.code, 0);
}

TEST_F(Cli, RunIsFixedBySeedAndRecordsIt) {
  const std::string common = "run --nu 0.35 --e 0.9 " + std::string(kSmall);
  ASSERT_EQ(sh(common + " --seed 5 --out " + file("a.h5")).code, 0);
  ASSERT_EQ(sh(common + " --seed 5 --out " + file("b.h5")).code, 0);
  ASSERT_EQ(sh(common + " --seed 6 --out " + file("c.h5")).code, 0);
  const Result a = sh("summary " + file("a.h5")), b = sh("summary " + file("b.h5")), c = sh("summary " + file("c.h5"));
  EXPECT_EQ(a.out, b.out);
  EXPECT_NE(a.out, c.out);
  for (const char* name : {"temperature ", "pressure_xx ", "pressure_yy ", "pressure_zz ", "pressure_xz ",
                           "dissipation_rate ", "collision_frequency "})
    EXPECT_NE(a.out.find(name), std::string::npos) << name;
  edmd::io::H5Reader ra(file("a.h5")), rb(file("b.h5"));
  EXPECT_EQ(ra.read_doubles("/particles/all/position/value"), rb.read_doubles("/particles/all/position/value"));
  EXPECT_EQ(ra.attr_int("/parameters", "seed"), 5);
  EXPECT_FALSE(ra.attr_string("/parameters", "git_version").empty());
  EXPECT_EQ(ra.attr_string("/h5md/creator", "name"), "edmd");
  // Sigma_xz < 0 under u = gammadot z x.
  EXPECT_LT(ra.read_scalar("/results/pressure_xz"), 0.0);
}

// --sort-every re-orders the engine's memory (forced here on a system far below the automatic
// threshold): the same collisions and final positions as without it, the re-orderings and the
// option recorded; sums over the particles in another order agree to round-off.
TEST_F(Cli, SortEveryReordersTheMemoryNotTheEvents) {
  const std::string common = "run --nu 0.35 --e 0.9 --seed 3 " + std::string(kSmall) + " --no-checkpoint";
  ASSERT_EQ(sh(common + " --out " + file("auto.h5")).code, 0);
  ASSERT_EQ(sh(common + " --sort-every 1.5 --out " + file("sorted.h5")).code, 0);
  ASSERT_EQ(sh(common + " --sort-every -1 --out " + file("never.h5")).code, 0);
  edmd::io::H5Reader a(file("auto.h5")), s(file("sorted.h5")), n(file("never.h5"));
  EXPECT_EQ(a.attr_int("/diagnostics", "memory_reorderings"), 0);
  EXPECT_EQ(n.attr_int("/diagnostics", "memory_reorderings"), 0);
  // At the start and every 1.5 collisions per particle (the production alone holds 20).
  EXPECT_GT(s.attr_int("/diagnostics", "memory_reorderings"), 14);
  EXPECT_EQ(s.attr_double("/parameters", "sort_every"), 1.5);
  EXPECT_EQ(a.attr_double("/parameters", "sort_every"), 0.0);
  for (const char* c : {"collisions", "list_rebuilds", "list_expiries", "stale_predictions", "window_shifts"}) {
    EXPECT_EQ(s.attr_int("/diagnostics/production", c), a.attr_int("/diagnostics/production", c)) << c;
    EXPECT_EQ(n.attr_int("/diagnostics/production", c), a.attr_int("/diagnostics/production", c)) << c;
  }
  EXPECT_EQ(s.read_doubles("/particles/all/position/value"), a.read_doubles("/particles/all/position/value"));
  EXPECT_EQ(s.read_doubles("/particles/all/velocity/value"), a.read_doubles("/particles/all/velocity/value"));
  EXPECT_EQ(n.read_doubles("/particles/all/position/value"), a.read_doubles("/particles/all/position/value"));
  for (const char* r : {"/results/temperature", "/results/pressure_xz", "/results/dissipation_rate"}) {
    const double va = a.read_scalar(r), vs = s.read_scalar(r);
    EXPECT_NEAR(vs, va, 1e-12 * std::abs(va)) << r;
  }
}

TEST_F(Cli, TheoryStartIsTheKineticTheorysSteadyTemperature) {
  const std::string common = "run --nu 0.35 --e 0.9 " + std::string(kSmall);
  ASSERT_EQ(sh(common + " --temperature theory --out " + file("a.h5")).code, 0);
  ASSERT_EQ(sh(common + " --out " + file("b.h5")).code, 0);
  edmd::io::H5Reader ra(file("a.h5")), rb(file("b.h5"));
  const double t0 = edmd::theory::steady_temperature(0.35, 0.9, edmd::theory::g0_torquato(0.35), 1.0);
  EXPECT_DOUBLE_EQ(ra.attr_double("/parameters", "initial_temperature"), t0);
  EXPECT_NE(ra.attr_string("/parameters", "initial_temperature_source").find("theory"), std::string::npos);
  EXPECT_DOUBLE_EQ(rb.attr_double("/parameters", "initial_temperature"), 100.0);  // the paper's hot start
  EXPECT_EQ(rb.attr_string("/parameters", "initial_temperature_source"), "default");
  // The relaxation starts from T0: its first block's mean temperature is of the order of T0 from
  // the theory start and far above it from the hot one.
  const auto first = ra.read_doubles("/observables/relaxation/block_temperature/value");
  const auto hot = rb.read_doubles("/observables/relaxation/block_temperature/value");
  ASSERT_FALSE(first.empty());
  ASSERT_FALSE(hot.empty());
  EXPECT_LT(first.front(), 2.0 * t0);
  EXPECT_GT(first.front(), 0.5 * t0);
  EXPECT_GT(hot.front(), 5.0 * t0);
}

// The c_n bins are scaled by a temperature fixed by the parameters (sheared inelastic: the
// kinetic theory's steady T, whatever the start; unsheared: the initial temperature), so that
// two seeds, or a run and its baseline, bin alike and are compared bin by bin; cn.temperature=0
// calibrates by the run's own first collisions instead (edges that move with the trajectory).
TEST_F(Cli, CnBinsAreFixedByTheParametersNotTheTrajectory) {
  const std::string sheared = "run --nu 0.35 --e 0.9 --observe cn " + std::string(kSmall);
  ASSERT_EQ(sh(sheared + " --seed 1 --out " + file("s1.h5")).code, 0);
  ASSERT_EQ(sh(sheared + " --seed 2 --out " + file("s2.h5")).code, 0);  // the hot start, another seed
  ASSERT_EQ(sh(sheared + " --seed 1 --observer-param cn.temperature=0 --out " + file("m1.h5")).code, 0);
  ASSERT_EQ(sh(sheared + " --seed 2 --observer-param cn.temperature=0 --out " + file("m2.h5")).code, 0);
  const std::string still = "run --nu 0.35 --e 1 --shear-rate 0 --temperature 2.5 --observe cn " + std::string(kSmall);
  ASSERT_EQ(sh(still + " --out " + file("u.h5")).code, 0);
  const double t_theory = edmd::theory::steady_temperature(0.35, 0.9, edmd::theory::g0_torquato(0.35), 1.0);
  auto cal = [&](const std::string& f) {
    return edmd::io::H5Reader(file(f)).attr_double("/observables/cn", "calibration_temperature");
  };
  auto edges = [&](const std::string& f) { return edmd::io::H5Reader(file(f)).read_doubles("/observables/cn/edges"); };
  EXPECT_DOUBLE_EQ(cal("s1.h5"), t_theory);
  EXPECT_EQ(edges("s1.h5"), edges("s2.h5"));
  EXPECT_DOUBLE_EQ(edges("s1.h5")[1], 0.02 * std::sqrt(t_theory));
  EXPECT_DOUBLE_EQ(cal("u.h5"), 2.5);
  // Measured calibrations differ between trajectories (T_coll of 4096 collisions each).
  EXPECT_NE(cal("m1.h5"), cal("m2.h5"));
  EXPECT_NE(edges("m1.h5"), edges("m2.h5"));
  EXPECT_NE(sh(sheared + " --observer-param cn.temperature=-1 --out " + file("bad.h5")).code, 0);
  EXPECT_FALSE(fs::exists(file("bad.h5")));
}

TEST_F(Cli, FromContinuesTheFinalConfiguration) {
  ASSERT_EQ(sh("run --nu 0.35 --e 0.9 " + std::string(kSmall) + " --out " + file("a.h5")).code, 0);
  const Result r = sh("run --nu 0.35 --e 0.9 " + std::string(kSmall) + " --from " + file("a.h5") + " --out " + file("b.h5"));
  ASSERT_EQ(r.code, 0) << r.out;
  edmd::io::H5Reader ra(file("a.h5")), rb(file("b.h5"));
  EXPECT_EQ(ra.attr_int("/parameters", "N"), rb.attr_int("/parameters", "N"));
  EXPECT_GT(rb.attr_double("/particles/all/box", "time"), ra.attr_double("/particles/all/box", "time"));
  // The same flow, not a scrambled copy of it: a start that misplaced the particles (e.g. moved along
  // their paths by a stale clock: every particle at a z whose mean flow is not its own) would begin
  // the relaxation tens of times hotter than the state it continues.
  const double t_a = ra.read_scalar("/results/temperature");
  const auto t_b = rb.read_doubles("/observables/relaxation/block_temperature/value");
  ASSERT_FALSE(t_b.empty());
  EXPECT_NEAR(t_b.front() / t_a, 1.0, 0.25) << "T at the end of a " << t_a << ", first block of b " << t_b.front();
  // A contradicting box is refused.
  const Result bad = sh("run --nu 0.35 --e 0.9 --box 6,5,8 --relax 1 --collisions-per-particle 5 --quiet --from " +
                        file("a.h5") + " --out " + file("c.h5"));
  EXPECT_EQ(bad.code, 2) << bad.out;
  EXPECT_FALSE(fs::exists(file("c.h5")));
}

// A small sheared run that may stop at 5% errors long before its maximum of 10^5 collisions per
// particle (the target-error tests add their options and --out).
constexpr const char* kTargetRun = "run --nu 0.3 --e 0.9 --box 6,5,7 --relax 2 --collisions-per-particle 100000 "
                                   "--target-error 0.05 --block-collisions-per-particle 5 --quiet ";

TEST_F(Cli, TargetErrorStopsEarlyAndSaysSo) {
  const Result r = sh(std::string(kTargetRun) + "--out " + file("t.h5"));
  ASSERT_EQ(r.code, 0) << r.out;
  edmd::io::H5Reader rd(file("t.h5"));
  EXPECT_EQ(rd.attr_string("/diagnostics", "production_stopped_on"), "target_error");
  EXPECT_LE(rd.attr_double("/diagnostics", "production_worst_relative_error"), 0.05);
  const double T = rd.read_scalar("/results/temperature"), err = rd.attr_double("/results/temperature", "error");
  EXPECT_LE(err / T, 0.05);
  // Far fewer collisions than the maximum of 1e5 per particle.
  EXPECT_LT(rd.attr_int("/diagnostics/production", "collisions"), 1000 * rd.attr_int("/parameters", "N"));
}

TEST_F(Cli, ProductionDriftMakesARunNonStationary) {
  // Nearly elastic and started cold with almost no relaxation: shear heats it through the whole
  // production (T 2.8 -> 6.3), which the transient test (too short to tell) cannot see.
  const Result r = sh("run --nu 0.3 --e 0.98 --box 6,5,7 --temperature 1 --relax 0.01 --collisions-per-particle 300 "
                      "--quiet --out " + file("d.h5"));
  ASSERT_EQ(r.code, 0) << r.out;
  edmd::io::H5Reader rd(file("d.h5"));
  EXPECT_EQ(rd.attr_int("/diagnostics/stationarity", "passed"), 1);
  EXPECT_EQ(rd.attr_int("/diagnostics/production_drift", "passed"), 0);
  EXPECT_GT(rd.attr_double("/diagnostics/production_drift", "temperature_last_quarter"),
            1.5 * rd.attr_double("/diagnostics/production_drift", "temperature_first_quarter"));
  EXPECT_EQ(rd.read_scalar("/results/stationary"), 0.0);
  // Relaxed first, the same state point has no drift.
  const Result q = sh("run --nu 0.3 --e 0.98 --box 6,5,7 --relax 50 --collisions-per-particle 2000 --quiet --out " +
                      file("s.h5"));
  ASSERT_EQ(q.code, 0) << q.out;
  edmd::io::H5Reader rs(file("s.h5"));
  EXPECT_EQ(rs.attr_int("/diagnostics/production_drift", "passed"), 1);
  EXPECT_EQ(rs.read_scalar("/results/stationary"), 1.0);
}

TEST_F(Cli, TargetErrorRespectsTheMinimumLength) {
  const Result r = sh(std::string(kTargetRun) + "--min-collisions-per-particle 600 --out " + file("m.h5"));
  ASSERT_EQ(r.code, 0) << r.out;
  edmd::io::H5Reader rd(file("m.h5"));
  EXPECT_EQ(rd.attr_string("/diagnostics", "production_stopped_on"), "target_error");
  EXPECT_GE(rd.attr_int("/diagnostics/production", "collisions"), 300 * rd.attr_int("/parameters", "N"));
  EXPECT_EQ(rd.attr_double("/parameters", "min_collisions_per_particle"), 600.0);
  // A minimum above the maximum is refused before anything runs.
  const Result bad = sh(std::string(kTargetRun) + "--min-collisions-per-particle 200000 --out " + file("b.h5"));
  EXPECT_EQ(bad.code, 2) << bad.out;
  EXPECT_NE(bad.out.find("--min-collisions-per-particle"), std::string::npos) << bad.out;
  EXPECT_FALSE(fs::exists(file("b.h5")));
}

TEST_F(Cli, TargetErrorWaitsForTheObserversSummaries) {
  // The observers' summaries are asked for too: with rare g(r) snapshots the contact value is the
  // slowest to converge, and the run goes on until its error is below the target as well.
  const Result r = sh(std::string(kTargetRun) + "--observe tcoll,cn,rdf --observer-param rdf.every=5 --out " + file("o.h5"));
  ASSERT_EQ(r.code, 0) << r.out;
  edmd::io::H5Reader rd(file("o.h5"));
  EXPECT_EQ(rd.attr_string("/diagnostics", "production_stopped_on"), "target_error");
  for (const char* name : {"temperature", "collisional_temperature", "cn_interval_temperature", "rdf_contact_peak"}) {
    const std::string d = std::string("/results/") + name;
    EXPECT_LE(rd.attr_double(d, "error") / rd.read_scalar(d), 0.05) << name;
  }
  // The same run without observers stops on its own errors, several times earlier.
  const Result q = sh(std::string(kTargetRun) + "--out " + file("q.h5"));
  ASSERT_EQ(q.code, 0) << q.out;
  edmd::io::H5Reader rq(file("q.h5"));
  EXPECT_LT(3 * rq.attr_int("/diagnostics/production", "collisions"), rd.attr_int("/diagnostics/production", "collisions"));
}

TEST_F(Cli, SigtermLeavesNoOutputAndExits143) {
  // With checkpoints off the directory stays empty; with them on (the default) the only file
  // is the checkpoint (resuming from it is tested in checkpoint_restart_test.sh).
  for (const bool checkpoint : {false, true}) {
    // With checkpoints: signal once the relaxation has begun (its first checkpoint exists).
    const std::string wait = checkpoint ? "for i in $(seq 600); do [ -f " + file("s.h5.checkpoint") +
                                              " ] && break; sleep 0.1; done; "
                                        : "sleep 2; ";
    const std::string cmd = std::string(EDMD_BINARY) + " run --nu 0.4 --e 0.9 --box 12,12,12 --relax 1000 "
                            "--collisions-per-particle 1000 --quiet " +
                            (checkpoint ? "--checkpoint-wall 0.01 " : "--no-checkpoint ") + "--out " + file("s.h5") +
                            " & pid=$!; " + wait + "kill -TERM $pid; wait $pid";
    const int st = std::system(("bash -c '" + cmd + "'").c_str());
    EXPECT_EQ(WEXITSTATUS(st), 143);
    if (!checkpoint) {
      EXPECT_TRUE(dir_is_empty());
    } else {
      EXPECT_FALSE(std::filesystem::exists(file("s.h5")));
      EXPECT_TRUE(std::filesystem::exists(file("s.h5.checkpoint")));
    }
  }
}

TEST_F(Cli, HelpDocumentsEveryOptionWithUnits) {
  const Result r = sh("run --help");
  EXPECT_EQ(r.code, 0);
  for (const char* opt : {"--nu", "--e", "--box", "--shear-rate", "--seed", "--relax", "--collisions-per-particle",
                          "--out", "--from", "--observe", "--tc-time"})
    EXPECT_NE(r.out.find(opt), std::string::npos) << opt;
  EXPECT_NE(r.out.find("sigma"), std::string::npos);
  EXPECT_EQ(sh("--help").code, 0);
}

}  // namespace
