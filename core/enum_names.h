// The names of an enum's values as files and messages spell them, in one table per enum, looked up
// both ways: Name(kDoe) = "doe"; FromName("doe") = kDoe, and an unknown name is an InputError
// "unknown variant 'x' (known: none, semantic, ...)".
#pragma once

#include <array>
#include <cstddef>
#include <string>
#include <utility>

#include "core/error.h"

namespace doe {

template <typename Enum, size_t N>
struct EnumNames {
  const char* what;  // what the values are, for messages ("variant")
  std::array<std::pair<Enum, const char*>, N> names;

  const char* Name(Enum value) const {
    for (const auto& [v, name] : names)
      if (v == value) return name;
    return "?";
  }
  Enum FromName(const std::string& name) const {
    for (const auto& [v, n] : names)
      if (name == n) return v;
    throw InputError("unknown " + std::string(what) + " '" + name + "' (known: " + Known() + ")");
  }
  std::string Known() const {
    std::string list;
    for (const auto& [v, name] : names) list += (list.empty() ? "" : ", ") + std::string(name);
    return list;
  }
};

}  // namespace doe
