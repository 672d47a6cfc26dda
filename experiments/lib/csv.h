// CSV rows with a fixed, documented schema (results/README.md), written atomically: the whole
// file is rewritten through a temp file after every row, so an interrupted run leaves a valid
// CSV holding every finished row.
#pragma once
#include <map>
#include <string>
#include <vector>

namespace octgi {

class CsvTable {
 public:
  explicit CsvTable(std::vector<std::string> columns) : columns_(std::move(columns)) {}
  // Unknown column names are a programming error (std::logic_error).
  void add(const std::map<std::string, std::string>& row);
  std::string text() const;
  void write(const std::string& path) const;
  const std::vector<std::string>& columns() const { return columns_; }
  std::size_t rows() const { return rows_.size(); }

 private:
  std::vector<std::string> columns_;
  std::vector<std::vector<std::string>> rows_;
};

std::string csv_escape(const std::string& s);
std::string fmt(double v, int digits = 6);

}  // namespace octgi
