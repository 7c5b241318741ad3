// Sweep manifests (`doe sweep`, YAML): ParseSweepManifest and SweepJobs. The manifest is parsed as if
// it lay in the repository's scenes/sweeps/, so relative scene paths such as ../walking_xyz.yaml
// name real scene files (which the reader parses too). Invariants: one job per scene x option set x
// seed, and job ids (which name the jobs' output folders) are distinct.
#include <set>

#include "core/error.h"
#include "tests/fuzz/fuzz_common.h"
#include "tools/doe/sweep_manifest.h"

namespace {
constexpr const char* kTarget = "sweep_manifest";
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::filesystem::path manifest = std::filesystem::path(DOE_SOURCE_DIR) / "scenes" / "sweeps" / "fuzz.yaml";
  doe::cli::SweepManifest m;
  try {
    m = doe::cli::ParseSweepManifest(doe::fuzz::Text(data, size), manifest);
  } catch (const doe::InputError&) {
    return 0;
  }
  DOE_FUZZ_EXPECT(!m.scenes.empty() && !m.variants.empty() && !m.seeds.empty() && !m.overrides.empty(), "empty list");
  std::vector<doe::cli::SweepJob> jobs;
  try {
    jobs = doe::cli::SweepJobs(m);
  } catch (const doe::InputError& e) {
    doe::fuzz::Finding(kTarget, std::string("SweepJobs refused an accepted manifest: ") + e.what());
  }
  DOE_FUZZ_EXPECT(jobs.size() == m.scenes.size() * m.overrides.size() * m.seeds.size(), "job count");
  std::set<std::string> ids;
  for (const doe::cli::SweepJob& j : jobs) DOE_FUZZ_EXPECT(ids.insert(j.id).second, "job id " + j.id + " twice");
  return 0;
}
