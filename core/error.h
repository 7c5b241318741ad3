// Two error channels (see README, "Errors"):
//  - InputError: bad input from a user (a file, a flag, a value). Carries a message a person can act
//    on, ideally "path:line: what was expected". The CLI turns it into exit code 2.
//  - DOE_CHECK: a broken invariant inside doe itself. Aborts loudly with file and line.
// Library code never calls std::exit.
#pragma once

#include <stdexcept>
#include <string>

namespace doe {

class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& message) : std::runtime_error(message) {}
};

// Builds "path:line: message" (line is 1-based; 0 means "no line").
std::string AtLine(const std::string& path, int line, const std::string& message);

[[noreturn]] void CheckFailed(const char* expression, const char* file, int line,
                              const std::string& message);

}  // namespace doe

#define DOE_CHECK(condition, message)                                     \
  do {                                                                    \
    if (!(condition)) ::doe::CheckFailed(#condition, __FILE__, __LINE__, (message)); \
  } while (false)
