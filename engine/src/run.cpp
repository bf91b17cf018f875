#include "edmd/run.hpp"

#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fmt/format.h>
#include <memory>
#include <numbers>
#include <optional>
#include <sstream>

#include "edmd/checkpoint.hpp"
#include "edmd/error.hpp"
#include "edmd/h5md_reader.hpp"
#include "edmd/h5md_writer.hpp"
#include "edmd/observers/registry.hpp"
#include "edmd/observers/scalars.hpp"
#include "edmd/prepare.hpp"
#include "edmd/random.hpp"
#include "edmd/simulation.hpp"
#include "edmd/theory.hpp"
#include "edmd/version.hpp"

namespace edmd {

namespace {
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

bool finite_positive(double x) { return std::isfinite(x) && x > 0.0; }

struct Start {
  std::vector<Particle> particles;
  double time = 0.0;
  double delta = 0.0;
};

Start read_start(const std::string& file, const Box& box) {
  io::H5Reader r(file);
  std::vector<std::size_t> dims;
  const auto pos = r.read_doubles("/particles/all/position/value", &dims);
  const auto vel = r.read_doubles("/particles/all/velocity/value");
  const auto edges = r.attr_doubles("/particles/all/box", "edges");
  if (edges.size() != 3 || pos.size() % 3 != 0 || vel.size() != pos.size())
    throw IoError(fmt::format("{}: /particles/all: inconsistent configuration", file));
  for (int d = 0; d < 3; ++d)
    if (std::abs(edges[d] - box.L[d]) > 1e-12 * box.L[d])
      throw InputError(fmt::format("--box {},{},{} contradicts the box {},{},{} of --from {}", box.L[0], box.L[1],
                                   box.L[2], edges[0], edges[1], edges[2], file));
  Start s;
  const std::size_t n = pos.size() / 3;
  s.particles.resize(n);
  const double file_rate = r.attr_double("/particles/all/box", "shear_rate");
  for (std::size_t i = 0; i < n; ++i) {
    Particle& a = s.particles[i];
    a.x = pos[3 * i];
    a.y = pos[3 * i + 1];
    a.z = pos[3 * i + 2];
    // Keep the peculiar velocity when the shear rate changes between runs.
    a.vx = vel[3 * i] + (box.shear_rate - file_rate) * a.z;
    a.vy = vel[3 * i + 1];
    a.vz = vel[3 * i + 2];
  }
  s.time = r.attr_double("/particles/all/box", "time");
  s.delta = box.shear_rate != 0.0 && file_rate == box.shear_rate
                ? r.attr_double("/particles/all/box", "lees_edwards_offset")
                : 0.0;
  return s;
}

class Progress {
 public:
  Progress(bool on, std::string phase) : on_(on), phase_(std::move(phase)), t0_(Clock::now()), last_(t0_) {}
  void update(double fraction, std::uint64_t collisions, double strain) {
    if (!on_) return;
    const auto now = Clock::now();
    if (std::chrono::duration<double>(now - last_).count() < 5.0) return;
    last_ = now;
    const double el = seconds_since(t0_);
    const double eta = fraction > 0.0 ? el * (1.0 - fraction) / fraction : 0.0;
    fmt::print(stderr, "edmd: {}: {:5.1f}%  strain {:.4g}  {:.3g} collisions/s  {:.0f} s left\n", phase_,
               100.0 * fraction, strain, static_cast<double>(collisions) / el, eta);
  }

 private:
  bool on_;
  std::string phase_;
  Clock::time_point t0_, last_;
};

void write_counts(io::H5Writer& w, const std::string& path, const EventCounts& c) {
  w.create_group(path);
  w.set_attr(path, "collisions", static_cast<std::int64_t>(c.collisions));
  w.set_attr(path, "stale_predictions", static_cast<std::int64_t>(c.stale));
  w.set_attr(path, "cell_crossings", static_cast<std::int64_t>(c.cell_crossings));
  w.set_attr(path, "boundary_crossings", static_cast<std::int64_t>(c.boundary_crossings));
  w.set_attr(path, "window_shifts", static_cast<std::int64_t>(c.window_shifts));
  w.set_attr(path, "list_rebuilds", static_cast<std::int64_t>(c.list_rebuilds));
  w.set_attr(path, "list_expiries", static_cast<std::int64_t>(c.list_expiries));
  w.set_attr(path, "list_candidates", static_cast<std::int64_t>(c.list_candidates));
  w.set_attr(path, "samples", static_cast<std::int64_t>(c.samples));
  w.set_attr(path, "tc_elastic_collisions", static_cast<std::int64_t>(c.tc_elastic));
}

struct Stationarity {
  bool tested = false;
  bool passed = true;
  int extensions = 0;
  double previous = 0.0, last = 0.0, error = 0.0;  // mean T of the earlier and later quarter, error of the difference
};

// Mean temperature of quarters of a series of per-block temperatures: quarter `a` against
// quarter `b` (0-based), each with a batch-means error over 5 sub-batches (the blocks are
// correlated); they agree when |T_b - T_a| <= 3 err + 1% of T_b. Fewer than `min_blocks` blocks:
// too short to tell, passes.
Stationarity compare_quarters(const std::vector<double>& temps, std::size_t a, std::size_t b, std::size_t min_blocks) {
  Stationarity st;
  st.tested = true;
  const std::size_t nb = temps.size();
  if (nb < min_blocks) return st;
  const std::size_t q = nb / 4;
  auto mean_err = [&](std::size_t from, std::size_t len, double& m, double& err) {
    const std::size_t sub = len / 5;
    double bm[5];
    m = 0.0;
    for (int k = 0; k < 5; ++k) {
      bm[k] = 0.0;
      for (std::size_t i = 0; i < sub; ++i) bm[k] += temps[from + k * sub + i];
      bm[k] /= static_cast<double>(sub);
      m += bm[k] / 5.0;
    }
    double v = 0.0;
    for (double x : bm) v += (x - m) * (x - m);
    err = std::sqrt(v / 20.0);
  };
  double ea = 0.0, eb = 0.0;
  // The first two quarters start at the first block, the last two end at the last one (nb need
  // not be a multiple of 4).
  auto start = [&](std::size_t k) { return k < 2 ? k * q : nb - (4 - k) * q; };
  mean_err(start(a), q, st.previous, ea);
  mean_err(start(b), q, st.last, eb);
  st.error = std::sqrt(ea * ea + eb * eb);
  st.passed = std::abs(st.last - st.previous) <= 3.0 * st.error + 0.01 * std::abs(st.last);
  return st;
}

// The transient (one block per sample): its last two quarters.
Stationarity stationarity(const ScalarsObserver& transient) {
  const auto temps = transient.sums().per_block([&](const double* s) { return transient.temperature(s); });
  return compare_quarters(temps, 2, 3, 40);
}

// The production so far (its blocks): first against last quarter, so that a slow drift the
// relaxation did not outlast is seen (batch-means errors alone do not see it).
constexpr std::size_t kMinDriftBlocks = 20;
Stationarity production_drift(const ScalarsObserver& scalars) {
  const auto temps = scalars.sums().per_block([&](const double* s) { return scalars.temperature(s); });
  return compare_quarters(temps, 0, 3, kMinDriftBlocks);
}

constexpr std::size_t kMinTargetBlocks = 20;

// The largest relative error among the observables the run was asked for: the core scalars
// T, N, omega0 (and S under shear, Gamma if inelastic) and each attached observer's accuracy
// estimates. An error that cannot be estimated counts as not reached.
double worst_relative_error(const ScalarsObserver& scalars, const RunParams& p,
                            const std::vector<std::unique_ptr<MeasurementObserver>>& extra) {
  double worst = 0.0;
  auto take = [&](const Estimate& e) {
    const double rel = std::abs(e.error / e.value);
    worst = std::max(worst, std::isfinite(rel) ? rel : kNever);
  };
  for (const auto& r : scalars.results()) {
    const bool wanted = r.name == "temperature" || r.name == "normal_stress" || r.name == "collision_frequency" ||
                        (p.sheared() && r.name == "shear_stress") ||
                        (p.restitution < 1.0 && r.name == "dissipation_rate");
    if (wanted) take(r.estimate);
  }
  for (const auto& o : extra)
    for (const auto& r : o->accuracy_estimates(scalars)) take(r.estimate);
  return worst;
}

// NOLINTNEXTLINE(cppcoreguidelines-avoid-non-const-global-variables): set by the signal handler
std::atomic<int> g_interrupt{0};

void throw_if_interrupted() {
  if (const int sig = g_interrupt.load(std::memory_order_relaxed))
    throw Interrupted(fmt::format("interrupted by signal {}: no output written", sig), sig);
}

}  // namespace

void request_interrupt(int signo) noexcept { g_interrupt.store(signo, std::memory_order_relaxed); }

void validate(const RunParams& p) {
  for (int d = 0; d < 3; ++d)
    if (!finite_positive(p.box[d]))
      throw InputError(fmt::format("--box: edge {} = {} must be a positive length", "xyz"[d], p.box[d]));
  if (p.from.empty() && !(p.nu > 0.0 && p.nu < 0.64))
    throw InputError(fmt::format("--nu {} must lie in (0, 0.64) (random close packing)", p.nu));
  if (!(p.restitution > 0.0 && p.restitution <= 1.0))
    throw InputError(fmt::format("--e {} must lie in (0, 1]", p.restitution));
  if (!(std::isfinite(p.shear_rate) && p.shear_rate >= 0.0))
    throw InputError(fmt::format("--shear-rate {} must be >= 0", p.shear_rate));
  if (!(std::isfinite(p.relax) && p.relax >= 0.0)) throw InputError(fmt::format("--relax {} must be >= 0", p.relax));
  if (!finite_positive(p.collisions_per_particle))
    throw InputError(fmt::format("--collisions-per-particle {} must be > 0", p.collisions_per_particle));
  if (p.initial_temperature && !finite_positive(*p.initial_temperature))
    throw InputError(fmt::format("--temperature {} must be > 0", *p.initial_temperature));
  if (p.initial_temperature_from_theory) {
    if (p.initial_temperature) throw InputError("--temperature: give a number or 'theory', not both");
    if (!(p.shear_rate > 0.0 && p.restitution < 1.0))
      throw InputError("--temperature theory needs a sheared inelastic run (shear rate > 0, e < 1): only those have a steady temperature");
  }
  if (!finite_positive(p.compression_rate))
    throw InputError(fmt::format("--compression-rate {} must be > 0", p.compression_rate));
  if (!(std::isfinite(p.tc_time) && p.tc_time >= 0.0)) throw InputError(fmt::format("--tc-time {} must be >= 0", p.tc_time));
  if (p.batches < 2) throw InputError(fmt::format("--batches {} must be >= 2", p.batches));
  if (!(std::isfinite(p.target_error) && p.target_error >= 0.0 && p.target_error < 1.0))
    throw InputError(fmt::format("--target-error {} must lie in [0, 1)", p.target_error));
  if (!finite_positive(p.block_collisions_per_particle))
    throw InputError(fmt::format("--block-collisions-per-particle {} must be > 0", p.block_collisions_per_particle));
  if (!(std::isfinite(p.min_collisions_per_particle) && p.min_collisions_per_particle >= 0.0 &&
        p.min_collisions_per_particle <= p.collisions_per_particle))
    throw InputError(fmt::format("--min-collisions-per-particle {} must lie in [0, --collisions-per-particle = {}]",
                                 p.min_collisions_per_particle, p.collisions_per_particle));
  if (!(std::isfinite(p.sample_interval) && p.sample_interval >= 0.0))
    throw InputError(fmt::format("--sample-interval {} must be >= 0", p.sample_interval));
  if (!std::isfinite(p.sort_every))
    throw InputError(fmt::format("--sort-every {} must be a number (0 = auto, < 0 = never)", p.sort_every));
  if (p.out.empty()) throw InputError("--out is required");
  if (!(std::isfinite(p.checkpoint_wall) && p.checkpoint_wall >= 0.0))
    throw InputError(fmt::format("--checkpoint-wall {} must be >= 0 (seconds)", p.checkpoint_wall));
  if (!(std::isfinite(p.checkpoint_strain) && p.checkpoint_strain >= 0.0))
    throw InputError(fmt::format("--checkpoint-strain {} must be >= 0", p.checkpoint_strain));
  if (p.checkpoint && checkpoint_path(p) == p.out) throw InputError("--checkpoint must differ from --out");
  for (std::size_t k = 0; k < p.observe.size(); ++k) {
    const auto& name = p.observe[k];
    bool known = false;
    for (const auto& o : observer_catalogue()) known = known || o.name == name;
    if (!known) throw InputError(fmt::format("--observe: unknown observer '{}'", name));
    for (std::size_t q = 0; q < k; ++q)
      if (p.observe[q] == name) throw InputError(fmt::format("--observe: '{}' given twice", name));
  }
  for (const auto& [key, value] : p.observer_options) {
    bool known = false;
    for (const auto& q : observer_parameters()) known = known || q.key == key;
    if (!known) throw InputError(fmt::format("--observer-param: unknown parameter '{}'", key));
    const std::string obs = key.substr(0, key.find('.'));
    bool on = false;
    for (const auto& name : p.observe) on = on || name == obs;
    if (!on) throw InputError(fmt::format("--observer-param {}: observer '{}' is not in --observe", key, obs));
  }
  const Box box{p.box, p.shear_rate};
  (void)CellList(box);  // throws for a box too small for the cell list
  if (p.from.empty()) {
    const std::size_t n = particle_count(box, p.nu);
    if (n < 2) throw InputError(fmt::format("--nu {} in this box gives N = {} particles; need at least 2", p.nu, n));
  } else if (!std::filesystem::exists(p.from)) {
    throw InputError(fmt::format("--from {}: no such file", p.from));
  }
}

// The kinetic theory's steady temperature of the run's state point (sheared, e < 1).
static double theory_temperature(const RunParams& p) {
  return theory::steady_temperature(p.nu, p.restitution, theory::g0_torquato(p.nu), p.shear_rate);
}

double initial_temperature(const RunParams& p) {
  if (p.initial_temperature_from_theory) return theory_temperature(p);
  return p.initial_temperature.value_or(p.sheared() ? 100.0 : 1.0);
}

std::string run_fingerprint(const RunParams& p) {
  // "option=value;..." with hex floats: exact, so two runs agree here only if identical.
  std::string f = fmt::format(
      "engine={};--nu={:a};--e={:a};--box={:a},{:a},{:a};--shear-rate={:a};--seed={};--relax={:a};"
      "--collisions-per-particle={:a};--from={};--temperature={};--compression-rate={:a};--tc-time={:a};"
      "--batches={};--sample-interval={:a};--target-error={:a};--block-collisions-per-particle={:a};"
      "--min-collisions-per-particle={:a};--sort-every={:a};--observe=",
      git_version(), p.nu, p.restitution, p.box[0], p.box[1], p.box[2], p.shear_rate, p.seed, p.relax,
      p.collisions_per_particle, p.from, p.initial_temperature_from_theory ? std::string("theory")
      : p.initial_temperature       ? fmt::format("{:a}", *p.initial_temperature)
                                    : std::string("default"),
      p.compression_rate, p.tc_time, p.batches, p.sample_interval, p.target_error, p.block_collisions_per_particle,
      p.min_collisions_per_particle, p.sort_every);
  for (std::size_t k = 0; k < p.observe.size(); ++k) f += (k ? "," : "") + p.observe[k];
  f += ";--observer-param=";
  for (const auto& [k, v] : p.observer_options) f += fmt::format("{}:{:a},", k, v);
  return f;
}

std::string checkpoint_path(const RunParams& p) {
  return p.checkpoint_file.empty() ? p.out + ".checkpoint" : p.checkpoint_file;
}

namespace {

// The options in which two fingerprints differ (for the warning).
std::string differences(const std::string& theirs, const std::string& ours) {
  auto fields = [](const std::string& f) {
    std::map<std::string, std::string> m;
    std::stringstream ss(f);
    std::string item;
    while (std::getline(ss, item, ';')) {
      const auto eq = item.find('=');
      m[item.substr(0, eq)] = eq == std::string::npos ? "" : item.substr(eq + 1);
    }
    return m;
  };
  const auto a = fields(theirs), b = fields(ours);
  std::string out;
  for (const auto& [k, v] : b) {
    const auto it = a.find(k);
    if (it == a.end() || it->second != v) out += (out.empty() ? "" : ", ") + k;
  }
  return out.empty() ? "format" : out;
}

enum class Phase : std::uint32_t { relax = 1, production = 2 };

// When to write checkpoints, and writing them.
class Checkpointer {
 public:
  Checkpointer(const RunParams& p, double time_unit)
      : on_(p.checkpoint), path_(checkpoint_path(p)), wall_(p.checkpoint_wall), strain_(p.checkpoint_strain),
        unit_(time_unit), last_wall_(Clock::now()) {}
  bool on() const noexcept { return on_; }
  const std::string& path() const noexcept { return path_; }
  void start(double t) { last_t_ = t; }
  bool due(double t) const {
    if (!on_) return false;
    if (wall_ > 0.0 && seconds_since(last_wall_) >= wall_) return true;
    return strain_ > 0.0 && (t - last_t_) / unit_ >= strain_;
  }
  void write(const ckpt::Writer& w, double t) {
    ckpt::write_file(path_, w);
    last_wall_ = Clock::now();
    last_t_ = t;
  }
  void remove() const {
    if (!on_) return;
    std::error_code ec;
    std::filesystem::remove(path_, ec);
    std::filesystem::remove(path_ + ".tmp", ec);
  }

 private:
  bool on_;
  std::string path_;
  double wall_, strain_, unit_;
  Clock::time_point last_wall_;
  double last_t_ = 0.0;
};

}  // namespace

RunOutcome execute_run(const RunParams& p) {
  validate(p);
  const Box box{p.box, p.shear_rate};
  // The writer is opened first so that an unwritable destination fails before any work.
  io::H5Writer w(p.out);
  const double time_unit = p.sheared() ? 1.0 / p.shear_rate : 1.0;
  Checkpointer ck(p, time_unit);
  const std::string fingerprint = run_fingerprint(p);
  std::optional<ckpt::Reader> resume;
  if (ck.on() && std::filesystem::exists(ck.path())) {
    auto r = ckpt::read_file(ck.path());  // a corrupt checkpoint is an error, never silently redone
    const std::string theirs = r.string("fingerprint");
    if (theirs == fingerprint) {
      resume.emplace(std::move(r));
    } else {
      fmt::print(stderr, "edmd: warning: ignoring checkpoint {}: written for other parameters (differ in {}); starting afresh\n",
                 ck.path(), differences(theirs, fingerprint));
    }
  }
  Rng rng(p.seed);
  const auto t_all = Clock::now();
  const double T0 = initial_temperature(p);

  // The run's state beyond the simulation and the observers: everything a checkpoint holds.
  struct Control {
    Phase phase = Phase::relax;
    std::uint64_t compression_collisions = 0;
    double seg_end = 0.0;  // absolute end of the current relaxation segment
    Stationarity st;
    EventCounts c0, c_relaxed;
    double rate = 0.0, dt_sample = 0.0, t_prod0 = 0.0, worst_error = 0.0;
    std::uint64_t per_block = 0, done = 0;
    double wall_production = 0.0, wall_total = 0.0;  // spent by earlier processes of this run
  } ctl;

  std::unique_ptr<Simulation> sim;
  if (resume) {
    ctl = resume->value<Control>("control");
    sim = Simulation::load(box, *resume, "sim/");
    std::istringstream rs(resume->string("rng"));
    rs >> rng.engine();
    fmt::print(stderr, "edmd: resuming from checkpoint {} ({}, time {:.6g}, {} collisions)\n", ck.path(),
                 ctl.phase == Phase::relax ? "relaxation" : "production", sim->time(), sim->counts().collisions);
  } else {
    Start start;
    if (!p.from.empty()) {
      start = read_start(p.from, box);
      if (p.nu > 0.0 && particle_count(box, p.nu) != start.particles.size())
        throw InputError(fmt::format("--nu {} gives N = {} but --from {} holds N = {}", p.nu,
                                     particle_count(box, p.nu), p.from, start.particles.size()));
    } else {
      const std::size_t n = particle_count(box, p.nu);
      CompressionStats cs;
      start.particles = compress_lubachevsky_stillinger(box, n, rng, p.compression_rate, &cs, throw_if_interrupted);
      ctl.compression_collisions = cs.collisions;
      impose_shear_flow(box, start.particles, T0, rng);
    }
    throw_if_interrupted();
    sim = std::make_unique<Simulation>(box, std::move(start.particles),
                                       DynamicsParams{.restitution = p.restitution, .tc_time = p.tc_time}, start.time,
                                       start.delta, EngineTuning{.sort_every = p.sort_every});
  }
  const std::size_t n = sim->size();
  const double nu_actual = static_cast<double>(n) * std::numbers::pi / 6.0 / box.volume();

  // Relaxation, recording the transient (T and stress against strain) at 200 points per relax.
  const double t_relax = p.relax * time_unit;
  const double relax_dt = t_relax > 0.0 ? t_relax / 200.0 : kNever;
  ScalarsObserver transient(box, n, sim->time(), 0, 1);
  if (resume) transient.load_state(*resume, "transient/");
  ScalarsObserver* scalars_ptr = nullptr;
  std::vector<std::unique_ptr<MeasurementObserver>> extra;

  // Wall time of this process in production (earlier processes' share is in ctl).
  std::optional<Clock::time_point> wall0;
  auto production_wall = [&] { return ctl.wall_production + (wall0 ? seconds_since(*wall0) : 0.0); };
  auto save = [&](Phase phase) {
    ckpt::Writer cw;
    cw.string("fingerprint", fingerprint);
    ctl.phase = phase;
    Control c = ctl;
    c.wall_total += seconds_since(t_all);
    c.wall_production = production_wall();
    cw.value("control", c);
    sim->save(cw, "sim/");
    std::ostringstream rs;
    rs << rng.engine();
    cw.string("rng", rs.str());
    transient.save_state(cw, "transient/");
    if (scalars_ptr) scalars_ptr->save_state(cw, "scalars/");
    for (std::size_t k = 0; k < extra.size(); ++k) extra[k]->save_state(cw, "observer/" + p.observe[k] + "/");
    ck.write(cw, sim->time());
  };
  // After every chunk: a checkpoint when one is due, and always on a signal.
  auto chunk_done = [&](Phase phase) {
    const int sig = g_interrupt.load(std::memory_order_relaxed);
    if (ck.on() && (sig != 0 || ck.due(sim->time()))) save(phase);
    if (sig != 0)
      throw Interrupted(ck.on() ? fmt::format("interrupted by signal {}: no output written; checkpoint in {} "
                                              "(the same command resumes from it)",
                                              sig, ck.path())
                                : fmt::format("interrupted by signal {}: no output written", sig),
                        sig);
  };
  ck.start(sim->time());

  if (ctl.phase == Phase::relax) {
    sim->add_collision_observer(&transient);
    sim->add_sample_observer(&transient);
    if (!resume) {
      sim->set_sample_interval(relax_dt);
      ctl.c0 = sim->counts();
      ctl.seg_end = sim->time() + t_relax;
    }
    // Relaxation in segments: the main one, then extensions of half the relaxation (at most 4)
    // while the stationarity test fails: the mean temperature of the last quarter of the
    // transient must agree with that of the quarter before within 3 standard errors plus 1%.
    if (t_relax > 0.0) {
      Progress prog(p.progress, ctl.st.extensions == 0 ? "relax" : "relax (extended: not yet stationary)");
      for (;;) {
        const double seg_begin = ctl.seg_end - (ctl.st.extensions == 0 ? 1.0 : 0.5) * t_relax;
        while (sim->time() < ctl.seg_end) {
          sim->run(StopCondition{.time = ctl.seg_end, .collisions = 20 * n + 1000});
          chunk_done(Phase::relax);
          prog.update((sim->time() - seg_begin) / (ctl.seg_end - seg_begin), sim->counts().collisions - ctl.c0.collisions,
                      (sim->time() - seg_begin) / time_unit);
        }
        const int ext = ctl.st.extensions;
        ctl.st = stationarity(transient);
        ctl.st.extensions = ext;
        if (ctl.st.passed || ext >= 4) break;
        ctl.st.extensions = ext + 1;
        ctl.seg_end = sim->time() + 0.5 * t_relax;
        prog = Progress(p.progress, "relax (extended: not yet stationary)");
      }
      if (!ctl.st.passed && p.progress)
        fmt::print(stderr, "edmd: warning: the transient is not stationary after {} extensions (T {:.6g} -> {:.6g})\n",
                   ctl.st.extensions, ctl.st.previous, ctl.st.last);
    }
    sim->clear_observers();
    // Rate of the relaxed state: the last 10% of the transient, or a short probe when there is none.
    {
      const auto& sums = transient.sums();
      const std::size_t nb = sums.blocks();
      double coll = 0.0, dur = 0.0;
      for (std::size_t b = nb - std::min<std::size_t>(nb, 20); b < nb; ++b) {
        coll += sums.block(b)[ScalarsObserver::kCollisions];
        dur += sums.block(b)[ScalarsObserver::kTime];
      }
      if (coll < static_cast<double>(n)) {
        const double t = sim->time();
        const std::uint64_t c = sim->counts().collisions;
        sim->set_sample_interval(kNever);
        sim->run(StopCondition{.collisions = n});
        coll = static_cast<double>(sim->counts().collisions - c);
        dur = sim->time() - t;
      }
      ctl.rate = coll / dur;
    }
    ctl.c_relaxed = sim->counts();
  }

  // Production: C N / 2 collisions in `batches` blocks; or, with a target error, blocks of
  // block_collisions_per_particle until the relative errors are reached (C N / 2 at most).
  const auto total = static_cast<std::uint64_t>(std::ceil(p.collisions_per_particle * static_cast<double>(n) / 2.0));
  const auto least = static_cast<std::uint64_t>(std::ceil(p.min_collisions_per_particle * static_cast<double>(n) / 2.0));
  if (ctl.phase == Phase::relax) {
    ctl.per_block =
        p.target_error > 0.0
            ? std::max<std::uint64_t>(1, static_cast<std::uint64_t>(std::ceil(p.block_collisions_per_particle *
                                                                               static_cast<double>(n) / 2.0)))
            : std::max<std::uint64_t>(1, (total + p.batches - 1) / p.batches);
    ctl.dt_sample =
        p.sample_interval > 0.0 ? p.sample_interval : static_cast<double>(ctl.per_block) / ctl.rate / 20.0;
    sim->set_sample_interval(ctl.dt_sample);
    ctl.t_prod0 = sim->time();
    ctl.phase = Phase::production;
  }
  const std::uint64_t per_block = ctl.per_block;
  const double dt_sample = ctl.dt_sample;
  const double t_prod0 = ctl.t_prod0;
  ScalarsObserver scalars(box, n, t_prod0, per_block);
  // The reference temperature scales the c_n bins: fixed by the parameters, so that every seed of
  // a state point bins alike (a run from a file, other than a sheared inelastic one, has no such
  // temperature: its bins are calibrated by its first collisions).
  const double t_ref = p.sheared() && p.restitution < 1.0 ? theory_temperature(p) : p.from.empty() ? T0 : 0.0;
  const ObserverContext ctx{box, n, p.restitution, t_prod0, per_block, dt_sample, t_ref, p.observer_options};
  for (const auto& name : p.observe) extra.push_back(make_observer(name, ctx));
  if (resume && resume->value<Control>("control").phase == Phase::production) {
    scalars.load_state(*resume, "scalars/");
    for (std::size_t k = 0; k < extra.size(); ++k) extra[k]->load_state(*resume, "observer/" + p.observe[k] + "/");
  }
  scalars_ptr = &scalars;
  sim->add_collision_observer(&scalars);
  sim->add_sample_observer(&scalars);
  for (auto& o : extra) {
    if (o->wants_collisions()) sim->add_collision_observer(o.get());
    if (o->wants_samples()) sim->add_sample_observer(o.get());
  }
  wall0 = Clock::now();
  std::string stopped_on = "length";
  {
    Progress prog(p.progress, "production");
    while (ctl.done < total) {
      const std::uint64_t chunk =
          std::min<std::uint64_t>(total - ctl.done, p.target_error > 0.0 ? per_block : 20 * n + 1000);
      sim->run(StopCondition{.collisions = chunk});
      ctl.done += chunk;
      // A drifting mean is not yet a result, however small its error.
      const bool stop_on_error = p.target_error > 0.0 && scalars.sums().blocks() >= kMinTargetBlocks &&
                                 ctl.done >= least &&
                                 (ctl.worst_error = worst_relative_error(scalars, p, extra)) <= p.target_error &&
                                 production_drift(scalars).passed;
      if (stop_on_error) {
        stopped_on = "target_error";
        break;
      }
      if (ctl.done < total) chunk_done(Phase::production);
      prog.update(static_cast<double>(ctl.done) / static_cast<double>(total), ctl.done,
                  (sim->time() - t_prod0) / time_unit);
    }
  }
  const double wall = production_wall();
  scalars.finish(sim->time());
  const Stationarity drift = production_drift(scalars);
  for (auto& o : extra) o->finish(sim->time());
  sim->clear_observers();
  sim->synchronise();
  const EventCounts c_prod = sim->counts() - ctl.c_relaxed;

  // Output.
  w.write_h5md_header(git_version());
  const std::string par = "/parameters";
  w.create_group(par);
  w.set_attr(par, "nu", p.from.empty() ? p.nu : nu_actual);
  w.set_attr(par, "nu_actual", nu_actual);
  w.set_attr(par, "restitution", p.restitution);
  w.set_attr(par, "box", std::vector<double>{p.box[0], p.box[1], p.box[2]});
  w.set_attr(par, "shear_rate", p.shear_rate);
  w.set_attr(par, "seed", static_cast<std::int64_t>(p.seed));
  w.set_attr(par, "N", static_cast<std::int64_t>(n));
  w.set_attr(par, "relax", p.relax);
  w.set_attr(par, "collisions_per_particle", p.collisions_per_particle);
  w.set_attr(par, "initial_temperature", T0);
  w.set_attr(par, "initial_temperature_source",
             std::string(!p.from.empty()                      ? "unused (--from)"
                         : p.initial_temperature_from_theory ? "theory: Garzo-Dufty steady temperature, Torquato g0"
                         : p.initial_temperature             ? "given"
                                                             : "default"));
  w.set_attr(par, "compression_rate", p.compression_rate);
  w.set_attr(par, "tc_time", p.tc_time);
  w.set_attr(par, "batches", static_cast<std::int64_t>(p.batches));
  w.set_attr(par, "target_error", p.target_error);
  w.set_attr(par, "block_collisions_per_particle", p.block_collisions_per_particle);
  w.set_attr(par, "min_collisions_per_particle", p.min_collisions_per_particle);
  w.set_attr(par, "block_collisions", static_cast<std::int64_t>(per_block));
  w.set_attr(par, "sample_interval", dt_sample);
  w.set_attr(par, "from", p.from);
  w.set_attr(par, "sort_every", p.sort_every);
  {
    std::string obs;
    for (const auto& o : p.observe) obs += (obs.empty() ? "" : ",") + o;
    w.set_attr(par, "observe", obs);
    std::string opts;
    for (const auto& [k, v] : p.observer_options) opts += fmt::format("{}{}={}", opts.empty() ? "" : ",", k, v);
    w.set_attr(par, "observer_params", opts);
  }
  w.set_attr(par, "git_version", std::string(git_version()));
  w.set_attr(par, "engine_isa", std::string(isa_level()));  // which build ran it (all give the same bits)
  w.set_attr(par, "command_line", p.command_line);
  w.set_attr(par, "units", std::string("reduced: sigma = m = 1; time in 1/gammadot (sheared) or sigma sqrt(m/T0) (unsheared)"));

  const std::string pa = "/particles/all";
  // In the caller's order (the preparation's), straight from the engine's records: no
  // caller-ordered copy of them at large N, where the engine re-orders its memory.
  const auto& ps = sim->records();
  std::vector<double> pos(3 * n), vel(3 * n);
  for (std::uint32_t k = 0; k < n; ++k) {
    const std::size_t i = sim->caller_index(k);
    pos[3 * i] = ps[k].x;
    pos[3 * i + 1] = ps[k].y;
    pos[3 * i + 2] = ps[k].z;
    vel[3 * i] = ps[k].vx;
    vel[3 * i + 1] = ps[k].vy;
    vel[3 * i + 2] = ps[k].vz;
  }
  w.write(pa + "/position/value", pos, {1, n, 3});
  w.write(pa + "/position/step", std::vector<std::int64_t>{static_cast<std::int64_t>(sim->counts().collisions)}, {1});
  w.write(pa + "/position/time", std::vector<double>{sim->time()}, {1});
  w.write(pa + "/velocity/value", vel, {1, n, 3});
  w.write(pa + "/velocity/step", std::vector<std::int64_t>{static_cast<std::int64_t>(sim->counts().collisions)}, {1});
  w.write(pa + "/velocity/time", std::vector<double>{sim->time()}, {1});
  w.create_group(pa + "/box");
  w.set_attr(pa + "/box", "dimension", std::int64_t{3});
  w.set_attr(pa + "/box", "boundary", std::string(p.sheared() ? "periodic periodic lees-edwards" : "periodic periodic periodic"));
  w.set_attr(pa + "/box", "edges", std::vector<double>{p.box[0], p.box[1], p.box[2]});
  w.set_attr(pa + "/box", "origin", std::vector<double>{0.0, 0.0, -0.5 * p.box[2]});
  w.set_attr(pa + "/box", "lees_edwards_offset", sim->delta());
  w.set_attr(pa + "/box", "shear_rate", p.shear_rate);
  w.set_attr(pa + "/box", "time", sim->time());

  transient.write(w, "/observables/relaxation", false);
  scalars.write(w, "/observables", true);
  for (const auto& o : extra) o->write(w, scalars);

  const std::string dg = "/diagnostics";
  write_counts(w, dg + "/production", c_prod);
  write_counts(w, dg + "/relaxation", ctl.c_relaxed - ctl.c0);
  w.set_attr(dg, "compression_collisions", static_cast<std::int64_t>(ctl.compression_collisions));
  w.set_attr(dg, "production_stopped_on", stopped_on);
  w.set_attr(dg, "production_worst_relative_error", ctl.worst_error);
  w.create_group(dg + "/stationarity");
  w.set_attr(dg + "/stationarity", "tested", static_cast<std::int64_t>(ctl.st.tested));
  w.set_attr(dg + "/stationarity", "passed", static_cast<std::int64_t>(ctl.st.passed));
  w.set_attr(dg + "/stationarity", "extensions", static_cast<std::int64_t>(ctl.st.extensions));
  w.set_attr(dg + "/stationarity", "temperature_third_quarter", ctl.st.previous);
  w.set_attr(dg + "/stationarity", "temperature_last_quarter", ctl.st.last);
  w.set_attr(dg + "/stationarity", "difference_error", ctl.st.error);
  w.set_attr(dg + "/stationarity", "rule", std::string("|T_last - T_third| <= 3 err + 0.01 T_last over the transient's last two quarters"));
  w.create_group(dg + "/production_drift");
  w.set_attr(dg + "/production_drift", "passed", static_cast<std::int64_t>(drift.passed));
  w.set_attr(dg + "/production_drift", "temperature_first_quarter", drift.previous);
  w.set_attr(dg + "/production_drift", "temperature_last_quarter", drift.last);
  w.set_attr(dg + "/production_drift", "difference_error", drift.error);
  w.set_attr(dg + "/production_drift", "rule", fmt::format("|T_last - T_first| <= 3 err + 0.01 T_last over the production's first and last quarters (passes with "
                         "fewer than {} blocks)", kMinDriftBlocks));
  // 1 only for a relaxation that was tested and passed and a production without drift: a run
  // without relaxation (--relax 0, e.g. a continuation) is not known to be stationary.
  w.write_scalar("/results/stationary", ctl.st.tested && ctl.st.passed && drift.passed ? 1.0 : 0.0);
  w.set_attr("/results/stationary", "error", 0.0);
  w.set_attr("/results/stationary", "batches", std::int64_t{0});
  w.set_attr("/results/stationary", "batch_autocorrelation", 0.0);
  w.set_attr("/results/stationary", "unit", std::string("1"));
  w.set_attr("/results/stationary", "description", std::string("1 if the relaxation was tested and passed the stationarity test (0 without relaxation) and the production's first and last quarters agree in T (diagnostics/production_drift)"));
  w.set_attr(dg, "production_time", sim->time() - t_prod0);
  w.set_attr(dg, "production_wall_seconds", wall);
  w.set_attr(dg, "total_wall_seconds", ctl.wall_total + seconds_since(t_all));
  w.set_attr(dg, "collisions_per_second", static_cast<double>(c_prod.collisions) / wall);
  w.set_attr(dg, "engine_memory_bytes", static_cast<std::int64_t>(sim->memory_bytes()));
  w.set_attr(dg, "memory_reorderings", static_cast<std::int64_t>(sim->reorderings()));
  w.commit();
  ck.remove();

  RunOutcome o;
  o.n = n;
  o.production_collisions = c_prod.collisions;
  o.production_wall_seconds = wall;
  o.collisions_per_second = static_cast<double>(c_prod.collisions) / wall;
  return o;
}

}  // namespace edmd
