#pragma once
// `tcoll`: the collisional temperature and the measured contact value of the pair correlation.
//
//   T_coll = <c_n^2>_coll / 4                                   over all production collisions
//   g0_measured      = g0,m(nu; T, omega0)      (paper Eq. g0m, theory::g0_measured)
//   g0_measured_coll = g0,m(nu; T_coll, omega0)
// T and omega0 come from the core scalars' blocks, T_coll from this observer's blocks, which close
// at the same collision counts: each estimate is a function of the concatenated block sums with
// its jackknife error. Also written: dissipation_rate_tcoll = (1 - e^2) T_coll n omega0 / 2, which
// equals the measured Gamma exactly (the paper's Eq. GammaEx) unless the TC model made collisions
// elastic; their fraction is recorded as tc_elastic_fraction.
//
// H5MD: /observables/tcoll/block_sums [blocks, 4] (columns attribute), parameters as attributes;
// /results/{collisional_temperature, g0_measured, g0_measured_coll, dissipation_rate_tcoll,
// tc_elastic_fraction}. Cost: a few flops per collision, no samples.
#include <vector>

#include "edmd/observers/common.hpp"

namespace edmd {

class TcollObserver : public obs::BlockedObserver {
 public:
  enum Sum : std::size_t { kCollisions, kCn2, kElastic, kCn2Elastic, kNumSums };
  explicit TcollObserver(const ObserverContext& ctx);
  bool wants_samples() const override { return false; }
  void on_collision(const Collision& c) override {
    const double c2 = c.cn * c.cn;
    sums_[kCollisions] += 1.0;
    sums_[kCn2] += c2;
    if (c.made_elastic) {
      sums_[kElastic] += 1.0;
      sums_[kCn2Elastic] += c2;
    }
    count_collision(c.t);
  }
  // The results, given the core scalars of the same production.
  std::vector<NamedEstimate> results(const ScalarsObserver& scalars) const;
  // T_coll.
  std::vector<NamedEstimate> accuracy_estimates(const ScalarsObserver& scalars) const override;
  void write(io::H5Writer& w, const ScalarsObserver& scalars) const override;
};

}  // namespace edmd
