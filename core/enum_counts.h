// Counts keyed by an enum whose values are 0 .. N-1 (frames per tracking status, per degenerate
// case): read and written by the enum value, never by a position that could drift from it.
#pragma once

#include <array>
#include <cstddef>

namespace doe {

template <typename Enum, size_t N>
class EnumCounts {
 public:
  long& operator[](Enum e) { return counts_.at(static_cast<size_t>(e)); }
  long operator[](Enum e) const { return counts_.at(static_cast<size_t>(e)); }
  bool operator==(const EnumCounts&) const = default;

 private:
  std::array<long, N> counts_{};
};

}  // namespace doe
