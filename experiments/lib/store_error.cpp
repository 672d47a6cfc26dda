// Store error of one set of estimates; see store_error.h.
#include "experiments/lib/store_error.h"

namespace octgi {

StoreError store_error(const std::vector<ReferencePoint>& pts, const StoreEstimates& est, float probe_reach) {
  StoreError e;
  std::vector<double> x_all, r_all, bin_est[kDistanceBins], bin_ref[kDistanceBins];
  double leaked = 0;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const ReferencePoint& p = pts[i];
    const double r = luminance(p.irradiance), x = est.luminance[i];
    if (!(r > 0)) {
      ++e.unreachable;
      leaked += x;
      continue;
    }
    x_all.push_back(x);
    r_all.push_back(r);
    (p.near_edge ? e.bias_edges : e.bias_interior) += x / r - 1.0;
    ++(p.near_edge ? e.edges : e.interior);
    const int bin = distance_bin(p.edge_distance, est.radius[i], probe_reach);
    if (bin < 0) continue;
    bin_est[bin].push_back(x);
    bin_ref[bin].push_back(r);
  }
  e.reachable = relative_error(x_all.data(), r_all.data(), x_all.size());
  double mean_ref = 0;
  for (double r : r_all) mean_ref += r;
  if (!r_all.empty()) mean_ref /= static_cast<double>(r_all.size());
  for (int b = 0; b < kDistanceBins; ++b)
    e.bins[b] = relative_error(bin_est[b].data(), bin_ref[b].data(), bin_est[b].size(), mean_ref);
  if (e.unreachable && mean_ref > 0) e.leak = leaked / static_cast<double>(e.unreachable) / mean_ref;
  if (e.interior) e.bias_interior /= static_cast<double>(e.interior);
  if (e.edges) e.bias_edges /= static_cast<double>(e.edges);
  return e;
}

}  // namespace octgi
