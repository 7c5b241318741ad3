#include "core/metrics_json.h"

#include <cmath>

#include "core/error.h"

namespace doe {

namespace {

const std::pair<const char*, double ErrorStats::*> kStatistics[] = {
    {"rmse", &ErrorStats::rmse}, {"mean", &ErrorStats::mean}, {"median", &ErrorStats::median},
    {"std", &ErrorStats::std},   {"min", &ErrorStats::min},   {"max", &ErrorStats::max}};

}  // namespace

nlohmann::json ErrorStatsJson(const ErrorStats& s) {
  nlohmann::json j = {{"count", s.count}};
  for (const auto& [key, value] : kStatistics) j[key] = s.*value;
  return j;
}

double JsonNumber(const nlohmann::json& object, const std::string& key, const std::string& where) {
  if (!object.is_object() || !object.contains(key))
    throw InputError(where + ": '" + key + "' is missing");
  const nlohmann::json& v = object[key];
  if (v.is_null()) return NAN;
  if (!v.is_number()) throw InputError(where + ": '" + key + "' must be a number, got " + v.dump());
  return v.get<double>();
}

long JsonCount(const nlohmann::json& object, const std::string& key, const std::string& where) {
  const double v = JsonNumber(object, key, where);
  if (!(v >= 0 && v < 9e15) || v != std::floor(v)) throw InputError(where + ": '" + key + "' must be a count >= 0");
  return static_cast<long>(v);
}

std::string JsonString(const nlohmann::json& object, const std::string& key, const std::string& where) {
  if (!object.is_object() || !object.contains(key) || !object[key].is_string())
    throw InputError(where + ": '" + key + "' must be a string");
  return object[key].get<std::string>();
}

ErrorStats ErrorStatsFromJson(const nlohmann::json& j, const std::string& where) {
  ErrorStats s;
  for (const auto& [key, value] : kStatistics) s.*value = JsonNumber(j, key, where);
  s.count = static_cast<size_t>(JsonCount(j, "count", where));
  return s;
}

}  // namespace doe
