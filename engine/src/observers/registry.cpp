#include "edmd/observers/registry.hpp"

#include <fmt/format.h>

#include <cmath>

#include "edmd/error.hpp"
#include "edmd/observers/cn.hpp"
#include "edmd/observers/corr.hpp"
#include "edmd/observers/profile.hpp"
#include "edmd/observers/rdf.hpp"
#include "edmd/observers/tcoll.hpp"

namespace edmd {

std::vector<NamedEstimate> MeasurementObserver::accuracy_estimates(const ScalarsObserver& /*scalars*/) const {
  return {};
}

const std::vector<ObserverInfo>& observer_catalogue() {
  static const std::vector<ObserverInfo> c{
      {"tcoll",
       "collisional temperature T_coll = <c_n^2>/4, g0_measured(nu; T, omega0) and g0_measured_coll(nu; T_coll, "
       "omega0) (Figs. 2b, 3, 4); a few flops per collision, +0-2% production time (measured, edmd_bench --observers)"},
      {"cn",
       "histograms P_all(|c_n|) and P_interval(|c_n|) (pair did not collide during the preceding 1/gammadot) "
       "(Figs. 5, 6); a look-up in two prefetched cache lines of recent partners per collision, +3.5-4.5% production time (AVX2 builds)"},
      {"rdf",
       "radial distribution g(r), bins 0.001 up to r = 1.1 then 0.01 up to 4, and its contact peak (Fig. 2a); a "
       "snapshot every 20 collisions per particle (11-30 ms each at N ~ 9000), +21-32% (nu 0.40) to +55-65% (nu 0.58) "
       "production time"},
      {"corr",
       "spatial velocity correlations C^(g)_ab(R), all 27 components, R <= 10 in steps of 0.1 (Fig. 7); a "
       "snapshot every 2 collisions per particle (1.2-2.6 ms each at N ~ 9000), +17-33% (nu 0.40) to +39-64% (nu 0.58)"},
      {"profile",
       "profiles of nu, u_x and T along z (20 slabs) and the uniformity verdict (uniform, uniformity_*); a "
       "snapshot every collision per particle (0.1-0.2 ms each at N ~ 9000), +3-14% production time"},
  };
  return c;
}

const std::vector<ObserverParameter>& observer_parameters() {
  static const std::vector<ObserverParameter> p{
      {"cn.bins", "number of |c_n| bins (default 600)"},
      {"cn.bin_width", "bin width in units of sqrt(T_cal) (default 0.02)"},
      {"cn.temperature",
       "T_cal, the temperature that scales the bins (default: the run's reference temperature, fixed by its "
       "parameters: the kinetic theory's steady T of a sheared inelastic run, else the initial temperature; 0, or an "
       "unsheared or elastic run from a file: <c_n^2>/4 of the first 4096 production collisions)"},
      {"cn.memory", "pair memory of P_interval in units of 1/gammadot (default 1)"},
      {"rdf.r_max", "largest r in sigma (default 4)"},
      {"rdf.fine_bin", "bin width near contact in sigma (default 0.001)"},
      {"rdf.fine_r_max", "end of the fine bins in sigma (default 1.1)"},
      {"rdf.coarse_bin", "bin width beyond in sigma (default 0.01)"},
      {"rdf.every", "snapshot interval in collisions per particle (default 20; 0 = every sample)"},
      {"corr.r_max", "largest R in sigma (default 10, at most L/2 - 0.05)"},
      {"corr.every", "snapshot interval in collisions per particle (default 2; 0 = every sample)"},
      {"profile.slabs", "number of slabs along z (default 20)"},
      {"profile.every", "snapshot interval in collisions per particle (default 1)"},
      {"profile.max_deviation", "verdict: largest slab deviation in standard errors (default 5)"},
      {"profile.min_relative_nu", "verdict: smallest relative deviation of nu that counts (default 0.02)"},
      {"profile.min_relative_ux", "verdict: smallest deviation of u_x - gammadot z that counts, in gammadot Lz (default 0.01)"},
  };
  return p;
}

namespace {
// Applies the options that belong to `name` and checks that none is unknown or out of range.
template <class F>
void apply_options(const std::string& name, const ObserverContext& ctx, F&& set) {
  for (const auto& [key, value] : ctx.options) {
    const auto dot = key.find('.');
    if (dot == std::string::npos || key.substr(0, dot) != name) continue;
    const std::string par = key.substr(dot + 1);
    if (!std::isfinite(value) || value < 0.0)
      throw InputError(fmt::format("--observer-param {}={}: must be a finite value >= 0", key, value));
    if (!set(par, value)) throw InputError(fmt::format("--observer-param: unknown parameter '{}'", key));
  }
}
std::size_t count_of(const std::string& key, double v) {
  if (v < 1.0 || v != std::floor(v)) throw InputError(fmt::format("--observer-param {}={}: must be a positive integer", key, v));
  return static_cast<std::size_t>(v);
}
}  // namespace

std::unique_ptr<MeasurementObserver> make_observer(const std::string& name, const ObserverContext& ctx) {
  for (const auto& [key, value] : ctx.options) {
    bool known = false;
    for (const auto& q : observer_parameters()) known = known || q.key == key;
    if (!known) throw InputError(fmt::format("--observer-param: unknown parameter '{}'", key));
  }
  if (name == "tcoll") return std::make_unique<TcollObserver>(ctx);
  if (name == "cn") {
    CnParams p;
    p.calibration_temperature = ctx.reference_temperature;
    apply_options(name, ctx, [&](const std::string& k, double v) {
      if (k == "bins") p.bins = count_of("cn.bins", v);
      else if (k == "bin_width") p.width_over_sqrt_t = v;
      else if (k == "temperature") p.calibration_temperature = v;
      else if (k == "memory") p.memory_time = v;
      else return false;
      return true;
    });
    return std::make_unique<CnObserver>(ctx, p);
  }
  if (name == "rdf") {
    RdfParams p;
    apply_options(name, ctx, [&](const std::string& k, double v) {
      if (k == "r_max") p.r_max = v;
      else if (k == "fine_bin") p.fine_bin = v;
      else if (k == "fine_r_max") p.r_fine = v;
      else if (k == "coarse_bin") p.coarse_bin = v;
      else if (k == "every") p.snapshot_collisions_per_particle = v;
      else return false;
      return true;
    });
    return std::make_unique<RdfObserver>(ctx, p);
  }
  if (name == "corr") {
    CorrParams p;
    apply_options(name, ctx, [&](const std::string& k, double v) {
      if (k == "r_max") p.r_max = v;
      else if (k == "every") p.snapshot_collisions_per_particle = v;
      else return false;
      return true;
    });
    return std::make_unique<CorrObserver>(ctx, p);
  }
  if (name == "profile") {
    ProfileParams p;
    apply_options(name, ctx, [&](const std::string& k, double v) {
      if (k == "slabs") p.slabs = count_of("profile.slabs", v);
      else if (k == "every") p.snapshot_collisions_per_particle = v;
      else if (k == "max_deviation") p.max_deviation = v;
      else if (k == "min_relative_nu") p.min_relative_nu = v;
      else if (k == "min_relative_ux") p.min_relative_ux = v;
      else return false;
      return true;
    });
    return std::make_unique<ProfileObserver>(ctx, p);
  }
  std::string known;
  for (const auto& o : observer_catalogue()) known += (known.empty() ? "" : ", ") + o.name;
  throw InputError(fmt::format("--observe: unknown observer '{}' (known: {})", name, known));
}

}  // namespace edmd
