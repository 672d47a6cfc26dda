// The completeness mark of a results folder: `runs.incomplete` exists from the moment a sweep
// starts until its last row is written, so a killed or failed sweep's runs.csv (valid CSV, fewer
// rows) never passes for a finished one. Tables, plots and merge_results refuse or mark a folder
// that has it (scripts/octgi_results.py). Starting a sweep also proves the folder writable before
// any compute and removes the temp files of killed writers. Cost: one small atomic write per run.
#pragma once
#include <cstddef>
#include <string>

namespace octgi {

class SweepStatus {
 public:
  // Creates dir if needed, removes dead writers' temp files, writes the mark (throws
  // std::runtime_error naming the folder if it cannot be written).
  SweepStatus(std::string dir, std::string config, std::size_t planned_runs);
  std::size_t planned() const { return planned_; }
  void run_done();                       // one more row written
  void failed(const std::string& why);   // the mark stays, saying why
  void complete();                       // every row written: the mark goes
  static std::string mark_path(const std::string& dir) { return dir + "/runs.incomplete"; }

 private:
  void write(const std::string& status, const std::string& why = "") const;
  std::string dir_, config_, started_;
  std::size_t planned_ = 0, done_ = 0;
};

}  // namespace octgi
