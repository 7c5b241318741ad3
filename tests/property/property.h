// Property tests (RapidCheck, ctest label `property`): each property is a claim the README makes,
// checked on generated inputs; a failing one is shrunk by RapidCheck to a smallest failing input, and
// its counterexample is written under the build folder (DOE_PROPERTY_FAILURES) with the one command
// that reproduces it.
//
// DOE_PROPERTY(Suite, Name, runs, (args...)) { ... } defines a GoogleTest test that checks the
// property on `runs` generated inputs (DOE_PROPERTY_RUNS in the environment replaces every property's
// count, for long runs). The seed is fixed (1) unless RC_PARAMS sets one (RC_PARAMS="seed=N"), so a run
// is reproducible; a failure prints the seed.
#pragma once

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>

#include <gtest/gtest.h>
#include <rapidcheck.h>

namespace doe::property {

// The number of generated inputs for a property whose default is `runs`.
inline int Runs(int runs) {
  if (const char* env = std::getenv("DOE_PROPERTY_RUNS")) {
    const int n = std::atoi(env);
    if (n > 0) return n;
  }
  return runs;
}

// Where counterexamples go: <build>/property-failures/<Suite>.<Name>/.
inline std::filesystem::path FailureFolder() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const std::string name = info ? std::string(info->test_suite_name()) + "." + info->name() : "unknown";
  return std::filesystem::path(DOE_PROPERTY_FAILURES) / name;
}

// Writes one file of the current counterexample (RapidCheck calls a failing property again for each
// smaller candidate while shrinking, so the file left behind is the smallest failing input's) and
// returns its path.
inline std::filesystem::path WriteCounterexample(const std::string& file, const std::string& content) {
  const auto folder = FailureFolder();
  std::filesystem::create_directories(folder);
  const auto path = folder / file;
  std::ofstream(path) << content;
  return path;
}

template <typename Testable>
void Check(const char* suite, const char* name, int runs, Testable&& testable) {
  rc::detail::TestMetadata metadata;
  metadata.id = std::string(suite) + "/" + name;
  metadata.description = name;
  std::error_code ec;
  std::filesystem::remove_all(FailureFolder(), ec);  // a counterexample left by an earlier run is not this run's
  rc::detail::TestParams params = rc::detail::configuration().testParams;
  params.maxSuccess = Runs(runs);
  const auto result = rc::detail::checkTestable(std::forward<Testable>(testable), metadata, params);
  if (result.template is<rc::detail::SuccessResult>()) {
    // "OK, passed N tests" and how the inputs fell into the property's tags (RC_TAG), if it has any.
    rc::detail::printResultMessage(result, std::cout);
    std::cout << std::endl;
  } else {
    std::ostringstream message;
    rc::detail::printResultMessage(result, message);
    FAIL() << message.str() << "\nseed " << params.seed << ", " << params.maxSuccess
           << " runs; rerun this property alone with: RC_PARAMS=\"seed=" << params.seed << "\" "
           << "<test binary> --gtest_filter=" << suite << "." << name << "\ncounterexample files (if any): "
           << FailureFolder().string();
  }
}

}  // namespace doe::property

#define DOE_PROPERTY(Suite, Name, runs, ArgList)                                      \
  void doe_property_##Suite##_##Name ArgList;                                         \
  TEST(Suite, Name) { ::doe::property::Check(#Suite, #Name, runs, &doe_property_##Suite##_##Name); } \
  void doe_property_##Suite##_##Name ArgList
