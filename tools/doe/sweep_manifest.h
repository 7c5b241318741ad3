// Sweep manifests (`doe sweep MANIFEST`): scenes x seeds x option sets, each job one `doe run` of
// all the manifest's variants. YAML, read strictly (file:line:col, unknown keys with did-you-mean):
//
//   scenes: [../scenes/walking_xyz.yaml, ../scenes/sitting_xyz.yaml]   # relative to the manifest
//   variants: [none, semantic, geometric, doe, oracle]                 # default: all five
//   seeds: [1, 2, 3]                                                   # default: [1]
//   frames: 300            # optional: frames per scene (default: the scene's duration)
//   size: 320x240          # optional: image size (intrinsics scaled)
//   workers: 2             # optional: parallel jobs (default: the machine's cores; --workers overrides)
//   keep_datasets: false   # optional: keep each job's rendered dataset (default: not kept, since
//                          #   `doe render SCENE --seed N` writes it byte for byte; about 450 MB per 900 frames)
//   overrides:             # optional named option sets; default one set named "default"
//     - {name: default}
//     - {name: perfect-boxes, detector_profile: perfect}
//     - {name: theta-0.8, theta: 0.8}
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace doe::cli {

struct SweepOverride {
  std::string name = "default";
  std::string detector_profile;   // empty = the scene's
  std::optional<double> theta;    // unset = mean D
  std::string sensor;             // empty = the scene's (sensor profiles, where the build has them)
};

struct SweepManifest {
  std::filesystem::path file;
  std::vector<std::filesystem::path> scenes;  // absolute
  std::vector<std::string> variants;
  std::vector<uint64_t> seeds;
  std::optional<int> frames;
  std::string size;
  int workers = 0;                            // 0 = cores
  bool keep_datasets = false;                 // jobs keep OUT/dataset (doe run without --no-dataset)
  std::vector<SweepOverride> overrides;
};

// One job: a scene, a seed, an option set.
struct SweepJob {
  std::string id;                        // "<scene stem>__<override>__s<seed>"
  std::filesystem::path scene;
  std::string scene_name;
  uint64_t seed = 1;
  SweepOverride override_set;
  std::vector<std::string> run_arguments;  // for `doe run`, after INPUT (without -o)
};

// Throws InputError naming file:line:col for a malformed manifest, an unknown variant, a missing
// scene file (each scene is parsed, so its errors come out before any job starts).
SweepManifest ReadSweepManifest(const std::filesystem::path& path);
// Parses manifest text as if read from `path` (named in messages; relative scene paths resolve
// against its folder, and the scene files themselves are read).
SweepManifest ParseSweepManifest(const std::string& text, const std::filesystem::path& path);
std::vector<SweepJob> SweepJobs(const SweepManifest& manifest);

}  // namespace doe::cli
