// The completeness mark of a results folder; see sweep_status.h.
#include "experiments/lib/sweep_status.h"

#include <ctime>
#include <filesystem>
#include <stdexcept>
#include <unistd.h>

#include "tracer/core/atomic_file.h"

namespace octgi {

SweepStatus::SweepStatus(std::string dir, std::string config, std::size_t planned_runs)
    : dir_(std::move(dir)), config_(std::move(config)), planned_(planned_runs) {
  std::error_code ec;
  std::filesystem::create_directories(dir_, ec);
  if (ec) throw std::runtime_error("output folder " + dir_ + ": cannot create (" + ec.message() + ")");
  remove_stale_temps(dir_);
  const std::time_t now = std::time(nullptr);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
  started_ = buf;
  try {
    write("running");
  } catch (const std::exception&) {
    throw std::runtime_error("output folder " + dir_ + " is not writable (checked before any compute)");
  }
}

void SweepStatus::write(const std::string& status, const std::string& why) const {
  std::string text = "# this folder's runs.csv is not a finished sweep (run_experiment, sweep_status.h)\n";
  text += "status = " + status + "\nconfig = " + config_ + "\nstarted = " + started_ + "\npid = " +
          std::to_string(::getpid()) + "\nruns_written = " + std::to_string(done_) + "\nruns_planned = " +
          std::to_string(planned_) + "\n";
  if (!why.empty()) text += "error = " + why + "\n";
  write_text_atomic(mark_path(dir_), text);
}

void SweepStatus::run_done() {
  ++done_;
  write("running");
}

void SweepStatus::failed(const std::string& why) {
  try {
    write("failed", why);
  } catch (const std::exception&) {
    // The mark from the start is still there; the failure itself is reported by the caller.
  }
}

void SweepStatus::complete() {
  std::error_code ec;
  std::filesystem::remove(mark_path(dir_), ec);
  if (ec) throw std::runtime_error("cannot remove " + mark_path(dir_) + ": " + ec.message());
}

}  // namespace octgi
