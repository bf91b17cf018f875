#include "edmd/observers/tcoll.hpp"

#include <cmath>

#include "edmd/h5md_writer.hpp"
#include "edmd/theory.hpp"

namespace edmd {

TcollObserver::TcollObserver(const ObserverContext& ctx) : obs::BlockedObserver(ctx, kNumSums) {}

std::vector<NamedEstimate> TcollObserver::results(const ScalarsObserver& scalars) const {
  const BlockSums all = obs::concat(scalars.sums(), sums_);
  constexpr std::size_t o = ScalarsObserver::kNumSums;  // offset of this observer's columns
  const double nu = obs::packing_fraction(ctx_);
  const double e = ctx_.restitution;
  const double density = static_cast<double>(ctx_.n) / ctx_.box.volume();
  auto tcoll = [](const double* s) { return s[kCn2] / (4.0 * s[kCollisions]); };
  std::vector<NamedEstimate> r;
  r.push_back({"collisional_temperature", sums_.estimate(tcoll), "m sigma^2 gammadot^2",
               "T_coll = <c_n^2>_coll / 4 over all production collisions"});
  r.push_back({"g0_measured", all.estimate([&](const double* s) {
                 return theory::g0_measured(nu, e, scalars.temperature(s), scalars.collision_frequency(s));
               }),
               "1", "g0,m(nu; T, omega0) = omega0 sqrt(pi) / (24 (1 - c*/32) sqrt(T) nu)"});
  r.push_back({"g0_measured_coll", all.estimate([&](const double* s) {
                 return theory::g0_measured(nu, e, tcoll(s + o), scalars.collision_frequency(s));
               }),
               "1", "g0,m(nu; T_coll, omega0)"});
  r.push_back({"dissipation_rate_tcoll", all.estimate([&](const double* s) {
                 return (1.0 - e * e) * tcoll(s + o) * density * scalars.collision_frequency(s) / 2.0;
               }),
               "m sigma^-1 gammadot^3",
               "(1 - e^2) T_coll n omega0 / 2: equals dissipation_rate exactly without TC-elastic collisions"});
  r.push_back({"tc_elastic_fraction", sums_.estimate([](const double* s) { return s[kElastic] / s[kCollisions]; }), "1",
               "fraction of production collisions the TC model made elastic"});
  return r;
}

std::vector<NamedEstimate> TcollObserver::accuracy_estimates(const ScalarsObserver& scalars) const {
  auto r = results(scalars);
  r.resize(1);  // collisional_temperature (g0_measured follows from T and omega0)
  return r;
}

void TcollObserver::write(io::H5Writer& w, const ScalarsObserver& scalars) const {
  const std::string g = "/observables/tcoll";
  w.create_group(g);
  w.set_attr(g, "description", std::string("collisional temperature T_coll = <c_n^2>/4 and g0,m; block sums per production block"));
  w.set_attr(g, "block_collisions", static_cast<std::int64_t>(ctx_.block_collisions));
  w.set_attr(g, "restitution", ctx_.restitution);
  w.set_attr(g, "nu", obs::packing_fraction(ctx_));
  w.write(g + "/block_sums", sums_.raw(), {sums_.blocks(), static_cast<std::size_t>(kNumSums)});
  w.set_attr(g + "/block_sums", "columns", std::string("collisions sum_cn2 tc_elastic_collisions sum_cn2_tc_elastic"));
  for (const auto& r : results(scalars)) obs::write_result(w, r);
}

}  // namespace edmd
