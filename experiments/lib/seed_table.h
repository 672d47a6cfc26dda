// store_error.csv (schema: results/README.md): per store configuration (every run column but
// the seed) over its photon seeds, one row per distance bin ("all" first), the store error at the
// reference points split into bias^2, variance and the reference's noise
// (experiments/lib/store_error_seeds.h). Rewritten whole after every run. O(points) per
// configuration.
#pragma once
#include <map>
#include <string>
#include <vector>

#include "experiments/lib/store_error_seeds.h"

namespace octgi {

class SeedErrorTable {
 public:
  // The fixed columns of store_error.csv; a table's columns are these plus its param_<name>s.
  static const std::vector<std::string>& fixed_columns();

  // pts: the reference points (kept by reference); columns: fixed_columns() and the parameters.
  SeedErrorTable(const std::vector<ReferencePoint>& pts, float probe_reach, std::vector<std::string> columns,
                 std::string points_at, int reference_samples);
  // One run: its configuration's key, seed, CSV row (whose matching columns describe the
  // configuration) and estimates at the reference points.
  void add(const std::string& key, std::uint64_t seed, const std::map<std::string, std::string>& row,
           const StoreEstimates& estimates);
  void write(const std::string& path) const;

 private:
  struct Group {
    SeedDecomposition split;
    std::map<std::string, std::string> row;
    std::string seeds;
  };
  const std::vector<ReferencePoint>* pts_;
  float probe_reach_;
  std::vector<std::string> columns_;
  std::string points_at_;
  int reference_samples_;
  std::vector<std::pair<std::string, Group>> groups_;  // in the order of their first run
};

}  // namespace octgi
