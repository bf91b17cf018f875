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

namespace {

// Jackknife estimate of f over the blocks (row-major, nb x n) and the lag-1 correlation of the
// per-block values; no correlation correction.
Estimate jackknife(const std::vector<double>& blocks, std::size_t n, std::size_t nb,
                   const std::function<double(const double*)>& f) {
  Estimate e;
  e.batches = nb;
  std::vector<double> tot(n, 0.0);
  for (std::size_t b = 0; b < nb; ++b)
    for (std::size_t k = 0; k < n; ++k) tot[k] += blocks[b * n + k];
  e.value = f(tot.data());
  if (nb < 2) {
    e.error = std::numeric_limits<double>::quiet_NaN();
    return e;
  }
  std::vector<double> loo(n);
  std::vector<double> jk(nb), pb(nb);
  double mean = 0.0, m = 0.0;
  for (std::size_t b = 0; b < nb; ++b) {
    for (std::size_t k = 0; k < n; ++k) loo[k] = tot[k] - blocks[b * n + k];
    jk[b] = f(loo.data());
    pb[b] = f(&blocks[b * n]);
    mean += jk[b];
    m += pb[b];
  }
  mean /= static_cast<double>(nb);
  m /= static_cast<double>(nb);
  double var = 0.0, c0 = 0.0, c1 = 0.0;
  for (std::size_t b = 0; b < nb; ++b) {
    var += (jk[b] - mean) * (jk[b] - mean);
    c0 += (pb[b] - m) * (pb[b] - m);
    if (b + 1 < nb) c1 += (pb[b] - m) * (pb[b + 1] - m);
  }
  e.error = std::sqrt(var * static_cast<double>(nb - 1) / static_cast<double>(nb));
  e.batch_autocorrelation = c0 > 0.0 ? c1 / c0 : 0.0;
  return e;
}

// Blocking (Flyvbjerg & Petersen): while consecutive blocks are clearly correlated, merge them
// in pairs (blocks hold raw sums, so a merged block is exactly the longer block), keeping at
// least kMinBlocks.
constexpr std::size_t kMinBlocks = 10;
constexpr double kMergeAbove = 0.2;  // above the noise of rho from ~50 blocks (~0.14)

}  // namespace

Estimate BlockSums::estimate(const std::function<double(const double*)>& f) const {
  const std::size_t nb0 = blocks();
  Estimate e = jackknife(blocks_, n_, nb0, f);
  std::vector<double> level;
  const std::vector<double>* cur = &blocks_;
  std::size_t nb = nb0;
  while (nb >= 2 * kMinBlocks && e.batch_autocorrelation > kMergeAbove) {
    // Pairs; an odd last block joins the last pair.
    const std::size_t half = nb / 2;
    std::vector<double> merged(half * n_, 0.0);
    for (std::size_t b = 0; b < nb; ++b) {
      const std::size_t to = std::min(b / 2, half - 1);
      for (std::size_t k = 0; k < n_; ++k) merged[to * n_ + k] += (*cur)[b * n_ + k];
    }
    level = std::move(merged);
    cur = &level;
    nb = half;
    e = jackknife(level, n_, nb, f);
  }
  // What correlation remains between the (merged) batches: for an AR(1) series of batch values
  // the variance of the mean grows by (1 + rho) / (1 - rho). rho is estimated from the batches,
  // bias-corrected and capped at 0.95 (with few batches the estimate is noisy); anticorrelation
  // is not used to shrink the error.
  if (nb >= 4 && e.batch_autocorrelation > 0.0) {
    // The lag-1 estimator is biased low by about (1 + 3 rho) / nb (Marriott & Pope 1954).
    const double r = e.batch_autocorrelation;
    const double rho = std::min(r + (1.0 + 3.0 * r) / static_cast<double>(nb), 0.95);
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
