// Store error over photon seeds, split into its causes at each point i (luminance; issue 11):
//   relmse_i    = mean_s (x_si - r_i)^2 / (r_i^2 + eps)   the error one seed's store makes
//   variance_i  = s_i^2 / (r_i^2 + eps)                   s_i^2 the sample variance over seeds
//   reference_i = v_i / (r_i^2 + eps)                     v_i the reference's own variance
//   bias2_i     = relmse_i - variance_i - reference_i     = ((xbar_i - r_i)^2 - s_i^2/S - v_i) w_i
// so relmse = bias2 + variance + reference exactly, and bias2 is an unbiased estimate of the
// squared bias against the true irradiance (xbar_i's own noise s_i^2/S and the reference's v_i
// removed; a point's bias2_i may then be negative, the mean over points is what is reported).
// eps = relmse_eps(mean reference) over all reachable points (metrics.h), the same for every
// bin. Each term is a mean over points with its 95% t interval over points (the points are a
// random sample of where the store is queried, so that interval covers both the points drawn and
// the photon seeds). Bins: distance to other geometry in the store's kernel radii, the radius
// at a point its mean over seeds (store_error.h, distance_bin). Unreachable points (reference
// 0) are counted, and their mean estimate over the reachable points' mean reference is the leak.
// Cost: O(points) memory per store configuration, O(points log points) per split (the trim).
#pragma once
#include <vector>

#include "experiments/lib/store_error.h"

namespace octgi {

struct ErrorTerm {
  double mean = 0, ci95 = 0;  // mean over points and the half-width of its 95% t interval
};

struct SeedErrorSplit {
  std::size_t seeds = 0, points = 0;
  ErrorTerm relmse, bias2, variance, reference, bias;  // bias: mean(xbar - r) / mean(r), signed
  double relmse_trimmed = 0;                          // the largest 0.1% of relmse_i dropped
};

// The 97.5% quantile of Student's t with df degrees of freedom (df >= 1).
double student_t975(std::size_t df);

// Mean of v and the half-width of its 95% t interval (0 for fewer than two values).
ErrorTerm mean_interval(const std::vector<double>& v);

class SeedDecomposition {
 public:
  // pts: the reference points; probe_reach: how far their edge probes looked (scene units).
  SeedDecomposition(const std::vector<ReferencePoint>& pts, float probe_reach);
  void add(const StoreEstimates& one_seed);  // one photon seed's estimates at every point
  std::size_t seeds() const { return seeds_; }
  // bin -1: all reachable points; 0 .. kDistanceBins-1: that distance bin.
  SeedErrorSplit split(int bin) const;
  std::size_t unreachable() const;
  double leak() const;

 private:
  const std::vector<ReferencePoint>* pts_;
  float probe_reach_;
  std::size_t seeds_ = 0;
  std::vector<double> sum_, sum2_, radius_sum_;
  double mean_ref_ = 0;
};

}  // namespace octgi
