#include "sim/scene/yaml_reader.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "core/text.h"

namespace doe::sim {

namespace {

size_t EditDistance(const std::string& a, const std::string& b) {
  std::vector<size_t> row(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    size_t diagonal = row[0];
    row[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      const size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = up;
    }
  }
  return row[b.size()];
}

std::string Describe(const YAML::Node& node) {
  if (!node.IsDefined() || node.IsNull()) return "nothing";
  if (node.IsScalar()) return "'" + node.Scalar() + "'";
  if (node.IsSequence()) return "a list";
  return "a mapping";
}

}  // namespace

std::string WhereIs(const std::string& file, const YAML::Node& node) {
  const YAML::Mark mark = node.IsDefined() ? node.Mark() : YAML::Mark::null_mark();
  if (mark.line < 0) return file;
  return file + ":" + std::to_string(mark.line + 1) + ":" + std::to_string(mark.column + 1);
}

namespace {

// yaml-cpp 0.7 parses recursively and overflows the stack on deeply nested input ("[[[[...", "- - - ...").
// A cheap scan bounds the nesting first: flow brackets outside quotes and comments, plus block levels
// (increasing indentation, and compact "- " / "? " indicators on one line). It over-counts rather
// than under-counts (e.g. brackets in a block scalar), which only matters far beyond any real file.
void CheckNesting(const std::string& text, const std::string& file) {
  int line = 1, column = 1;
  int flow = 0;                     // open [ and {
  std::vector<size_t> indents;      // block indentation levels of the current line's ancestors
  char quote = 0;                   // inside '...' or "..."
  bool line_start = true, comment = false;
  size_t indent = 0;
  int compact = 0;                  // "- " / "? " indicators at the start of this line
  bool in_indicators = false;
  char previous = '\n';
  auto fail = [&]() {
    throw InputError(file + ":" + std::to_string(line) + ":" + std::to_string(column) +
                     ": nested more than " + std::to_string(kMaxYamlNesting) + " levels deep");
  };
  for (size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '\n') {
      ++line, column = 1;
      line_start = true, comment = false, indent = 0, compact = 0, in_indicators = false;
      previous = c;
      continue;
    }
    if (line_start && c == ' ') {
      ++indent, ++column, previous = c;
      continue;
    }
    if (line_start) {  // first character of the line's content
      line_start = false;
      if (flow == 0 && quote == 0 && c != '#' && c != '\r') {
        while (!indents.empty() && indents.back() >= indent) indents.pop_back();
        indents.push_back(indent);
        in_indicators = true;
      }
    }
    if (comment) {
      ++column;
      continue;
    }
    const bool after_space = previous == ' ' || previous == '\t' || previous == '\n';
    if (quote == '"' && c == '\\' && i + 1 < text.size() && text[i + 1] != '\n') {
      ++i, column += 2, previous = 'x';  // an escape: the next character does not end the string
      continue;
    }
    if (quote != 0) {
      if (c == quote) quote = 0;
    } else if (c == '#' && after_space) {
      comment = true;
    } else if ((c == '\'' || c == '"') &&
               (after_space || previous == '[' || previous == '{' || previous == ',' || previous == ':')) {
      quote = c;
    } else if (c == '[' || c == '{') {
      ++flow;
    } else if ((c == ']' || c == '}') && flow > 0) {
      --flow;
    }
    if (in_indicators) {
      const char next = i + 1 < text.size() ? text[i + 1] : ' ';
      if ((c == '-' || c == '?') && (next == ' ' || next == '\t')) ++compact;
      else if (c != ' ' && c != '\t') in_indicators = false;
    }
    if (flow + compact + static_cast<int>(indents.size()) > kMaxYamlNesting) fail();
    ++column, previous = c;
  }
}

}  // namespace

YAML::Node LoadYaml(const std::string& text, const std::string& file) {
  CheckNesting(text, file);
  try {
    return YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    throw InputError(file + ":" + std::to_string(e.mark.line + 1) + ":" + std::to_string(e.mark.column + 1) +
                     ": YAML syntax error: " + e.msg);
  }
}

double NodeDouble(const YAML::Node& node, const std::string& file, const std::string& what, double min,
                  double max) {
  std::optional<double> value;
  if (node.IsScalar()) value = ParseDouble(node.Scalar());
  if (!value || !std::isfinite(*value))
    throw InputError(WhereIs(file, node) + ": " + what + ": expected a number, got " + Describe(node));
  if (*value < min || *value > max) {
    throw InputError(WhereIs(file, node) + ": " + what + ": expected a number in [" + FormatNumber(min) + ", " +
                     FormatNumber(max) + "], got " + node.Scalar());
  }
  return *value;
}

Eigen::Vector3d NodeVector3(const YAML::Node& node, const std::string& file, const std::string& what) {
  if (!node.IsSequence() || node.size() != 3)
    throw InputError(WhereIs(file, node) + ": " + what + ": expected a list of 3 numbers [x, y, z], got " +
                     Describe(node));
  Eigen::Vector3d v;
  for (int i = 0; i < 3; ++i) v[i] = NodeDouble(node[i], file, what, -1e6, 1e6);
  return v;
}

YamlMap::YamlMap(const YAML::Node& node, std::string file, std::string context)
    : node_(node), file_(std::move(file)), context_(std::move(context)) {
  if (!node_.IsMap()) {
    throw InputError(WhereIs(file_, node_) + ": " + (context_.empty() ? "the file" : context_) +
                     ": expected a mapping of keys, got " + Describe(node_));
  }
}

bool YamlMap::Has(const std::string& key) const { return static_cast<bool>(node_[key]); }

YAML::Node YamlMap::Take(const std::string& key) {
  if (std::find(used_.begin(), used_.end(), key) == used_.end()) used_.push_back(key);
  return node_[key];
}

void YamlMap::Fail(const YAML::Node& at, const std::string& key, const std::string& expected) const {
  throw InputError(WhereIs(file_, at) + ": " + (context_.empty() ? "" : context_ + ".") + key + ": expected " +
                   expected + ", got " + Describe(at));
}

double YamlMap::Double(const std::string& key, double fallback, double min, double max) {
  const YAML::Node n = Take(key);
  if (!n) return fallback;
  return NodeDouble(n, file_, (context_.empty() ? "" : context_ + ".") + key, min, max);
}

double YamlMap::RequireDouble(const std::string& key, double min, double max) {
  if (!Has(key)) throw InputError(Where() + ": " + context_ + ": missing key '" + key + "'");
  return Double(key, 0.0, min, max);
}

int64_t YamlMap::Int(const std::string& key, int64_t fallback, int64_t min, int64_t max) {
  const YAML::Node n = Take(key);
  if (!n) return fallback;
  const std::optional<double> v = n.IsScalar() ? ParseDouble(n.Scalar()) : std::nullopt;
  if (!v || *v != std::floor(*v)) Fail(n, key, "a whole number");
  if (*v < static_cast<double>(min) || *v > static_cast<double>(max))
    Fail(n, key, "a whole number in [" + std::to_string(min) + ", " + std::to_string(max) + "]");
  return static_cast<int64_t>(*v);
}

bool YamlMap::Bool(const std::string& key, bool fallback) {
  const YAML::Node n = Take(key);
  if (!n) return fallback;
  if (n.IsScalar()) {
    const std::string& s = n.Scalar();
    if (s == "true" || s == "yes" || s == "on") return true;
    if (s == "false" || s == "no" || s == "off") return false;
  }
  Fail(n, key, "true or false");
}

std::string YamlMap::String(const std::string& key, const std::string& fallback) {
  const YAML::Node n = Take(key);
  if (!n) return fallback;
  if (!n.IsScalar() || n.Scalar().empty()) Fail(n, key, "a text value");
  return n.Scalar();
}

std::string YamlMap::RequireString(const std::string& key) {
  if (!Has(key)) throw InputError(Where() + ": " + context_ + ": missing key '" + key + "'");
  return String(key, "");
}

std::string YamlMap::Choice(const std::string& key, const std::string& fallback,
                            const std::vector<std::string>& choices) {
  const YAML::Node n = Take(key);
  if (!n) return fallback;
  if (n.IsScalar() && std::find(choices.begin(), choices.end(), n.Scalar()) != choices.end()) return n.Scalar();
  std::string list;
  for (const auto& c : choices) list += (list.empty() ? "" : ", ") + c;
  Fail(n, key, "one of " + list);
}

Eigen::Vector3d YamlMap::Vector3(const std::string& key, const Eigen::Vector3d& fallback) {
  const YAML::Node n = Take(key);
  if (!n) return fallback;
  return NodeVector3(n, file_, (context_.empty() ? "" : context_ + ".") + key);
}

Eigen::Vector3d YamlMap::RequireVector3(const std::string& key) {
  if (!Has(key)) throw InputError(Where() + ": " + context_ + ": missing key '" + key + "'");
  return Vector3(key, Eigen::Vector3d::Zero());
}

Eigen::Vector3f YamlMap::Color(const std::string& key, const Eigen::Vector3f& fallback, double max) {
  const YAML::Node n = Take(key);
  if (!n) return fallback;
  const std::string what = (context_.empty() ? "" : context_ + ".") + key;
  if (n.IsScalar()) return Eigen::Vector3f::Constant(static_cast<float>(NodeDouble(n, file_, what, 0.0, max)));
  if (!n.IsSequence() || n.size() != 3) Fail(n, key, "a number or a list of 3 numbers [r, g, b]");
  Eigen::Vector3f c;
  for (int i = 0; i < 3; ++i) c[i] = static_cast<float>(NodeDouble(n[i], file_, what, 0.0, max));
  return c;
}

YAML::Node YamlMap::Node(const std::string& key) { return Take(key); }

YamlMap YamlMap::Map(const std::string& key) {
  const YAML::Node n = Take(key);
  return YamlMap(n, file_, (context_.empty() ? "" : context_ + ".") + key);
}

void YamlMap::Finish() const {
  for (const auto& entry : node_) {
    const std::string key = entry.first.IsScalar() ? entry.first.Scalar() : "?";
    if (std::find(used_.begin(), used_.end(), key) != used_.end()) continue;
    std::string best;
    size_t best_distance = 3;  // suggest only close spellings
    for (const auto& known : used_) {
      const size_t d = EditDistance(key, known);
      if (d < best_distance) best_distance = d, best = known;
    }
    std::string known_list;
    for (const auto& k : used_) known_list += (known_list.empty() ? "" : ", ") + k;
    throw InputError(WhereIs(file_, entry.first) + ": unknown key '" + key + "'" +
                     (context_.empty() ? "" : " in " + context_) +
                     (best.empty() ? " (known keys: " + known_list + ")" : " (did you mean '" + best + "'?)"));
  }
}

}  // namespace doe::sim
