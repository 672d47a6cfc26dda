// Where a result came from: the git commit of the source tree at run time ("-dirty" when it
// has uncommitted changes), read by running git, so a binary built before a commit never
// stamps a stale id. Falls back to the configure-time id when git is unavailable.
#pragma once
#include <string>

namespace octgi {
std::string source_commit();
}
