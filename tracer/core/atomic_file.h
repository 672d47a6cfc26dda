// Files written atomically: to a temp file beside the destination, then renamed into place, so
// an interrupted run never leaves a truncated file that looks valid.
#pragma once
#include <cstddef>
#include <string>

namespace octgi {

// The temp name for path ("path.tmp.PID": one per process, in the destination folder).
std::string temp_path_for(const std::string& path);
// Renames tmp to path; on failure removes tmp and throws std::runtime_error.
void commit_temp(const std::string& tmp, const std::string& path);
// Writes text atomically (temp file + rename); throws std::runtime_error on failure.
void write_text_atomic(const std::string& path, const std::string& text);
// Removes dir's "*.tmp.PID" files whose writing process no longer runs (a killed run's
// leftovers); returns how many.
std::size_t remove_stale_temps(const std::string& dir);
// mkdir -p for the parent folder of path.
void make_parent_dirs(const std::string& path);

}  // namespace octgi
