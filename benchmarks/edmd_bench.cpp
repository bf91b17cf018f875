// Whole-run benchmark of the engine.
//
// Workload table (the paper's runs, 20 x 10 x 40): for each case prepare (LS compression),
// relax, then time a production of C collisions per particle with the core scalar observer on
// (as in a real run); repeat with different seeds and report the median. Rates are given per
// second of this thread's CPU time (robust on a shared machine) and per second of wall time.
// Events per collision by type, the neighbour-list statistics and the engine's memory per
// particle (observers off) come with each case.
//
// Observer table (--observers): the paper workload (20 x 10 x 40, Lees–Edwards, gammadot = 1,
// e = 0.92, nu = 0.40 and 0.58) from one relaxed state per nu, with production set up exactly as
// `edmd run` does it (50 blocks, 20 samples per block, observers from the registry with their
// defaults). Configurations: "bare" (no observer attached at all, the same samples), "off" (core
// scalars only, what `edmd run` without --observe does), "off again" (the same, timed
// separately: the resolution of the measurement), each of tcoll, cn, rdf, corr, profile alone,
// all five, and rdf, corr, profile with a snapshot interval of 1e6 collisions per particle (one
// snapshot: what remains is their per-collision part). Every configuration starts from the same
// particles, time and offset; the configurations are interleaved within each repeat; reported
// are the medians over repeats of CPU ns per collision and of the cost relative to "off" of the
// same repeat (with its range over the repeats, and the ratio of the fastest repeats, which is
// less sensitive to other processes on a loaded machine), and the extra cost per snapshot and
// per collision (medians of the paired differences). A first, untimed pass per configuration
// hashes every collision (pair, time, momentum transfer; bit patterns) and the final state
// (positions, velocities, time, collision count): observers never change the trajectory if all
// hashes agree with those of "off".
//
// Scaling table (--scaling): elastic hard spheres at nu = 0.40 in a cubic periodic box from an
// FCC start (melted during the warm-up), N = 864 ... 1 000 188: cost per collision, its ratio to
// the smallest N, engine bytes per particle and the process's peak resident memory.
//
//   edmd_bench [--repeat 3] [--cpp 50] [--quick] [--case SUBSTRING] [--no-workload]
//              [--observers] [--obs-repeat 5] [--obs-cpp 200] [--obs-case SUBSTRING]
//              [--scaling] [--scaling-max N] [--scaling-cpp C]
//              [--skin S] [--life L] [--frame F] [--cell W] [--lookahead 0|1|2] [--sort C]
//              [--box LX,LY,LZ]
//              [--order prepared|random|morton] [--start theory|hot]
#include <fmt/format.h>
#include <sys/resource.h>

#include <algorithm>
#include <cstdio>
#include <bit>
#include <memory>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <map>
#include <string>
#include <vector>

#include "edmd/observers/corr.hpp"
#include "edmd/observers/profile.hpp"
#include "edmd/observers/rdf.hpp"
#include "edmd/observers/registry.hpp"
#include "edmd/observers/scalars.hpp"
#include "edmd/prepare.hpp"
#include "edmd/isa_dispatch.hpp"
#include "edmd/run.hpp"
#include "edmd/simulation.hpp"
#include "edmd/spatial_order.hpp"
#include "edmd/version.hpp"
#include "test_configs.hpp"

using namespace edmd;

namespace {

double cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

double peak_rss_mb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) / 1024.0;
}

std::string load_average() {
  double l[3] = {0, 0, 0};
  if (getloadavg(l, 3) != 3) return "unknown";
  return fmt::format("{:.2f} {:.2f} {:.2f}", l[0], l[1], l[2]);
}

EngineTuning g_tuning;
bool g_tuned = false;

// --order: the memory order of the particles handed to the engine (the physical state is the
// same: a relabelling after the velocities are drawn). "prepared" keeps the order the start
// came in (the LS compression's random insertion order for the workload, the FCC lattice's
// row order for the scaling table); "random" shuffles it; "morton" sorts along a Z-order curve
// over cells of ~1 sigma, so that particles near in space are near in memory.
enum class Order { prepared, random, morton };
Order g_order = Order::prepared;

// --start: the temperature the sheared states start from before their relaxation. "theory" (the
// default, as the workflow's runs: `edmd run --temperature theory`) the Garzo-Dufty steady
// temperature, so that the fixed relaxation (20 strain units for the workload, 30 for the observer
// costs) ends in the steady state; "hot" the paper's T0 = 100, whose relaxation takes up to ~1000
// strain units at e = 0.92 (the benchmarks before 2026-12-21 evening measured its hot transient).
enum class Start { theory, hot };
Start g_start = Start::theory;

// --box LX,LY,LZ: the workload's cases in this box instead of 20 x 10 x 40 (large-N sheared
// runs; pick one with --case).
std::array<double, 3> g_box{0, 0, 0};

// T0 as `edmd run` chooses it (initial_temperature): 1 unsheared, 100 or the theory's steady T sheared.
double start_temperature(double nu, double e, double rate) {
  RunParams p;
  p.nu = nu;
  p.restitution = e;
  p.shear_rate = rate;
  p.initial_temperature_from_theory = g_start == Start::theory && rate != 0.0 && e < 1.0;
  return initial_temperature(p);
}

const char* order_name(Order o) {
  return o == Order::random ? "random" : o == Order::morton ? "morton" : "prepared";
}

void reorder(const Box& box, std::vector<Particle>& p, Rng& rng) {
  if (g_order == Order::prepared || p.size() < 2) return;
  std::vector<std::uint32_t> from;
  if (g_order == Order::random) {
    std::vector<std::pair<std::uint64_t, std::uint32_t>> key(p.size());
    for (std::size_t k = 0; k < p.size(); ++k)
      key[k] = {static_cast<std::uint64_t>(rng.uniform() * 0x1p53), static_cast<std::uint32_t>(k)};
    std::sort(key.begin(), key.end());  // ties by the old index: deterministic
    for (const auto& kv : key) from.push_back(kv.second);
  } else {
    from = z_order(box, p);
  }
  // Not std::stable_sort on the records: its buffer ignores Particle's 64-byte alignment.
  std::vector<Particle> q(p.size());
  for (std::size_t k = 0; k < p.size(); ++k) q[k] = p[from[k]];
  p = std::move(q);
}


double mean_list(const Simulation& sim) {
  double nb = 0;
  for (std::uint32_t i = 0; i < sim.size(); ++i) nb += sim.neighbour_lists().count(i);
  return nb / static_cast<double>(sim.size());
}

struct Case {
  const char* name;
  double nu, e, rate;
  std::array<double, 3> box;
};

struct Measure {
  double cpu_rate = 0, wall_rate = 0;  // collisions per second
  EventCounts c;
  std::size_t n = 0, bytes = 0;
  double list = 0;
};

Measure once(const Case& k, double cpp, std::uint64_t seed) {
  const Box box{g_box[0] > 0 ? g_box : k.box, k.rate};
  Rng rng(seed);
  auto p = compress_lubachevsky_stillinger(box, particle_count(box, k.nu), rng, 0.05);
  impose_shear_flow(box, p, start_temperature(k.nu, k.e, k.rate), rng);
  reorder(box, p, rng);
  Simulation sim(box, std::move(p), DynamicsParams{.restitution = k.e});
  if (g_tuned) sim.set_tuning(g_tuning);
  const std::size_t n = sim.size();
  if (k.rate > 0) sim.run(StopCondition{.time = 20.0});
  sim.run(StopCondition{.collisions = 20 * n});
  Measure m;
  m.n = n;
  m.bytes = sim.memory_bytes();  // observers off: engine state only
  const auto total = static_cast<std::uint64_t>(cpp * static_cast<double>(n) / 2);
  ScalarsObserver obs(box, n, sim.time(), total / 50 + 1);
  sim.add_collision_observer(&obs);
  sim.add_sample_observer(&obs);
  sim.set_sample_interval(0.05);
  const EventCounts c0 = sim.counts();
  const auto w0 = std::chrono::steady_clock::now();
  const double t0 = cpu_seconds();
  sim.run(StopCondition{.collisions = total});
  const double cpu = cpu_seconds() - t0;
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
  m.c = sim.counts() - c0;
  m.bytes = std::max(m.bytes, sim.memory_bytes());  // lists may have grown during the production
  m.cpu_rate = static_cast<double>(m.c.collisions) / cpu;
  m.wall_rate = static_cast<double>(m.c.collisions) / wall;
  m.list = mean_list(sim);
  return m;
}

void workload(int repeat, double cpp, const std::string& only) {
  const std::vector<Case> cases = {
      {"elastic periodic nu=0.40", 0.40, 1.0, 0.0, {20, 10, 40}},
      {"elastic periodic nu=0.58", 0.58, 1.0, 0.0, {20, 10, 40}},
      {"sheared e=0.92 nu=0.40", 0.40, 0.92, 1.0, {20, 10, 40}},
      {"sheared e=0.92 nu=0.58", 0.58, 0.92, 1.0, {20, 10, 40}},
      {"sheared e=0.70 nu=0.40", 0.40, 0.70, 1.0, {20, 10, 40}},
      {"sheared e=0.70 nu=0.58", 0.58, 0.70, 1.0, {20, 10, 40}},
  };
  fmt::print("Workload: {}x{}x{}, production of {} collisions per particle after relaxation, scalar observers on, "
             "median of {} seeds, particle order {}, sheared states started at T0 = {} (20 strain units of "
             "relaxation). Load average at start: {}\n\n",
             g_box[0] > 0 ? g_box[0] : 20.0, g_box[0] > 0 ? g_box[1] : 10.0, g_box[0] > 0 ? g_box[2] : 40.0, cpp,
             repeat, order_name(g_order), g_start == Start::hot ? "100" : "the kinetic theory's steady T",
             load_average());
  fmt::print("| case | N | M coll/s (CPU) | M coll/s (wall) | ns/coll (CPU) | stale/coll | rebuilds/coll | "
             "of which expiries | frame shifts/coll | boundary/coll | candidates/rebuild | mean list | "
             "engine bytes/particle (largest of the seeds) |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (const auto& k : cases) {
    if (!only.empty() && std::string(k.name).find(only) == std::string::npos) continue;
    std::vector<Measure> m;
    for (int r = 0; r < repeat; ++r) m.push_back(once(k, cpp, 1 + static_cast<std::uint64_t>(r)));
    std::sort(m.begin(), m.end(), [](const Measure& a, const Measure& b) { return a.cpu_rate < b.cpu_rate; });
    const Measure& md = m[m.size() / 2];
    std::vector<double> walls;
    for (const auto& x : m) walls.push_back(x.wall_rate);
    std::sort(walls.begin(), walls.end());
    double bytes_max = 0;  // the budget is a bound: the worst seed counts
    for (const auto& x : m) bytes_max = std::max(bytes_max, static_cast<double>(x.bytes) / static_cast<double>(x.n));
    const double nc = static_cast<double>(md.c.collisions);
    const auto per = [&](std::uint64_t v) { return static_cast<double>(v) / nc; };
    fmt::print("| {} | {} | {:.3f} | {:.3f} | {:.0f} | {:.3f} | {:.3f} | {:.3f} | {:.5f} | {:.4f} | {:.1f} | {:.1f} | "
               "{:.1f} |\n",
               k.name, md.n, md.cpu_rate / 1e6, walls[walls.size() / 2] / 1e6, 1e9 / md.cpu_rate, per(md.c.stale),
               per(md.c.list_rebuilds), per(md.c.list_expiries), per(md.c.window_shifts), per(md.c.boundary_crossings),
               md.c.list_rebuilds ? static_cast<double>(md.c.list_candidates) / static_cast<double>(md.c.list_rebuilds)
                                  : 0.0,
               md.list, bytes_max);
    std::fflush(stdout);
  }
  fmt::print("\nLoad average at end: {}; peak resident memory of this process: {:.0f} MB\n\n", load_average(),
             peak_rss_mb());
}

// ---- Observer costs -------------------------------------------------------------------------

// splitmix64-style mixing of 64-bit words into a running hash.
struct Hash {
  std::uint64_t h = 0x9E3779B97F4A7C15ull;
  void add(std::uint64_t v) noexcept {
    h ^= v + 0x9E3779B97F4A7C15ull + (h << 6) + (h >> 2);
    h = (h ^ (h >> 30)) * 0xBF58476D1CE4E5B9ull;
    h = (h ^ (h >> 27)) * 0x94D049BB133111EBull;
    h ^= h >> 31;
  }
  void add(double x) noexcept { add(std::bit_cast<std::uint64_t>(x)); }
};

// Hashes the event sequence: every collision's pair, time and momentum transfer (bit patterns).
class EventHash : public Observer {
 public:
  void on_collision(const Collision& c) override {
    hash.add((static_cast<std::uint64_t>(c.i) << 32) | c.j);
    hash.add(c.t);
    hash.add(c.dp[0]);
    hash.add(c.dp[1]);
    hash.add(c.dp[2]);
  }
  Hash hash;
};

struct RelaxedState {
  Box box;
  std::vector<Particle> p;
  double t = 0, delta = 0;
  double rate = 0;  // collisions per unit time in the relaxed state
};

RelaxedState relaxed_state(double nu, double e, std::uint64_t seed, double relax) {
  RelaxedState s;
  s.box = Box{{20, 10, 40}, 1.0};
  Rng rng(seed);
  auto p = compress_lubachevsky_stillinger(s.box, particle_count(s.box, nu), rng, 0.02);
  impose_shear_flow(s.box, p, start_temperature(nu, e, s.box.shear_rate), rng);
  Simulation sim(s.box, std::move(p), DynamicsParams{.restitution = e});
  sim.run(StopCondition{.time = relax});
  const double t0 = sim.time();
  const std::uint64_t c0 = sim.counts().collisions;
  sim.run(StopCondition{.collisions = 20 * sim.size() / 2});
  s.rate = static_cast<double>(sim.counts().collisions - c0) / (sim.time() - t0);
  sim.synchronise();
  s.p = sim.particles();
  s.t = sim.time();
  s.delta = sim.delta();
  return s;
}

const std::vector<std::string> kObserverNames = {"tcoll", "cn", "rdf", "corr", "profile"};

struct ObsConfig {
  std::string name;
  bool scalars;
  std::vector<std::string> observe;
  std::map<std::string, double> options = {};  // --observer-param
};

struct ObsResult {
  double cpu = 0;
  std::uint64_t collisions = 0;
  double snapshots = 0;  // snapshots taken by the snapshot observers of the configuration
  std::uint64_t state = 0, events = 0;
};

ObsResult run_config(const RelaxedState& s, double e, const ObsConfig& k, double cpp, bool hash_events) {
  Simulation sim(s.box, s.p, DynamicsParams{.restitution = e}, s.t, s.delta);
  const std::size_t n = sim.size();
  // As execute_run(): C N / 2 collisions in 50 blocks, 20 samples per block.
  const auto total = static_cast<std::uint64_t>(std::ceil(cpp * static_cast<double>(n) / 2.0));
  const std::uint64_t per_block = std::max<std::uint64_t>(1, (total + 49) / 50);
  const double dt_sample = static_cast<double>(per_block) / s.rate / 20.0;
  ScalarsObserver scalars(s.box, n, sim.time(), per_block);
  if (k.scalars) {
    sim.add_collision_observer(&scalars);
    sim.add_sample_observer(&scalars);
  }
  sim.set_sample_interval(dt_sample);
  const ObserverContext ctx{s.box, n, e, sim.time(), per_block, dt_sample, 0.0, k.options};
  std::vector<std::unique_ptr<MeasurementObserver>> extra;
  for (const auto& name : k.observe) {
    extra.push_back(make_observer(name, ctx));
    if (extra.back()->wants_collisions()) sim.add_collision_observer(extra.back().get());
    if (extra.back()->wants_samples()) sim.add_sample_observer(extra.back().get());
  }
  EventHash eh;
  if (hash_events) sim.add_collision_observer(&eh);
  const std::uint64_t c0 = sim.counts().collisions;
  const double t0 = cpu_seconds();
  sim.run(StopCondition{.collisions = total});
  ObsResult r;
  r.cpu = cpu_seconds() - t0;
  r.collisions = sim.counts().collisions - c0;
  if (k.scalars) scalars.finish(sim.time());
  for (auto& o : extra) {
    o->finish(sim.time());
    if (auto* q = dynamic_cast<RdfObserver*>(o.get())) r.snapshots += q->snapshots();
    if (auto* q = dynamic_cast<CorrObserver*>(o.get())) r.snapshots += q->snapshots();
    if (auto* q = dynamic_cast<ProfileObserver*>(o.get())) {
      const auto& b = q->sums();
      for (std::size_t i = 0; i < b.blocks(); ++i) r.snapshots += b.block(i)[0];  // column 0: snapshots
    }
  }
  sim.clear_observers();
  sim.synchronise();
  Hash h;
  for (const auto& a : sim.particles()) {
    h.add(a.x);
    h.add(a.y);
    h.add(a.z);
    h.add(a.vx);
    h.add(a.vy);
    h.add(a.vz);
  }
  h.add(sim.time());
  h.add(static_cast<std::uint64_t>(sim.counts().collisions));
  r.state = h.h;
  r.events = eh.hash.h;
  return r;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t m = v.size() / 2;
  return v.size() % 2 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

void observer_costs(int repeat, double cpp, const std::string& only) {
  std::vector<ObsConfig> cfg = {{"bare (nothing attached)", false, {}},
                                {"off (core scalars)", true, {}},
                                {"off again", true, {}}};
  for (const auto& o : kObserverNames) cfg.push_back({o, true, {o}});
  cfg.push_back({"all five", true, kObserverNames});
  // The snapshot observers with (almost) no snapshots: only the first sample's. What remains is
  // their per-collision part (a counter) plus one snapshot.
  for (const char* o : {"rdf", "corr", "profile"})
    cfg.push_back({fmt::format("{} every=1e6 (1 snapshot)", o), true, {o}, {{fmt::format("{}.every", o), 1e6}}});
  // --obs-case: the three references and the configurations whose name contains the substring.
  if (!only.empty())
    std::erase_if(cfg, [&](const ObsConfig& c) {
      return c.name.rfind("bare", 0) != 0 && c.name.rfind("off", 0) != 0 && c.name.find(only) == std::string::npos;
    });
  fmt::print("Observer costs: 20x10x40, Lees–Edwards, gammadot = 1, e = 0.92; production of {} collisions per "
             "particle as in `edmd run` (50 blocks, 20 samples per block), observers at their defaults; every "
             "configuration starts from the same relaxed state (seed 1, T0 = {}, 30 strain units + 10 collisions "
             "per particle); configurations interleaved, median of {} repeats (CPU time of this thread). "
             "Load average at start: {}\n\n",
             cpp, g_start == Start::hot ? "100" : "the kinetic theory's steady T", repeat, load_average());
  fmt::print("| nu | configuration | snapshots/run | ns/coll (CPU) | cost vs off | (range over repeats) | min vs min | "
             "extra per snapshot (ms) | extra per collision (ns) | final state, event hash = off's |\n"
             "|---|---|---|---|---|---|---|---|---|---|\n");
  for (double nu : {0.40, 0.58}) {
    const double e = 0.92;
    const RelaxedState s = relaxed_state(nu, e, 1, 30.0);
    const std::size_t nk = cfg.size();
    std::vector<ObsResult> check(nk);
    for (std::size_t k = 0; k < nk; ++k) check[k] = run_config(s, e, cfg[k], cpp, true);  // untimed: hashes
    std::vector<std::vector<ObsResult>> res(nk);
    for (int r = 0; r < repeat; ++r)
      for (std::size_t k = 0; k < nk; ++k) res[k].push_back(run_config(s, e, cfg[k], cpp, false));
    const std::size_t off = 1;
    for (std::size_t k = 0; k < nk; ++k) {
      std::vector<double> ns, rel, extra;
      double amin = 1e300, bmin = 1e300;
      for (int r = 0; r < repeat; ++r) {
        const auto& a = res[k][r];
        const auto& b = res[off][r];
        ns.push_back(1e9 * a.cpu / static_cast<double>(a.collisions));
        rel.push_back(a.cpu / b.cpu - 1.0);
        extra.push_back(a.cpu - b.cpu);
        amin = std::min(amin, a.cpu);
        bmin = std::min(bmin, b.cpu);
      }
      const bool same = check[k].state == check[off].state && check[k].events == check[off].events &&
                        res[k][0].state == check[off].state;
      const double snaps = res[k][0].snapshots;
      const double dx = median(extra);
      const auto [rmin, rmax] = std::minmax_element(rel.begin(), rel.end());
      fmt::print("| {:.2f} | {} | {} | {:.0f} | {:+.1f}% | {:+.1f}..{:+.1f}% | {:+.1f}% | {} | {:.1f} | {} |\n", nu,
                 cfg[k].name, snaps > 0 ? fmt::format("{:.0f}", snaps) : "-", median(ns), 100.0 * median(rel),
                 100.0 * *rmin, 100.0 * *rmax, 100.0 * (amin / bmin - 1.0),
                 snaps > 0 ? fmt::format("{:.2f}", 1e3 * dx / snaps) : "-",
                 1e9 * dx / static_cast<double>(res[k][0].collisions),
                 same ? fmt::format("yes ({:016x})", check[k].events) : "NO");
      std::fflush(stdout);
    }
  }
  fmt::print("\nLoad average at end: {}\n\n", load_average());
}


void scaling(std::size_t nmax, double cpp) {
  fmt::print("Scaling: elastic, periodic cubic box, nu = 0.40 from FCC (20 collisions per particle of warm-up), "
             "{} collisions per particle timed, particle order {}. Load average at start: {}\n\n",
             cpp, order_name(g_order), load_average());
  fmt::print("| N | ns/coll (CPU) | ratio to smallest N | rebuilds/coll | stale/coll | mean list | engine bytes/particle | "
             "peak RSS (MB) |\n|---|---|---|---|---|---|---|---|\n");
  double first = 0;
  for (int m : {6, 13, 14, 29, 63}) {  // 13: N = 8788, the size of issue 6's reference rates
    const std::size_t n = 4 * static_cast<std::size_t>(m) * m * m;
    if (n > nmax) break;
    // An FCC lattice at the state point with Maxwellian velocities (the tests' configurations).
    const Box box = test::cubic_box(n, 0.40, 0.0);
    Rng rng(7);
    auto p = test::fcc(box, m, rng);
    test::thermalise(box, p, 1.0, rng);
    reorder(box, p, rng);
    Simulation sim(box, std::move(p), DynamicsParams{});
    if (g_tuned) sim.set_tuning(g_tuning);
    sim.run(StopCondition{.collisions = 20 * n / 2});
    const EventCounts c0 = sim.counts();
    const double t0 = cpu_seconds();
    sim.run(StopCondition{.collisions = static_cast<std::uint64_t>(cpp * static_cast<double>(n) / 2)});
    const double cpu = cpu_seconds() - t0;
    const EventCounts c = sim.counts() - c0;
    const double nc = static_cast<double>(c.collisions);
    const double ns = 1e9 * cpu / nc;
    if (first == 0) first = ns;
    fmt::print("| {} | {:.0f} | {:.2f} | {:.3f} | {:.3f} | {:.1f} | {:.1f} | {:.0f} |\n", n, ns, ns / first,
               static_cast<double>(c.list_rebuilds) / nc, static_cast<double>(c.stale) / nc, mean_list(sim),
               static_cast<double>(sim.memory_bytes()) / static_cast<double>(n), peak_rss_mb());
    std::fflush(stdout);
  }
  fmt::print("\nLoad average at end: {}\n", load_average());
}

}  // namespace

int main(int argc, char** argv) {
#if defined(EDMD_DISPATCH_V4)
  // As `edmd` does: the x86-64-v4 or else the x86-64-v3 build where the CPU has it (EDMD_ISA=x86-64
  // measures the baseline, EDMD_ISA=x86-64-v3 the AVX2 build).
  edmd::exec_isa_variant(argv, EDMD_DISPATCH_V4, EDMD_DISPATCH_V3, "edmd_bench");
#endif
  fmt::print("edmd_bench: engine {} built for {}\n", edmd::git_version(), edmd::isa_level());
  int repeat = 3;
  double cpp = 50.0, scaling_cpp = 10.0;
  bool run_workload = true, run_scaling = false, run_observers = false;
  int obs_repeat = 5;
  std::string obs_only;
  double obs_cpp = 200.0;
  std::size_t scaling_max = 1100000;
  std::string only;
  for (int a = 1; a < argc; ++a) {
    auto arg = [&](const char* name) { return !std::strcmp(argv[a], name) && a + 1 < argc; };
    if (arg("--repeat")) repeat = std::atoi(argv[++a]);
    else if (arg("--cpp")) cpp = std::atof(argv[++a]);
    else if (!std::strcmp(argv[a], "--quick")) {
      repeat = 1;
      cpp = 20.0;
    } else if (arg("--case")) only = argv[++a];
    else if (!std::strcmp(argv[a], "--no-workload")) run_workload = false;
    else if (!std::strcmp(argv[a], "--scaling")) run_scaling = true;
    else if (!std::strcmp(argv[a], "--observers")) run_observers = true;
    else if (arg("--obs-repeat")) obs_repeat = std::atoi(argv[++a]);
    else if (arg("--obs-case")) obs_only = argv[++a];
    else if (arg("--obs-cpp")) obs_cpp = std::atof(argv[++a]);
    else if (arg("--scaling-max")) scaling_max = static_cast<std::size_t>(std::atof(argv[++a]));
    else if (arg("--scaling-cpp")) scaling_cpp = std::atof(argv[++a]);
    else if (arg("--box")) {
      if (std::sscanf(argv[++a], "%lf,%lf,%lf", &g_box[0], &g_box[1], &g_box[2]) != 3 ||
          !(g_box[0] > 0 && g_box[1] > 0 && g_box[2] > 0)) {
        fmt::print(stderr, "edmd_bench: --box needs three positive edges LX,LY,LZ, not '{}'\n", argv[a]);
        return 2;
      }
    } else if (arg("--start")) {
      const std::string o = argv[++a];
      if (o == "theory") g_start = Start::theory;
      else if (o == "hot") g_start = Start::hot;
      else {
        fmt::print(stderr, "edmd_bench: --start must be theory or hot, not '{}'\n", o);
        return 2;
      }
    } else if (arg("--order")) {
      const std::string o = argv[++a];
      if (o == "prepared") g_order = Order::prepared;
      else if (o == "random") g_order = Order::random;
      else if (o == "morton") g_order = Order::morton;
      else {
        fmt::print(stderr, "edmd_bench: --order must be prepared, random or morton, not '{}'\n", o);
        return 2;
      }
    }
    else if (arg("--skin")) {
      g_tuning.skin = std::atof(argv[++a]);
      g_tuned = true;
    } else if (arg("--life")) {
      g_tuning.list_lifetime = std::atof(argv[++a]);
      g_tuned = true;
    } else if (arg("--frame")) {
      g_tuning.frame_period = std::atof(argv[++a]);
      g_tuned = true;
    } else if (arg("--cell")) {
      g_tuning.cell_width = std::atof(argv[++a]);
      g_tuned = true;
    } else if (arg("--lookahead")) {
      g_tuning.lookahead = std::atoi(argv[++a]);
      g_tuned = true;
    } else if (arg("--sort")) {
      g_tuning.sort_every = std::atof(argv[++a]);
      g_tuned = true;
    } else {
      fmt::print(stderr,
                 "usage: edmd_bench [--repeat R] [--cpp C] [--quick] [--case SUBSTRING] [--no-workload] [--scaling]\n"
                 "                  [--observers] [--obs-repeat R] [--obs-cpp C] [--obs-case SUBSTRING]\n"
                 "                  [--scaling-max N] [--scaling-cpp C] [--skin S] [--life L] [--frame F] [--cell W] [--lookahead 0|1|2]\n"
                 "                  [--sort C] [--box LX,LY,LZ] [--order prepared|random|morton]\n"
                 "                  [--start theory|hot]\n");
      return 2;
    }
  }
  if (run_workload) workload(repeat, cpp, only);
  if (run_observers) observer_costs(obs_repeat, obs_cpp, obs_only);
  if (run_scaling) scaling(scaling_max, scaling_cpp);
}
