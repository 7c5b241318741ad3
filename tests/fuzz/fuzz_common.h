// Shared by the fuzz targets: how a target reports a broken invariant. Every target's
// LLVMFuzzerTestOneInput calls one reader of outside input with the fuzzer's bytes; doe::InputError
// is the expected refusal of bad input, anything else (another exception, a crash, a sanitizer
// report, a failed invariant) is a finding.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

namespace doe::fuzz {

// A broken invariant: say which and abort, so libFuzzer (or the replay program) records the input.
[[noreturn]] inline void Finding(const char* target, const std::string& what) {
  std::fprintf(stderr, "%s fuzzer: invariant broken: %s\n", target, what.c_str());
  std::abort();
}

inline std::string Text(const uint8_t* data, size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

}  // namespace doe::fuzz

#define DOE_FUZZ_EXPECT(condition, what)                                          \
  do {                                                                            \
    if (!(condition)) ::doe::fuzz::Finding(kTarget, std::string(#condition ": ") + (what)); \
  } while (false)
