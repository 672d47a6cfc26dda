// Store error over photon seeds; see store_error_seeds.h.
#include "experiments/lib/store_error_seeds.h"

#include <algorithm>
#include <cmath>

namespace octgi {

double student_t975(std::size_t df) {
  static const double table[30] = {12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228,
                                   2.201,  2.179, 2.160, 2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086,
                                   2.080,  2.074, 2.069, 2.064, 2.060, 2.056, 2.052, 2.048, 2.045, 2.042};
  if (df == 0) return kInf;
  if (df <= 30) return table[df - 1];
  // Cornish-Fisher expansion around the normal quantile: below 1e-4 off from df = 31 on.
  const double z = 1.959963985, n = static_cast<double>(df), z3 = z * z * z, z5 = z3 * z * z;
  return z + (z3 + z) / (4 * n) + (5 * z5 + 16 * z3 + 3 * z) / (96 * n * n);
}

ErrorTerm mean_interval(const std::vector<double>& v) {
  ErrorTerm t;
  if (v.empty()) return t;
  const double n = static_cast<double>(v.size());
  for (double x : v) t.mean += x;
  t.mean /= n;
  if (v.size() < 2) return t;
  double ss = 0;
  for (double x : v) ss += (x - t.mean) * (x - t.mean);
  t.ci95 = student_t975(v.size() - 1) * std::sqrt(ss / (n - 1) / n);
  return t;
}

SeedDecomposition::SeedDecomposition(const std::vector<ReferencePoint>& pts, float probe_reach)
    : pts_(&pts), probe_reach_(probe_reach), sum_(pts.size()), sum2_(pts.size()), radius_sum_(pts.size()) {
  std::size_t reachable = 0;
  for (const auto& p : pts) {
    const double r = luminance(p.irradiance);
    if (r > 0) mean_ref_ += r, ++reachable;
  }
  if (reachable) mean_ref_ /= static_cast<double>(reachable);
}

void SeedDecomposition::add(const StoreEstimates& e) {
  for (std::size_t i = 0; i < pts_->size(); ++i) {
    sum_[i] += e.luminance[i];
    sum2_[i] += e.luminance[i] * e.luminance[i];
    radius_sum_[i] += e.radius[i];
  }
  ++seeds_;
}

SeedErrorSplit SeedDecomposition::split(int bin) const {
  SeedErrorSplit out;
  out.seeds = seeds_;
  if (seeds_ == 0) return out;
  const double s = static_cast<double>(seeds_), eps = relmse_eps(mean_ref_);
  std::vector<double> relmse, bias2, variance, reference, diff, refs;
  for (std::size_t i = 0; i < pts_->size(); ++i) {
    const ReferencePoint& p = (*pts_)[i];
    const double r = luminance(p.irradiance);
    if (!(r > 0)) continue;
    if (bin >= 0 && distance_bin(p.edge_distance, static_cast<float>(radius_sum_[i] / s), probe_reach_) != bin) continue;
    const double w = 1.0 / (r * r + eps), mean = sum_[i] / s;
    const double sample_var = seeds_ > 1 ? std::max(0.0, (sum2_[i] - s * mean * mean) / (s - 1)) : 0.0;
    const double total = std::max(0.0, sum2_[i] / s - 2 * r * mean + r * r) * w;
    relmse.push_back(total);
    variance.push_back(sample_var * w);
    reference.push_back(p.variance * w);
    bias2.push_back(total - variance.back() - reference.back());
    diff.push_back(mean - r);
    refs.push_back(r);
  }
  out.points = relmse.size();
  if (relmse.empty()) return out;
  out.relmse = mean_interval(relmse);
  out.bias2 = mean_interval(bias2);
  out.variance = mean_interval(variance);
  out.reference = mean_interval(reference);
  const ErrorTerm d = mean_interval(diff), r = mean_interval(refs);
  if (r.mean > 0) out.bias = ErrorTerm{d.mean / r.mean, d.ci95 / r.mean};
  const std::size_t drop = relmse.size() / 1000;
  std::sort(relmse.begin(), relmse.end());
  double kept = 0;
  for (std::size_t i = 0; i + drop < relmse.size(); ++i) kept += relmse[i];
  out.relmse_trimmed = kept / static_cast<double>(relmse.size() - drop);
  return out;
}

std::size_t SeedDecomposition::unreachable() const {
  std::size_t n = 0;
  for (const auto& p : *pts_) n += !(luminance(p.irradiance) > 0);
  return n;
}

double SeedDecomposition::leak() const {
  double leaked = 0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < pts_->size(); ++i)
    if (!(luminance((*pts_)[i].irradiance) > 0)) leaked += sum_[i], ++n;
  return n && seeds_ && mean_ref_ > 0 ? leaked / static_cast<double>(n * seeds_) / mean_ref_ : 0.0;
}

}  // namespace octgi
