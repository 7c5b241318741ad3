// Strict reading of the project's JSON files (detections.json, boxes.json, ...): every message names
// the file and where in it ("path: frames[3] (timestamp 1.0): detections[0]: 'box' must be ...").
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core/types.hpp>

#include "core/error.h"
#include "core/text.h"

namespace doe {

// A box as the files store it: [x, y, w, h].
inline nlohmann::json JsonBox(const cv::Rect2d& b) { return nlohmann::json::array({b.x, b.y, b.width, b.height}); }

// Reads one file's entries, building messages "path: frames[i] (timestamp t): boxes[j]: what".
class JsonFileReader {
 public:
  // Reads the file at `path` (in Parse()).
  explicit JsonFileReader(const std::filesystem::path& path) : name_(path.string()), path_(path) {}
  // Parses `text` in place of a file; `name` stands for the path in messages.
  JsonFileReader(std::string name, std::string text) : name_(std::move(name)), text_(std::move(text)) {}

  [[noreturn]] void Fail(const std::string& where, const std::string& what) const {
    throw InputError(name_ + ": " + (where.empty() ? "" : where + ": ") + what);
  }

  nlohmann::json Parse() const {
    const std::string text = text_ ? *text_ : ReadTextFile(path_);
    try {
      return nlohmann::json::parse(text);
    } catch (const nlohmann::json::exception& e) {  // parse_error, and out_of_range for "1e3080"
      Fail("", std::string("not valid JSON: ") + e.what());
    }
  }

  void OnlyKeys(const nlohmann::json& object, const std::vector<std::string>& allowed,
                const std::string& where) const {
    if (!object.is_object()) Fail(where, "expected an object, got " + std::string(object.type_name()));
    for (const auto& item : object.items()) {
      if (std::find(allowed.begin(), allowed.end(), item.key()) == allowed.end()) {
        std::string list;
        for (const std::string& a : allowed) list += (list.empty() ? "'" : ", '") + a + "'";
        Fail(where, "unknown key '" + item.key() + "' (expected " + list + ")");
      }
    }
  }

  const nlohmann::json& Field(const nlohmann::json& object, const std::string& key,
                              const std::string& where) const {
    const auto it = object.find(key);
    if (it == object.end()) Fail(where, "missing '" + key + "'");
    return *it;
  }

  std::string String(const nlohmann::json& object, const std::string& key, const std::string& where) const {
    const nlohmann::json& v = Field(object, key, where);
    if (!v.is_string() || v.get<std::string>().empty()) {
      Fail(where, "'" + key + "' must be a non-empty string, got " + v.dump());
    }
    return v.get<std::string>();
  }

  double Number(const nlohmann::json& object, const std::string& key, double lo, double hi, bool open_lo,
                const std::string& where) const {
    const nlohmann::json& v = Field(object, key, where);
    const bool ok = v.is_number() && std::isfinite(v.get<double>()) &&
                    (open_lo ? v.get<double>() > lo : v.get<double>() >= lo) && v.get<double>() <= hi;
    if (!ok) {
      Fail(where, "'" + key + "' must be a number in " + (open_lo ? "(" : "[") + FormatNumber(lo) + ", " + FormatNumber(hi) +
                      "], got " + v.dump());
    }
    return v.get<double>();
  }

  int64_t Integer(const nlohmann::json& object, const std::string& key, int64_t lo, int64_t hi,
                  const std::string& where) const {
    const nlohmann::json& v = Field(object, key, where);
    // An unsigned value above INT64_MAX would wrap to a negative int64_t (2^64 - 1 read as -1).
    const bool too_big = v.is_number_unsigned() && v.get<uint64_t>() > static_cast<uint64_t>(INT64_MAX);
    if (!v.is_number_integer() || too_big || v.get<int64_t>() < lo || v.get<int64_t>() > hi) {
      Fail(where, "'" + key + "' must be an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) +
                      "], got " + v.dump());
    }
    return v.get<int64_t>();
  }

  cv::Rect2d Box(const nlohmann::json& object, const std::string& key, const std::string& where) const {
    const nlohmann::json& v = Field(object, key, where);
    bool ok = v.is_array() && v.size() == 4;
    for (size_t i = 0; ok && i < 4; ++i) ok = v[i].is_number() && std::isfinite(v[i].get<double>());
    ok = ok && v[2].get<double>() >= 0 && v[3].get<double>() >= 0;
    if (!ok)
      Fail(where, "'" + key + "' must be [x, y, w, h] with finite numbers, w, h >= 0, got " + v.dump());
    return {v[0].get<double>(), v[1].get<double>(), v[2].get<double>(), v[3].get<double>()};
  }

  // Walks {"frames": [{"timestamp": ..., list_key: [...]}]}, calling entry(object, where) per entry.
  // Other top-level keys may be allowed (e.g. a detector's "profile" and "seed").
  template <typename T, typename ParseEntry>
  std::map<std::string, std::vector<T>> Frames(const std::string& list_key, ParseEntry entry,
                                               std::vector<std::string> top_level_keys = {"frames"}) const {
    const nlohmann::json root = Parse();
    OnlyKeys(root, top_level_keys, "");
    const nlohmann::json& frames = Field(root, "frames", "");
    if (!frames.is_array()) Fail("", "'frames' must be an array, got " + std::string(frames.type_name()));
    std::map<std::string, std::vector<T>> out;
    for (size_t i = 0; i < frames.size(); ++i) {
      std::string where = "frames[" + std::to_string(i) + "]";
      const nlohmann::json& f = frames[i];
      OnlyKeys(f, {"timestamp", list_key}, where);
      const std::string stamp = String(f, "timestamp", where);
      const auto value = ParseDouble(stamp);
      if (!value || !std::isfinite(*value))
        Fail(where, "'timestamp' must be a number in a string, got " + stamp);
      where += " (timestamp " + stamp + ")";
      if (out.count(stamp)) Fail(where, "repeated timestamp");
      const nlohmann::json& list = Field(f, list_key, where);
      if (!list.is_array()) Fail(where, "'" + list_key + "' must be an array, got " + list.type_name());
      std::vector<T>& entries = out[stamp];
      for (size_t j = 0; j < list.size(); ++j) {
        const std::string entry_where = where + ": " + list_key + "[" + std::to_string(j) + "]";
        entries.push_back(entry(list[j], entry_where));
      }
    }
    return out;
  }

 private:
  std::string name_;
  std::filesystem::path path_;
  std::optional<std::string> text_;
};

}  // namespace doe
