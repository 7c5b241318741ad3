#include "core/json_reader.h"

#include <sstream>

namespace doe {

std::string FormatNumber(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

}  // namespace doe
