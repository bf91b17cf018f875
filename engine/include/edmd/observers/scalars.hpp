#pragma once
// The validation scalars of every run: temperature, the full stress tensor (kinetic + collisional),
// the energy dissipation rate and the collision frequency, each a batch-means estimate, with their
// block time series.
//
//   T        = (1/3N) sum_i |c~_i|^2                              (sampled at fixed time steps)
//   Sigma_ab = (1/V) [ <sum_i c~_ia c~_ib> + (1/t) sum_coll r_ij,a dp_i,b ]
//   Gamma    = (1/(V t)) sum_coll dE,   omega0 = 2 N_coll / (N t)
// With u = gammadot z x^, Sigma_xz < 0; the paper's S = -Sigma_xz so that S gammadot = Gamma.
#include <cstdint>
#include <string>
#include <vector>

#include "edmd/lees_edwards.hpp"
#include "edmd/observer.hpp"
#include "edmd/statistics.hpp"

namespace edmd {
namespace io {
class H5Writer;
}
namespace ckpt {
class Writer;
class Reader;
}

struct NamedEstimate {
  std::string name;
  Estimate estimate;
  std::string unit;
  std::string description;
};

class ScalarsObserver : public Observer {
 public:
  enum Sum : std::size_t {
    kTime, kCollisions, kDissipation,
    kVirXX, kVirYY, kVirZZ, kVirXY, kVirXZ, kVirYZ,
    kSamples, kKinXX, kKinYY, kKinZZ, kKinXY, kKinXZ, kKinYZ, kKinSq,
    kNumSums
  };
  // Blocks close after `block_collisions` collisions, or at every `block_samples`-th sample if
  // that is non-zero (used for the transient, where the collision rate changes by orders of magnitude).
  ScalarsObserver(const Box& box, std::size_t n, double t_start, std::uint64_t block_collisions,
                  std::uint64_t block_samples = 0);

  void on_collision(const Collision& c) override;
  void on_sample(const Simulation& sim) override;
  // Close the last, partial block at t_end (if it holds anything).
  void finish(double t_end);

  std::vector<NamedEstimate> results() const;
  // Time series under <prefix>/...; results under /results when with_results.
  void write(io::H5Writer& w, const std::string& prefix, bool with_results) const;
  const BlockSums& sums() const noexcept { return sums_; }
  // Checkpoints: the accumulators as exact bytes under keys starting with `prefix`.
  void save_state(ckpt::Writer& w, const std::string& prefix) const;
  void load_state(const ckpt::Reader& r, const std::string& prefix);
  const std::vector<double>& block_end_times() const noexcept { return block_end_; }

  // Estimators as functions of block sums (shared by results, time series and tests).
  double temperature(const double* s) const;
  double stress(const double* s, int a, int b) const;  // Sigma_ab
  double dissipation_rate(const double* s) const;
  double collision_frequency(const double* s) const;

 private:
  void close_block(double t);
  Box box_;
  double n_;
  double volume_;
  double block_start_;
  std::uint64_t block_collisions_;
  std::uint64_t block_samples_;
  std::uint64_t in_block_collisions_ = 0;
  std::uint64_t in_block_samples_ = 0;
  BlockSums sums_;
  std::vector<double> block_end_;
  std::vector<double> sample_time_, sample_temperature_, sample_kinetic_;
};

}  // namespace edmd
