// `edmd`: the command line. Exceptions from the library become one-line messages and exit codes
// here and only here: 0 success, 1 runtime failure (I/O, physics), 2 bad input.
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <unistd.h>

#include <csignal>
#include <cstdlib>
#include <cstdio>
#include <iostream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "edmd/error.hpp"
#include "edmd/export.hpp"
#include "edmd/observers/registry.hpp"
#include "edmd/h5md_reader.hpp"
#include "edmd/isa_dispatch.hpp"
#include "edmd/run.hpp"
#include "edmd/theory_table.hpp"
#include "edmd/version.hpp"

namespace {

std::string join_args(int argc, char** argv) {
  std::string s;
  for (int i = 0; i < argc; ++i) {
    if (i) s += ' ';
    s += argv[i];
  }
  return s;
}

// Readers of run files run under a watchdog: HDF5 1.10 can loop for ever on some corrupt files
// (found by fuzzing), and a user must get an error, not a hang. EDMD_READ_TIMEOUT (seconds,
// default 60) sets it.
void start_read_watchdog() {
  static constexpr char msg[] = "edmd: error: reading the run file timed out (corrupt file?)\n";
  std::signal(SIGALRM, [](int) {
    const ssize_t w = ::write(2, msg, sizeof msg - 1);
    (void)w;
    std::_Exit(1);
  });
  unsigned secs = 60;
  if (const char* e = std::getenv("EDMD_READ_TIMEOUT")) secs = static_cast<unsigned>(std::strtoul(e, nullptr, 10));
  if (secs > 0) ::alarm(secs);
}

// The whole of text as a number (std::stod alone accepts "1.5abc"); nullopt otherwise.
std::optional<double> parse_number(const std::string& text) {
  try {
    std::size_t used = 0;
    const double v = std::stod(text, &used);
    if (used == text.size()) return v;
  } catch (const std::exception&) {
  }
  return std::nullopt;
}

std::vector<double> parse_box(const std::string& text) {
  std::vector<double> v;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    const auto x = parse_number(item);
    if (!x) throw edmd::InputError(fmt::format("--box {}: expected three numbers LX,LY,LZ", text));
    v.push_back(*x);
  }
  if (v.size() != 3) throw edmd::InputError(fmt::format("--box {}: expected three numbers LX,LY,LZ", text));
  return v;
}

int cmd_summary(const std::vector<std::string>& files) {
  for (const auto& f : files) {
    edmd::io::H5Reader r(f);
    if (!r.exists("/results")) throw edmd::IoError(fmt::format("{}: /results: missing (incomplete run file)", f));
    if (files.size() > 1) fmt::print("# {}\n", f);
    for (const auto& name : r.list("/results")) {
      const std::string path = "/results/" + name;
      fmt::print("{} {:.12g} {:.6g}\n", name, r.read_scalar(path), r.attr_double(path, "error"));
    }
  }
  return 0;
}

int cmd_theory_from(const std::vector<std::string>& files) {
  // Everything is read before anything is printed: a bad file leaves no partial table.
  std::vector<edmd::theory::AtMeasured> rows;
  for (const auto& f : files) {
    edmd::io::H5Reader r(f);
    const double nu = r.attr_double("/parameters", "nu_actual");
    const double e = r.attr_double("/parameters", "restitution");
    const double rate = r.attr_double("/parameters", "shear_rate");
    const double T = r.read_scalar("/results/temperature");
    const double omega0 = r.read_scalar("/results/collision_frequency");
    if (!r.exists("/results/collisional_temperature"))
      throw edmd::InputError(fmt::format("{}: no collisional_temperature in the run (run it with --observe tcoll)", f));
    const double tcoll = r.read_scalar("/results/collisional_temperature");
    rows.push_back(edmd::theory::at_measured(nu, e, T, tcoll, omega0, rate));
  }
  edmd::theory::write_measured_header(std::cout);
  for (const auto& m : rows) edmd::theory::write_measured_row(std::cout, m);
  return 0;
}

int cli_main(int argc, char** argv) {
  CLI::App app{fmt::format(
      "edmd {} ({}, {}): event-driven MD of smooth inelastic hard spheres under Lees-Edwards shear.\n"
      "Reduced units: sphere diameter sigma = 1, mass m = 1, shear rate gammadot = 1 (time in 1/gammadot);\n"
      "unsheared runs measure time in sigma sqrt(m/T0) with T0 the initial temperature.",
      edmd::project_version(), edmd::git_version(), edmd::isa_level())};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string(edmd::git_version()));

  edmd::RunParams rp;
  std::string box_text = "20,10,40";
  std::string temperature;
  auto* run = app.add_subcommand("run", "prepare, relax and measure one state point; write an H5MD file");
  run->add_option("--nu", rp.nu, "packing fraction (pi/6) N sigma^3 / V, in (0, 0.64); N = nearest integer")->required();
  run->add_option("--e", rp.restitution, "normal restitution coefficient, in (0, 1]")->required();
  run->add_option("--box", box_text, "box edges LX,LY,LZ in sigma (x flow, y vorticity, z gradient)")->capture_default_str();
  run->add_option("--shear-rate", rp.shear_rate, "shear rate gammadot (1 sets the time unit; 0 = no shear)")->capture_default_str();
  run->add_option("--seed", rp.seed, "random seed (a run is fixed by its parameters and seed)")->capture_default_str();
  run->add_option("--relax", rp.relax, "relaxation before measuring: strain gammadot t (time if unsheared)")->capture_default_str();
  run->add_option("--collisions-per-particle", rp.collisions_per_particle,
                  "production length C: the production holds C N / 2 collisions")->required();
  run->add_option("--out", rp.out, "output file (.h5, H5MD layout); written atomically")->required();
  run->add_option("--from", rp.from, "start from the final configuration of this run file (skips preparation)");
  run->add_option("--temperature", temperature,
                  "initial peculiar temperature T0 in m sigma^2 gammadot^2 (default 100 sheared, as in the paper; 1 unsheared), "
                  "or 'theory': the kinetic theory's steady temperature of (nu, e) (Garzo-Dufty, Torquato g0; sheared, e < 1), "
                  "a start that reaches the steady state in far less strain than the hot one");
  run->add_option("--compression-rate", rp.compression_rate,
                  "Lubachevsky-Stillinger growth rate of the diameter, sigma per unit time at T = 1")->capture_default_str();
  run->add_option("--tc-time", rp.tc_time,
                  "TC model (Luding-McNamara): collisions within this time of a previous one are elastic; 0 = off")
      ->capture_default_str();
  run->add_option("--batches", rp.batches, "production blocks for the batch-means errors")->capture_default_str();
  run->add_option("--target-error", rp.target_error,
                  "stop the production when the relative batch-means errors of T, N, S, Gamma and omega0, and of the "
                  "observers' summaries (tcoll: T_coll; cn: <c_n^2>/4 of P_interval; rdf: contact value; corr: noise of "
                  "the longitudinal curves relative to their amplitude), are all "
                  "below this and the production's first and last quarters agree in T (0 = off; --collisions-per-particle is "
                  "then the maximum)")->capture_default_str();
  run->add_option("--block-collisions-per-particle", rp.block_collisions_per_particle,
                  "with --target-error: block length in collisions per particle (at least 20 blocks)")->capture_default_str();
  run->add_option("--min-collisions-per-particle", rp.min_collisions_per_particle,
                  "with --target-error: the shortest production (collisions per particle): batch-means errors cannot "
                  "see drifts slower than the run so far")->capture_default_str();
  run->add_option("--sample-interval", rp.sample_interval,
                  "time between samples of the kinetic quantities; 0 = automatic (20 per block)")->capture_default_str();
  run->add_option("--sort-every", rp.sort_every,
                  "engine: re-order the particles in memory along a Z-order curve every this many collisions per "
                  "particle (faster beyond the CPU caches; the events stay those of a run without it): 0 = auto "
                  "(from 262144 particles), < 0 = never")->capture_default_str();
  std::string observe_text;
  {
    std::string desc = "comma-separated paper observers for the production (the core scalars are always on):";
    for (const auto& o : edmd::observer_catalogue()) desc += "\n  " + o.name + ": " + o.description;
    run->add_option("--observe", observe_text, desc);
  }
  std::vector<std::string> observer_params;
  {
    std::string desc = "observer setting KEY=VALUE (repeatable):";
    for (const auto& q : edmd::observer_parameters()) desc += "\n  " + q.key + ": " + q.description;
    run->add_option("--observer-param", observer_params, desc);
  }
  run->add_option("--checkpoint", rp.checkpoint_file,
                  "checkpoint file (default OUT.checkpoint); the same command resumes from it, bit-identically, and "
                  "it is removed when the run completes");
  run->add_option("--checkpoint-wall", rp.checkpoint_wall,
                  "write a checkpoint every this many wall-clock seconds (0 = not by wall time); one is also written on "
                  "SIGINT/SIGTERM")->capture_default_str();
  run->add_option("--checkpoint-strain", rp.checkpoint_strain,
                  "write a checkpoint every this much strain gammadot t (time if unsheared; 0 = not by strain)")
      ->capture_default_str();
  bool no_checkpoint = false;
  run->add_flag("--no-checkpoint", no_checkpoint, "no checkpoints at all (not even on a signal) and no resuming");
  bool quiet = false;
  run->add_flag("--quiet", quiet, "no progress lines on stderr");

  std::vector<std::string> summary_files;
  auto* summary = app.add_subcommand("summary", "print every time-averaged scalar of run files: name value error");
  summary->add_option("files", summary_files, "run files (.h5)")->required();

  double th_e = 0.0;
  std::string th_g0 = "torquato";
  edmd::theory::TableOptions topt{};
  std::vector<std::string> th_from;
  auto* theory = app.add_subcommand(
      "theory", "Garzo-Dufty kinetic theory (the paper's Table I): a table over nu, or at measured state points");
  theory->add_option("--e", th_e, "restitution coefficient (table mode)");
  theory->add_option("--g0", th_g0, "contact value model for the table: torquato or cs")
      ->check(CLI::IsMember({"torquato", "cs"}))->capture_default_str();
  theory->add_option("--nu-min", topt.nu_min, "first packing fraction")->capture_default_str();
  theory->add_option("--nu-max", topt.nu_max, "last packing fraction")->capture_default_str();
  theory->add_option("--dnu", topt.dnu, "packing fraction step")->capture_default_str();
  theory->add_option("--from", th_from,
                     "run files: evaluate the theory with the measured g0,m at their (nu, T, T_coll, omega0)");

  std::string ex_file, ex_what, ex_components;
  std::string ex_desc = "table to write:";
  for (const auto& [name, d] : edmd::export_catalogue()) ex_desc += fmt::format("\n  {}: {}", name, d);
  auto* exp = app.add_subcommand("export", "write a gnuplot-ready text table (header names columns and units) from a run file");
  exp->add_option("file", ex_file, "run file (.h5)")->required();
  exp->add_option("what", ex_what, ex_desc)->required();
  exp->add_option("--components", ex_components, "comma-separated components (e.g. for corr: x:xx,x:xy); default all");

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "edmd: error: %s\n", e.what());
    return 2;
  }

  try {
    if (*run) {
      const auto b = parse_box(box_text);
      rp.box = {b[0], b[1], b[2]};
      if (temperature == "theory")
        rp.initial_temperature_from_theory = true;
      else if (run->count("--temperature")) {
        rp.initial_temperature = parse_number(temperature);
        if (!rp.initial_temperature)
          throw edmd::InputError(fmt::format("--temperature {}: expected a number or 'theory'", temperature));
      }
      rp.progress = !quiet;
      rp.checkpoint = !no_checkpoint;
      for (const auto& kv : observer_params) {
        const auto eq = kv.find('=');
        const auto v = eq == std::string::npos ? std::nullopt : parse_number(kv.substr(eq + 1));
        if (!v) throw edmd::InputError(fmt::format("--observer-param {}: expected KEY=NUMBER", kv));
        rp.observer_options[kv.substr(0, eq)] = *v;
      }
      {
        std::stringstream ss(observe_text);
        std::string item;
        while (std::getline(ss, item, ','))
          if (!item.empty()) rp.observe.push_back(item);
      }
      rp.command_line = join_args(argc, argv);
      std::signal(SIGINT, [](int s) { edmd::request_interrupt(s); });
      std::signal(SIGTERM, [](int s) { edmd::request_interrupt(s); });
      const auto o = edmd::execute_run(rp);
      if (!quiet)
        fmt::print(stderr, "edmd: wrote {} (N = {}, {} production collisions, {:.3g} collisions/s)\n", rp.out, o.n,
                   o.production_collisions, o.collisions_per_second);
      return 0;
    }
    if (*summary || *exp || (*theory && !th_from.empty())) start_read_watchdog();
    if (*summary) return cmd_summary(summary_files);
    if (*exp) {
      edmd::ExportOptions eo;
      std::stringstream ss(ex_components);
      std::string item;
      while (std::getline(ss, item, ','))
        if (!item.empty()) eo.components.push_back(item);
      edmd::export_table(ex_file, ex_what, eo, std::cout);
      return 0;
    }
    if (*theory) {
      if (!th_from.empty()) return cmd_theory_from(th_from);
      if (!theory->count("--e")) throw edmd::InputError("theory: --e is required without --from");
      topt.e = th_e;
      topt.g0 = th_g0 == "cs" ? edmd::theory::G0Model::cs : edmd::theory::G0Model::torquato;
      edmd::theory::write_table(std::cout, topt);
      return 0;
    }
  } catch (const edmd::Interrupted& e) {
    std::fprintf(stderr, "edmd: %s\n", e.what());
    return 128 + e.signal;
  } catch (const edmd::InputError& e) {
    std::fprintf(stderr, "edmd: error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "edmd: error: %s\n", e.what());
    return 1;
  }
  return 0;
}

}  // namespace

// Anything the command line itself throws outside its handlers (setting up the parser, a bad
// allocation) is reported like every other error instead of terminating the process.
int main(int argc, char** argv) {
#if defined(EDMD_DISPATCH_V4)
  edmd::exec_isa_variant(argv, EDMD_DISPATCH_V4, EDMD_DISPATCH_V3, "edmd");  // a faster build of this engine, if it can run
#endif
  try {
    return cli_main(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "edmd: error: %s\n", e.what());
  } catch (...) {
    std::fputs("edmd: error: unknown exception\n", stderr);
  }
  return 1;
}
