#include "core/error.h"

#include <cstdio>
#include <cstdlib>

namespace doe {

std::string AtLine(const std::string& path, int line, const std::string& message) {
  if (line <= 0) return path + ": " + message;
  return path + ":" + std::to_string(line) + ": " + message;
}

void CheckFailed(const char* expression, const char* file, int line, const std::string& message) {
  std::fprintf(stderr, "doe: internal error: %s:%d: check '%s' failed: %s\n", file, line, expression,
               message.c_str());
  std::fflush(stderr);
  std::abort();
}

}  // namespace doe
