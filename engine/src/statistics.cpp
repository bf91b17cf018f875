#include "edmd/statistics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "edmd/checkpoint.hpp"
#include "edmd/error.hpp"

namespace edmd {

void BlockSums::close_block() {
  blocks_.insert(blocks_.end(), current_.begin(), current_.end());
  std::fill(current_.begin(), current_.end(), 0.0);
}

std::vector<double> BlockSums::totals() const {
  std::vector<double> t(n_, 0.0);
  const std::size_t nb = blocks();
  for (std::size_t b = 0; b < nb; ++b)
    for (std::size_t k = 0; k < n_; ++k) t[k] += blocks_[b * n_ + k];
  return t;
}

Estimate BlockSums::estimate(const std::function<double(const double*)>& f) const {
  Estimate e;
  const std::size_t nb = blocks();
  e.batches = nb;
  const std::vector<double> tot = totals();
  e.value = f(tot.data());
  if (nb < 2) {
    e.error = std::numeric_limits<double>::quiet_NaN();
    return e;
  }
  std::vector<double> loo(n_);
  std::vector<double> jk(nb);
  double mean = 0.0;
  for (std::size_t b = 0; b < nb; ++b) {
    for (std::size_t k = 0; k < n_; ++k) loo[k] = tot[k] - blocks_[b * n_ + k];
    jk[b] = f(loo.data());
    mean += jk[b];
  }
  mean /= static_cast<double>(nb);
  double var = 0.0;
  for (double v : jk) var += (v - mean) * (v - mean);
  e.error = std::sqrt(var * static_cast<double>(nb - 1) / static_cast<double>(nb));

  const std::vector<double> pb = per_block(f);
  double m = 0.0;
  for (double v : pb) m += v;
  m /= static_cast<double>(nb);
  double c0 = 0.0, c1 = 0.0;
  for (std::size_t b = 0; b < nb; ++b) {
    c0 += (pb[b] - m) * (pb[b] - m);
    if (b + 1 < nb) c1 += (pb[b] - m) * (pb[b + 1] - m);
  }
  e.batch_autocorrelation = c0 > 0.0 ? c1 / c0 : 0.0;
  // Batches shorter than the correlation time are themselves correlated and the plain batch-means
  // error is then too small; for an AR(1) series of batch values the variance of the mean grows
  // by (1 + rho) / (1 - rho). rho is estimated from the batches (capped at 0.9: with few batches
  // the estimate is noisy); anticorrelation is not used to shrink the error.
  if (nb >= 4 && e.batch_autocorrelation > 0.0) {
    const double rho = std::min(e.batch_autocorrelation, 0.9);
    e.error *= std::sqrt((1.0 + rho) / (1.0 - rho));
  }
  return e;
}

std::vector<double> BlockSums::per_block(const std::function<double(const double*)>& f) const {
  const std::size_t nb = blocks();
  std::vector<double> out(nb);
  for (std::size_t b = 0; b < nb; ++b) out[b] = f(&blocks_[b * n_]);
  return out;
}

void BlockSums::save(ckpt::Writer& w, const std::string& prefix) const {
  w.put(prefix + "blocks", blocks_);
  w.put(prefix + "current", current_);
}

void BlockSums::load(const ckpt::Reader& r, const std::string& prefix) {
  auto blocks = r.get<double>(prefix + "blocks");
  auto current = r.get<double>(prefix + "current");
  if (current.size() != n_ || blocks.size() % (n_ ? n_ : 1) != 0)
    throw IoError(r.source() + ": checkpoint block sums '" + prefix + "' do not fit (width " + std::to_string(n_) + ")");
  blocks_ = std::move(blocks);
  current_ = std::move(current);
}

}  // namespace edmd
