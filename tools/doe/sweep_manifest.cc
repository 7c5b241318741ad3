#include "tools/doe/sweep_manifest.h"

#include <cstdio>
#include <set>

#include "core/error.h"
#include "core/text.h"
#include "filter/dynamic_filter.h"
#include "sim/scene/scene.h"
#include "sim/scene/yaml_reader.h"
#include "tools/doe/flags.h"

namespace doe::cli {

namespace {

std::vector<std::string> StringList(const YAML::Node& node, const std::string& file, const std::string& key) {
  if (!node.IsSequence() || node.size() == 0)
    throw InputError(sim::WhereIs(file, node) + ": " + key + ": expected a non-empty list");
  std::vector<std::string> out;
  for (const auto& item : node) {
    if (!item.IsScalar()) throw InputError(sim::WhereIs(file, item) + ": " + key + ": expected a string");
    out.push_back(item.Scalar());
  }
  return out;
}

}  // namespace

SweepManifest ReadSweepManifest(const std::filesystem::path& path) {
  return ParseSweepManifest(ReadTextFile(path), path);
}

SweepManifest ParseSweepManifest(const std::string& text, const std::filesystem::path& path) {
  SweepManifest m;
  m.file = path;
  const std::string file = path.string();
  const YAML::Node root = sim::LoadYaml(text, file);
  if (!root.IsMap()) throw InputError(file + ": a sweep manifest is a mapping (scenes:, variants:, seeds:, ...)");
  sim::YamlMap map(root, file, "");
  const YAML::Node scenes = map.Node("scenes");
  if (!scenes) throw InputError(file + ": no 'scenes:' list");
  // Before iterating: a mapping's items are key/value pairs, and asking one whether it is a scalar
  // throws YAML::InvalidNode (found by tests/fuzz).
  if (!scenes.IsSequence() || scenes.size() == 0)
    throw InputError(sim::WhereIs(file, scenes) + ": scenes: expected a non-empty list");
  const auto base = path.parent_path();
  std::set<std::string> stems;  // job ids and their output folders are named by the scene's stem
  for (const auto& item : scenes) {
    if (!item.IsScalar()) throw InputError(sim::WhereIs(file, item) + ": scenes: expected a scene file path");
    std::filesystem::path scene = item.Scalar();
    if (scene.is_relative()) scene = base / scene;
    std::error_code ec;
    if (!std::filesystem::is_regular_file(scene, ec))
      throw InputError(sim::WhereIs(file, item) + ": unknown scene: no file " + scene.string());
    if (!stems.insert(scene.stem().string()).second)
      throw InputError(sim::WhereIs(file, item) + ": scenes: a scene named '" + scene.stem().string() +
                       "' is listed twice (job ids and output folders are named by the file name)");
    sim::ParseSceneFile(scene);  // its own errors, file:line, now rather than in a job
    m.scenes.push_back(std::filesystem::absolute(scene).lexically_normal());
  }
  if (const YAML::Node v = map.Node("variants")) {
    for (const std::string& name : StringList(v, file, "variants")) {
      try {
        filter::VariantFromName(name);
      } catch (const InputError& e) {
        throw InputError(sim::WhereIs(file, v) + ": " + e.what());
      }
      m.variants.push_back(name);
    }
  } else {
    m.variants = {"none", "semantic", "geometric", "doe", "oracle"};
  }
  if (const YAML::Node s = map.Node("seeds")) {
    if (!s.IsSequence() || s.size() == 0) throw InputError(sim::WhereIs(file, s) + ": seeds: expected a non-empty list");
    std::set<uint64_t> seen;
    for (const auto& item : s) {
      uint64_t seed = 0;
      try {
        seed = item.as<uint64_t>();
      } catch (const YAML::Exception&) {
        throw InputError(sim::WhereIs(file, item) + ": seeds: expected a non-negative integer");
      }
      if (!seen.insert(seed).second) throw InputError(sim::WhereIs(file, item) + ": seeds: " + std::to_string(seed) + " given twice");
      m.seeds.push_back(seed);
    }
  } else {
    m.seeds = {1};
  }
  if (map.Has("frames")) m.frames = static_cast<int>(map.Int("frames", 0, 1, 1000000));
  m.size = map.String("size", "");
  if (!m.size.empty()) ParseImageSize(m.size, file + ": size");
  m.workers = static_cast<int>(map.Int("workers", 0, 0, 256));
  m.keep_datasets = map.Bool("keep_datasets", false);
  if (const YAML::Node o = map.Node("overrides")) {
    if (!o.IsSequence() || o.size() == 0) throw InputError(sim::WhereIs(file, o) + ": overrides: expected a non-empty list");
    std::set<std::string> names;
    for (size_t i = 0; i < o.size(); ++i) {
      sim::YamlMap item(o[i], file, "overrides[" + std::to_string(i) + "]");
      SweepOverride set;
      set.name = item.RequireString("name");
      for (char c : set.name)
        if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-' && c != '_' && c != '.')
          throw InputError(item.Where() + ": overrides: name '" + set.name + "' may hold letters, digits, - _ . only");
      if (!names.insert(set.name).second) throw InputError(item.Where() + ": overrides: name '" + set.name + "' given twice");
      std::vector<std::string> profiles = {""};  // "": the scene's own
      profiles.insert(profiles.end(), sim::kDetectorProfiles.begin(), sim::kDetectorProfiles.end());
      set.detector_profile = item.Choice("detector_profile", "", profiles);
      if (item.Has("theta")) set.theta = item.Double("theta", 1.0, 1e-6, 1e6);
      set.sensor = item.String("sensor", "");
      item.Finish();
      m.overrides.push_back(set);
    }
  } else {
    m.overrides = {SweepOverride{}};
  }
  map.Finish();
  return m;
}

std::vector<SweepJob> SweepJobs(const SweepManifest& m) {
  std::vector<SweepJob> jobs;
  std::string variants;
  for (const std::string& v : m.variants) variants += (variants.empty() ? "" : ",") + v;
  for (const auto& scene : m.scenes)
    for (const SweepOverride& o : m.overrides)
      for (uint64_t seed : m.seeds) {
        SweepJob j;
        j.scene = scene;
        j.scene_name = scene.stem().string();
        j.seed = seed;
        j.override_set = o;
        j.id = j.scene_name + "__" + o.name + "__s" + std::to_string(seed);
        j.run_arguments = {"--variants", variants, "--seed", std::to_string(seed)};
        if (m.frames) j.run_arguments.insert(j.run_arguments.end(), {"--frames", std::to_string(*m.frames)});
        if (!m.size.empty()) j.run_arguments.insert(j.run_arguments.end(), {"--size", m.size});
        if (!o.detector_profile.empty()) j.run_arguments.insert(j.run_arguments.end(), {"--detector-profile", o.detector_profile});
        if (o.theta) {
          char buf[64];
          std::snprintf(buf, sizeof(buf), "%.17g", *o.theta);
          j.run_arguments.insert(j.run_arguments.end(), {"--theta", buf});
        }
        if (!o.sensor.empty()) j.run_arguments.insert(j.run_arguments.end(), {"--sensor", o.sensor});
        if (!m.keep_datasets) j.run_arguments.push_back("--no-dataset");
        jobs.push_back(j);
      }
  return jobs;
}

}  // namespace doe::cli
