// ErrorStats (core/metrics.h) as every JSON file of doe writes it - {"rmse", "mean", "median", "std",
// "min", "max", "count"} - and read back (metrics.json of doe track / doe run, doe eval --json).
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "core/metrics.h"

namespace doe {

nlohmann::json ErrorStatsJson(const ErrorStats& stats);
// InputError "<where>: ..." when a field is missing or not a number.
ErrorStats ErrorStatsFromJson(const nlohmann::json& j, const std::string& where);

// A number of a JSON object (NaN for null, as doe writes an undefined ratio); InputError naming
// `where` and the key when it is missing or not a number.
double JsonNumber(const nlohmann::json& object, const std::string& key, const std::string& where);
// A whole number >= 0 (a count), and a string, likewise.
long JsonCount(const nlohmann::json& object, const std::string& key, const std::string& where);
std::string JsonString(const nlohmann::json& object, const std::string& key, const std::string& where);

}  // namespace doe
