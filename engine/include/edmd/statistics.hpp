#pragma once
// Batch means with jackknife errors (and blocking of correlated batches).
//
// A run is cut into consecutive blocks; each block records the raw sums an estimator needs
// (collision sums, elapsed time, sample sums ...). Every quantity is then a function of the
// summed totals (a ratio estimator such as virial / time, or S/N), its error the jackknife over
// blocks: this is exact for ratios and correlated numerators and denominators, which a plain
// standard error of per-block values is not. When consecutive blocks are correlated (lag-1
// correlation rho > 0 of the per-block values) the error is enlarged by sqrt((1+rho)/(1-rho)),
// the AR(1) correction, so that short runs do not report optimistic errors.
#include <cstddef>
#include <functional>
#include <string>
#include <vector>

namespace edmd {
namespace ckpt {
class Writer;
class Reader;
}  // namespace ckpt

struct Estimate {
  double value = 0.0;
  double error = 0.0;       // one standard error; NaN if fewer than 2 blocks
  std::size_t batches = 0;  // number of blocks used
  double batch_autocorrelation = 0.0;  // lag-1 correlation of per-block values (near 0 if blocks are independent)
};

class BlockSums {
 public:
  explicit BlockSums(std::size_t nsums = 0) : n_(nsums), current_(nsums, 0.0) {}
  std::size_t width() const noexcept { return n_; }
  double& operator[](std::size_t k) noexcept { return current_[k]; }
  double current(std::size_t k) const noexcept { return current_[k]; }
  void close_block();  // the current sums become a block; start a new one
  std::size_t blocks() const noexcept { return blocks_.size() / (n_ ? n_ : 1); }
  const double* block(std::size_t b) const noexcept { return &blocks_[b * n_]; }
  std::vector<double> totals() const;
  // The estimate of f(totals), with jackknife error over the closed blocks.
  Estimate estimate(const std::function<double(const double*)>& f) const;
  // f evaluated on each block alone (for time series).
  std::vector<double> per_block(const std::function<double(const double*)>& f) const;
  const std::vector<double>& raw() const noexcept { return blocks_; }
  void restore(std::vector<double> raw, std::vector<double> current) { blocks_ = std::move(raw); current_ = std::move(current); }
  const std::vector<double>& raw_current() const noexcept { return current_; }
  // Checkpoints: closed blocks and the open one exactly (load checks the width).
  void save(ckpt::Writer& w, const std::string& prefix) const;
  void load(const ckpt::Reader& r, const std::string& prefix);

 private:
  std::size_t n_;
  std::vector<double> current_;
  std::vector<double> blocks_;  // row-major, blocks() x n_
};

}  // namespace edmd
