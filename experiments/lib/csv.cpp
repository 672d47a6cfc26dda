// CSV writing; see csv.h.
#include "experiments/lib/csv.h"

#include <algorithm>
#include <cstdio>
#include <stdexcept>

#include "tracer/core/atomic_file.h"

namespace octgi {

std::string csv_escape(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) out += c == '"' ? "\"\"" : std::string(1, c);
  return out + "\"";
}

std::string fmt(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}

void CsvTable::add(const std::map<std::string, std::string>& row) {
  for (const auto& [k, v] : row)
    if (std::find(columns_.begin(), columns_.end(), k) == columns_.end()) throw std::logic_error("csv: unknown column " + k);
  std::vector<std::string> r;
  for (const auto& c : columns_) {
    auto it = row.find(c);
    r.push_back(it == row.end() ? "" : it->second);
  }
  rows_.push_back(std::move(r));
}

std::string CsvTable::text() const {
  std::string out;
  for (std::size_t i = 0; i < columns_.size(); ++i) out += (i ? "," : "") + columns_[i];
  out += "\n";
  for (const auto& r : rows_) {
    for (std::size_t i = 0; i < r.size(); ++i) out += (i ? "," : "") + csv_escape(r[i]);
    out += "\n";
  }
  return out;
}

void CsvTable::write(const std::string& path) const { write_text_atomic(path, text()); }

}  // namespace octgi
