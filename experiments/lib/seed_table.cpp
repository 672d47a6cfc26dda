// store_error.csv; see seed_table.h.
#include "experiments/lib/seed_table.h"

#include <algorithm>

#include "experiments/lib/csv.h"

namespace octgi {

const std::vector<std::string>& SeedErrorTable::fixed_columns() {
  static const std::vector<std::string> columns = {
      "experiment", "scene", "store", "engine", "params", "pipeline", "photons_emitted", "seeds", "seed_list", "threads",
      "commit", "machine", "config", "points_at", "reference_samples", "quick", "bin", "points", "unreachable", "leak",
      "relmse", "relmse_ci95", "relmse_trimmed", "bias2", "bias2_ci95", "variance", "variance_ci95", "reference_noise",
      "reference_noise_ci95", "bias", "bias_ci95"};
  return columns;
}

SeedErrorTable::SeedErrorTable(const std::vector<ReferencePoint>& pts, float probe_reach, std::vector<std::string> columns,
                               std::string points_at, int reference_samples)
    : pts_(&pts), probe_reach_(probe_reach), columns_(std::move(columns)), points_at_(std::move(points_at)),
      reference_samples_(reference_samples) {}

void SeedErrorTable::add(const std::string& key, std::uint64_t seed, const std::map<std::string, std::string>& row,
                         const StoreEstimates& estimates) {
  auto it = std::find_if(groups_.begin(), groups_.end(), [&](const auto& g) { return g.first == key; });
  if (it == groups_.end()) {
    groups_.emplace_back(key, Group{SeedDecomposition(*pts_, probe_reach_), {}, ""});
    it = groups_.end() - 1;
    for (const auto& c : columns_)
      if (row.count(c)) it->second.row[c] = row.at(c);
  }
  Group& g = it->second;
  g.split.add(estimates);
  g.seeds += (g.seeds.empty() ? "" : ";") + std::to_string(seed);
}

void SeedErrorTable::write(const std::string& path) const {
  CsvTable table(columns_);
  for (const auto& [key, group] : groups_) {
    for (int bin = -1; bin < kDistanceBins; ++bin) {
      const SeedErrorSplit e = group.split.split(bin);
      auto out = group.row;
      out["seeds"] = std::to_string(e.seeds);
      out["seed_list"] = group.seeds;
      out["points_at"] = points_at_;
      out["reference_samples"] = std::to_string(reference_samples_);
      out["bin"] = bin < 0 ? "all" : kDistanceBinNames[bin];
      out["points"] = std::to_string(e.points);
      out["unreachable"] = std::to_string(group.split.unreachable());
      out["leak"] = fmt(group.split.leak());
      const std::pair<const char*, ErrorTerm> terms[] = {{"relmse", e.relmse}, {"bias2", e.bias2}, {"variance", e.variance},
                                                         {"reference_noise", e.reference}, {"bias", e.bias}};
      for (const auto& [name, t] : terms) {
        out[name] = e.points ? fmt(t.mean) : "";
        out[std::string(name) + "_ci95"] = e.points > 1 ? fmt(t.ci95) : "";
      }
      out["relmse_trimmed"] = e.points ? fmt(e.relmse_trimmed) : "";
      table.add(out);
    }
  }
  table.write(path);
}

}  // namespace octgi
