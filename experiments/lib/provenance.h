// Where a result came from: the git commit of the source tree at run time ("-dirty" when it
// has uncommitted changes), read by running git, so a binary built before a commit never
// stamps a stale id. Falls back to the configure-time id when git is unavailable.
#pragma once
#include <cstdint>
#include <string>

namespace octgi {
std::string source_commit();
// The benchmarks' trailing CSV columns `commit,scene,seed`: the source commit, the scene file's
// name and the run's seed. Runs git, so call it once per run, not per row.
std::string provenance_columns(const std::string& scene_path, std::uint64_t seed);
// runs.csv's `machine`: host name, cores and the build's vector ISA ("host/2cpu/avx512"). The
// same commit's speed differs between an AVX-512 and an AVX2 machine of the same kind (the
// packet tracer's and the splat's vector paths); Embree, which traces the references, picks its
// own kernels by the CPU at run time (results/README.md).
std::string machine_name();
}
