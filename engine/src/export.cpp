#include "edmd/export.hpp"

#include <cmath>
#include <fmt/format.h>
#include <limits>

#include "edmd/error.hpp"
#include "edmd/h5md_reader.hpp"

namespace edmd {

// Tables (every one: '#' comment lines with the source file, e, nu, N, box, the observer's
// parameters and the units, then exactly one line '# col1 col2 ...', then rows of %.10g numbers;
// NaN is written "nan", which gnuplot treats as a missing point):
//   cn_all, cn_interval  cn_lo cn_hi cn P P_err           (/observables/cn)
//   rdf                  r_lo r_hi r g g_err              (/observables/rdf)
//   corr                 R C_<g>_<ab> C_<g>_<ab>_err ...  (/observables/corr; components "g:ab")
//   profile              z nu nu_err ux ux_err ux_minus_shear ux_minus_shear_err T T_err
//   temperature          time strain T                    (/observables/temperature)
//   blocks               time strain T pressure_xx ... collision_frequency (/observables/block_*)
//   relaxation           the same for the transient       (/observables/relaxation/block_*)

std::vector<std::pair<std::string, std::string>> export_catalogue() {
  return {
      {"cn_all", "P_all(|c_n|): cn_lo cn_hi cn P P_err (needs --observe cn)"},
      {"cn_interval", "P_interval(|c_n|): cn_lo cn_hi cn P P_err (needs --observe cn)"},
      {"rdf", "g(r): r_lo r_hi r g g_err (needs --observe rdf)"},
      {"corr", "C^(g)_ab(R): R C_<g>_<ab> C_<g>_<ab>_err ..., --components g:ab,... (needs --observe corr)"},
      {"profile", "profiles along z: z nu nu_err ux ux_err ux_minus_shear ux_minus_shear_err T T_err "
                  "(needs --observe profile)"},
      {"temperature", "sampled temperature of the production: time strain T"},
      {"blocks", "per-block scalars of the production: time strain T pressure_xx pressure_yy pressure_zz "
                 "pressure_xy pressure_xz pressure_yz dissipation_rate collision_frequency"},
      {"relaxation", "per-block scalars of the relaxation (transient), same columns as blocks"},
  };
}

namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

std::string num(double v) { return fmt::format("{:.10g}", v); }

struct Context {
  const std::string& file;
  const io::H5Reader& r;
  std::ostream& out;
  double shear_rate = 0.0;
};

void row(std::ostream& out, const std::vector<double>& v) {
  std::string s;
  for (std::size_t k = 0; k < v.size(); ++k) {
    if (k) s += ' ';
    s += num(v[k]);
  }
  s += '\n';
  out << s;
}

void header(Context& c, const std::string& what) {
  const auto& r = c.r;
  c.out << "# edmd export " << what << " from " << c.file << "\n";
  const std::string p = "/parameters";
  if (r.exists(p)) {
    const auto box = r.attr_doubles(p, "box");
    c.shear_rate = r.attr_double(p, "shear_rate");
    c.out << "# e = " << num(r.attr_double(p, "restitution")) << ", nu = " << num(r.attr_double(p, "nu_actual"))
          << ", N = " << r.attr_int(p, "N") << ", box = " << num(box.at(0)) << " " << num(box.at(1)) << " "
          << num(box.at(2)) << ", shear_rate = " << num(c.shear_rate) << "\n";
  }
  c.out << "# reduced units: sigma = m = gammadot = 1 (time 1/gammadot, velocity sigma gammadot, temperature "
           "m sigma^2 gammadot^2)\n";
}

void result_comment(Context& c, const std::string& name, const std::string& label) {
  const std::string path = "/results/" + name;
  if (!c.r.exists(path)) return;
  c.out << "# " << label << " = " << num(c.r.read_scalar(path)) << " +- " << num(c.r.attr_double(path, "error"))
        << "\n";
}

void attr_comment(Context& c, const std::string& obj, const std::vector<std::string>& names) {
  std::string s = "#";
  for (const auto& n : names) {
    if (!c.r.has_attr(obj, n)) continue;
    s += " " + n + " = ";
    try {
      s += num(c.r.attr_double(obj, n));
    } catch (const IoError&) {
      s += c.r.attr_string(obj, n);
    }
    s += ",";
  }
  if (s.size() > 1) s.pop_back();
  c.out << s << "\n";
}

void require(Context& c, const std::string& path, const std::string& what, const std::string& observer) {
  if (!c.r.exists(path))
    throw InputError(fmt::format("{}: run file has no {}: run with --observe {}", c.file, what, observer));
}

void columns(Context& c, const std::vector<std::string>& cols) {
  std::string s = "#";
  for (const auto& n : cols) s += " " + n;
  c.out << s << "\n";
}

void export_cn(Context& c, bool interval) {
  const std::string g = "/observables/cn";
  require(c, g, "cn histogram", "cn");
  header(c, interval ? "cn_interval" : "cn_all");
  const std::string sub = g + (interval ? "/interval" : "/all");
  c.out << "# " << (interval ? "P_interval" : "P_all")
        << "(|c_n|): normalised density of the pre-collisional normal relative speed |c_n| over "
        << (interval ? "collisions of pairs that did not collide during the preceding memory_time" : "all collisions")
        << "\n";
  attr_comment(c, g, {"bin_width", "bins", "c_max", "memory_time", "warmup_time", "calibration_temperature"});
  attr_comment(c, sub, {"collisions", "overflow"});
  result_comment(c, "temperature", "T");
  if (c.r.exists("/results/collisional_temperature"))
    result_comment(c, "collisional_temperature", "T_coll");
  else
    c.out << "# T_coll = " << num(c.r.attr_double(g, "collisional_temperature")) << "\n";
  result_comment(c, "cn_interval_temperature", "T_interval (<c_n^2>/4 over P_interval)");
  c.out << "# units: cn in sigma gammadot, P in 1/(sigma gammadot)\n";
  columns(c, {"cn_lo", "cn_hi", "cn", "P", "P_err"});
  const auto edges = c.r.read_doubles(g + "/edges");
  const auto p = c.r.read_doubles(sub + "/density");
  const auto e = c.r.read_doubles(sub + "/density_error");
  for (std::size_t k = 0; k < p.size() && k + 1 < edges.size(); ++k)
    row(c.out, {edges[k], edges[k + 1], 0.5 * (edges[k] + edges[k + 1]), p[k], e[k]});
}

void export_rdf(Context& c) {
  const std::string g = "/observables/rdf";
  require(c, g, "radial distribution", "rdf");
  header(c, "rdf");
  c.out << "# g(r): direction-averaged radial distribution, Lees-Edwards minimum images\n";
  attr_comment(c, g, {"r_min", "r_fine", "r_max", "fine_bin", "coarse_bin", "snapshots",
                      "snapshot_collisions_per_particle", "underflow"});
  result_comment(c, "rdf_contact_peak", "contact peak g(first bin at r >= 1)");
  c.out << "# units: r in sigma, g dimensionless\n";
  columns(c, {"r_lo", "r_hi", "r", "g", "g_err"});
  const auto edges = c.r.read_doubles(g + "/edges");
  const auto v = c.r.read_doubles(g + "/g");
  const auto e = c.r.read_doubles(g + "/g_error");
  for (std::size_t k = 0; k < v.size() && k + 1 < edges.size(); ++k)
    row(c.out, {edges[k], edges[k + 1], 0.5 * (edges[k] + edges[k + 1]), v[k], e[k]});
}

int axis(char ch, const std::string& item) {
  switch (ch) {
    case 'x': return 0;
    case 'y': return 1;
    case 'z': return 2;
    default: throw InputError(fmt::format("export corr: component '{}': expected g:ab with g, a, b in x, y, z", item));
  }
}

void export_corr(Context& c, const ExportOptions& opt) {
  const std::string g0 = "/observables/corr";
  require(c, g0, "velocity correlations", "corr");
  struct Comp {
    int g, a, b;
  };
  std::vector<Comp> comps;
  if (opt.components.empty()) {
    for (int g = 0; g < 3; ++g)
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) comps.push_back({g, a, b});
  } else {
    for (const auto& item : opt.components) {
      if (item.size() != 4 || item[1] != ':')
        throw InputError(fmt::format("export corr: component '{}': expected g:ab with g, a, b in x, y, z", item));
      comps.push_back({axis(item[0], item), axis(item[2], item), axis(item[3], item)});
    }
  }
  header(c, "corr");
  c.out << "# C^(g)_ab(R) = <sum_ij c~_a,i c~_b,j Delta> / <sum_ij Delta>, c~ = c - gammadot z e_x, tube along e_g: "
           "|R - |r.e_g|| < R_bin/2, |r.e_g'| < tube_radius\n";
  attr_comment(c, g0, {"R_bin", "tube_radius", "R_max", "snapshots", "snapshot_collisions_per_particle"});
  c.out << "# rows without any counted pair are omitted; a component with no pair at that R is nan\n";
  c.out << "# units: R in sigma, C in sigma^2 gammadot^2\n";
  std::vector<std::string> cols{"R"};
  const char* xyz = "xyz";
  for (const auto& k : comps) {
    const std::string n = fmt::format("C_{}_{}{}", xyz[k.g], xyz[k.a], xyz[k.b]);
    cols.push_back(n);
    cols.push_back(n + "_err");
  }
  columns(c, cols);
  std::vector<double> R[3], C[3], E[3], P[3];
  bool need[3] = {false, false, false};
  for (const auto& k : comps) need[k.g] = true;
  std::size_t rows = 0;
  for (int g = 0; g < 3; ++g) {
    if (!need[g]) continue;
    const std::string s = g0 + "/" + std::string(1, xyz[g]);
    R[g] = c.r.read_doubles(s + "/R");
    C[g] = c.r.read_doubles(s + "/C");
    E[g] = c.r.read_doubles(s + "/C_error");
    P[g] = c.r.read_doubles(s + "/pairs");
    rows = std::max(rows, R[g].size());
  }
  for (std::size_t k = 0; k < rows; ++k) {
    std::vector<double> v;
    double Rk = kNan;
    bool any = false;
    for (const auto& q : comps) {
      const bool have = k < R[q.g].size() && P[q.g][k] > 0.0;
      if (k < R[q.g].size()) Rk = R[q.g][k];
      any = any || have;
      const std::size_t at = 9 * k + 3 * static_cast<std::size_t>(q.a) + static_cast<std::size_t>(q.b);
      v.push_back(have ? C[q.g][at] : kNan);
      v.push_back(have ? E[q.g][at] : kNan);
    }
    if (!any) continue;
    v.insert(v.begin(), Rk);
    row(c.out, v);
  }
}

void export_profile(Context& c) {
  const std::string g = "/observables/profile";
  require(c, g, "flow profiles", "profile");
  header(c, "profile");
  c.out << "# profiles along z in slabs: packing fraction, mean c_x, mean c_x - gammadot z, temperature relative to "
           "the slab's mean flow\n";
  attr_comment(c, g, {"slabs", "snapshots", "max_deviation", "max_mode_density", "max_mode_velocity"});
  for (const auto& n : {"uniform", "uniformity_nu", "uniformity_ux", "uniformity_mode_density",
                        "uniformity_mode_velocity"})
    if (c.r.exists(std::string("/results/") + n))
      c.out << "# " << n << " = " << num(c.r.read_scalar(std::string("/results/") + n)) << "\n";
  c.out << "# units: z in sigma, u in sigma gammadot, T in m sigma^2 gammadot^2\n";
  const std::vector<std::string> names{"z", "nu", "nu_error", "ux", "ux_error", "ux_minus_shear",
                                       "ux_minus_shear_error", "T", "T_error"};
  columns(c, {"z", "nu", "nu_err", "ux", "ux_err", "ux_minus_shear", "ux_minus_shear_err", "T", "T_err"});
  std::vector<std::vector<double>> d;
  d.reserve(names.size());
  for (const auto& n : names) d.push_back(c.r.read_doubles(fmt::format("{}/{}", g, n)));
  for (std::size_t k = 0; k < d[0].size(); ++k) {
    std::vector<double> v;
    v.reserve(d.size());
    for (const auto& col : d) v.push_back(k < col.size() ? col[k] : kNan);
    row(c.out, v);
  }
}

void export_temperature(Context& c) {
  const std::string g = "/observables/temperature";
  if (!c.r.exists(g)) throw InputError(fmt::format("{}: run file has no temperature time series ({})", c.file, g));
  header(c, "temperature");
  c.out << "# sampled granular temperature of the production; strain = shear_rate * time (time since the shear was "
           "imposed)\n";
  c.out << "# units: time in 1/gammadot, T in m sigma^2 gammadot^2\n";
  columns(c, {"time", "strain", "T"});
  const auto t = c.r.read_doubles(g + "/time");
  const auto v = c.r.read_doubles(g + "/value");
  for (std::size_t k = 0; k < t.size() && k < v.size(); ++k) row(c.out, {t[k], c.shear_rate * t[k], v[k]});
}

void export_blocks(Context& c, const std::string& prefix, const std::string& what) {
  const std::string bt = prefix + "/block_temperature";
  if (!c.r.exists(bt)) throw InputError(fmt::format("{}: run file has no block time series ({})", c.file, bt));
  header(c, what);
  c.out << "# per-block estimates of the " << (what == "blocks" ? "production" : "relaxation (transient)")
        << "; time = end of the block, strain = shear_rate * time\n";
  c.out << "# units: time in 1/gammadot, T in m sigma^2 gammadot^2, pressure in m sigma^-1 gammadot^2, "
           "dissipation_rate in m sigma^-1 gammadot^3, collision_frequency in gammadot\n";
  columns(c, {"time", "strain", "T", "pressure_xx", "pressure_yy", "pressure_zz", "pressure_xy", "pressure_xz",
              "pressure_yz", "dissipation_rate", "collision_frequency"});
  const auto t = c.r.read_doubles(bt + "/time");
  const auto T = c.r.read_doubles(bt + "/value");
  const auto P = c.r.read_doubles(prefix + "/block_pressure/value");
  const auto G = c.r.read_doubles(prefix + "/block_dissipation_rate/value");
  const auto W = c.r.read_doubles(prefix + "/block_collision_frequency/value");
  for (std::size_t k = 0; k < t.size(); ++k) {
    std::vector<double> v{t[k], c.shear_rate * t[k], k < T.size() ? T[k] : kNan};
    for (std::size_t q = 0; q < 6; ++q) v.push_back(6 * k + q < P.size() ? P[6 * k + q] : kNan);
    v.push_back(k < G.size() ? G[k] : kNan);
    v.push_back(k < W.size() ? W[k] : kNan);
    row(c.out, v);
  }
}

}  // namespace

void export_table(const std::string& file, const std::string& what, const ExportOptions& opt, std::ostream& out) {
  bool known = false;
  std::string names;
  for (const auto& [n, d] : export_catalogue()) {
    known = known || n == what;
    names += (names.empty() ? "" : ", ") + n;
  }
  if (!known) throw InputError(fmt::format("export: unknown table '{}' (known: {})", what, names));
  if (what != "corr" && !opt.components.empty())
    throw InputError(fmt::format("export {}: --components applies to corr only", what));
  const io::H5Reader r(file);
  Context c{file, r, out};
  if (r.exists("/parameters") && r.has_attr("/parameters", "shear_rate"))
    c.shear_rate = r.attr_double("/parameters", "shear_rate");
  if (what == "cn_all") return export_cn(c, false);
  if (what == "cn_interval") return export_cn(c, true);
  if (what == "rdf") return export_rdf(c);
  if (what == "corr") return export_corr(c, opt);
  if (what == "profile") return export_profile(c);
  if (what == "temperature") return export_temperature(c);
  if (what == "blocks") return export_blocks(c, "/observables", what);
  return export_blocks(c, "/observables/relaxation", what);
}

}  // namespace edmd
