// Batch means with jackknife errors: right for independent blocks, not optimistic for correlated ones.
#include <gtest/gtest.h>

#include <cmath>

#include "edmd/random.hpp"
#include "edmd/statistics.hpp"

namespace edmd {
namespace {

// Coverage over many replicas: |mean - truth| <= error should hold ~68% of the time.
double coverage(double rho, int nblocks) {
  Rng rng(static_cast<std::uint64_t>(1000 * rho) + 7);
  int inside = 0;
  const int reps = 2000;
  for (int r = 0; r < reps; ++r) {
    BlockSums s(2);
    double x = rng.normal();
    for (int b = 0; b < nblocks; ++b) {
      x = rho * x + std::sqrt(1.0 - rho * rho) * rng.normal();  // AR(1), stationary variance 1
      s[0] = 10.0 + x;
      s[1] = 1.0;
      s.close_block();
    }
    const Estimate e = s.estimate([](const double* v) { return v[0] / v[1]; });
    inside += std::abs(e.value - 10.0) <= e.error;
  }
  return static_cast<double>(inside) / reps;
}

TEST(Statistics, IndependentBlocksGiveTheStandardError) {
  const double c = coverage(0.0, 50);
  EXPECT_GT(c, 0.60);
  EXPECT_LT(c, 0.76);
}

TEST(Statistics, CorrelatedBlocksAreNotOptimistic) {
  // Without the AR(1) correction the coverage at rho = 0.7 would be ~0.35.
  EXPECT_GT(coverage(0.7, 50), 0.55);
}

TEST(Statistics, StronglyCorrelatedBlocksAreMergedNotTrusted) {
  // Batches much shorter than the correlation time (rho = 0.95: ~40 batches per correlation
  // time): blocking merges them while they are correlated, and the AR(1) factor uses a
  // bias-corrected rho. Measured: blocking with the plain rho (capped at 0.9) covered 0.41 at 50
  // blocks and 0.55 at 200; with the bias correction 0.58 and 0.66 (nominal 0.68).
  const double c50 = coverage(0.95, 50), c200 = coverage(0.95, 200);
  RecordProperty("coverage_rho095_50", std::to_string(c50));
  RecordProperty("coverage_rho095_200", std::to_string(c200));
  EXPECT_GT(c50, 0.50) << c50;
  EXPECT_GT(c200, 0.58) << c200;
  // Independent blocks are not merged: the batch count stays.
  BlockSums s(1);
  Rng rng(3);
  for (int b = 0; b < 50; ++b) {
    s[0] = rng.normal();
    s.close_block();
  }
  EXPECT_EQ(s.estimate([](const double* v) { return v[0]; }).batches, 50u);
}

TEST(Statistics, RatioEstimatorUsesTotals) {
  BlockSums s(2);
  s[0] = 1.0;
  s[1] = 1.0;
  s.close_block();
  s[0] = 3.0;
  s[1] = 3.0;
  s.close_block();
  s[0] = 2.0;
  s[1] = 1.0;
  s.close_block();
  const Estimate e = s.estimate([](const double* v) { return v[0] / v[1]; });
  EXPECT_DOUBLE_EQ(e.value, 6.0 / 5.0);  // not the mean of the block ratios (4/3)
  EXPECT_EQ(e.batches, 3u);
  EXPECT_GT(e.error, 0.0);
}

}  // namespace
}  // namespace edmd
