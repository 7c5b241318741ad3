// Strict reading of YAML mappings for scene files: every value is type- and range-checked, every
// key must be known, and every error names `file:line:col` and what was expected, e.g.
//   office.yaml:3:1: unknown key 'fsp' (did you mean 'fps'?)
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <yaml-cpp/yaml.h>

namespace doe::sim {

// "file:line:col" of a node (1-based), or just "file" when the node has no position.
std::string WhereIs(const std::string& file, const YAML::Node& node);

// How deeply YAML text may nest (flow brackets and block levels together).
inline constexpr int kMaxYamlNesting = 64;

// Parses YAML text; a syntax error becomes an InputError at its position, and so does nesting deeper
// than kMaxYamlNesting (yaml-cpp would overflow the stack on deep enough input).
YAML::Node LoadYaml(const std::string& text, const std::string& file);

// A mapping whose keys are consumed one by one; Finish() rejects the ones nobody asked for.
class YamlMap {
 public:
  // `context` names the mapping in messages ("camera", "world.objects[2]").
  YamlMap(const YAML::Node& node, std::string file, std::string context);

  bool Has(const std::string& key) const;
  double Double(const std::string& key, double fallback, double min, double max);
  double RequireDouble(const std::string& key, double min, double max);
  int64_t Int(const std::string& key, int64_t fallback, int64_t min, int64_t max);
  bool Bool(const std::string& key, bool fallback);
  std::string String(const std::string& key, const std::string& fallback);
  std::string RequireString(const std::string& key);
  // One of `choices`; the message lists them.
  std::string Choice(const std::string& key, const std::string& fallback, const std::vector<std::string>& choices);
  Eigen::Vector3d Vector3(const std::string& key, const Eigen::Vector3d& fallback);
  Eigen::Vector3d RequireVector3(const std::string& key);
  // A colour: one number (grey) or three, each in [0, max].
  Eigen::Vector3f Color(const std::string& key, const Eigen::Vector3f& fallback, double max);
  // The raw node (marked as used); undefined if absent.
  YAML::Node Node(const std::string& key);
  // A nested mapping (InputError if the value is not a mapping).
  YamlMap Map(const std::string& key);

  // Throws InputError for the first key that was never asked for.
  void Finish() const;

  const std::string& file() const { return file_; }
  const YAML::Node& node() const { return node_; }
  std::string Where() const { return WhereIs(file_, node_); }

 private:
  YAML::Node Take(const std::string& key);
  [[noreturn]] void Fail(const YAML::Node& at, const std::string& key, const std::string& expected) const;

  YAML::Node node_;
  std::string file_, context_;
  std::vector<std::string> used_;
};

// Conversions of single nodes, with the same messages (used for list elements).
double NodeDouble(const YAML::Node& node, const std::string& file, const std::string& what, double min, double max);
Eigen::Vector3d NodeVector3(const YAML::Node& node, const std::string& file, const std::string& what);

}  // namespace doe::sim
