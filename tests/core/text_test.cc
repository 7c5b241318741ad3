#include "core/text.h"

#include <cmath>
#include <fstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/error.h"
#include "tests/core/test_util.h"

namespace doe {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;

TEST(SplitDataLines, SkipsCommentsAndBlankLinesAndKeepsLineNumbers) {
  const std::string text = "# header\n\n1 2 3\n  # not a comment: '#' is not the first character\n4\t5,6\r\n";
  const auto lines = SplitDataLines(text);
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_EQ(lines[0].number, 3);
  EXPECT_THAT(lines[0].fields, ElementsAre("1", "2", "3"));
  EXPECT_EQ(lines[1].number, 4);
  EXPECT_EQ(lines[1].fields.front(), "#");
  EXPECT_EQ(lines[2].number, 5);
  EXPECT_THAT(lines[2].fields, ElementsAre("4", "5", "6"));
}

TEST(SplitDataLines, LastLineWithoutNewline) {
  const auto lines = SplitDataLines("a b\nc d");
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_THAT(lines[1].fields, ElementsAre("c", "d"));
  EXPECT_EQ(lines[1].number, 2);
}

TEST(ParseDouble, AcceptsNumbersAndRejectsGarbage) {
  EXPECT_DOUBLE_EQ(*ParseDouble("1305031102.175304"), 1305031102.175304);
  EXPECT_DOUBLE_EQ(*ParseDouble("-2e-3"), -0.002);
  EXPECT_DOUBLE_EQ(*ParseDouble("+4"), 4.0);
  EXPECT_TRUE(std::isnan(*ParseDouble("nan")));
  EXPECT_TRUE(std::isinf(*ParseDouble("inf")));
  EXPECT_FALSE(ParseDouble("1.5x"));
  EXPECT_FALSE(ParseDouble("abc"));
  EXPECT_FALSE(ParseDouble(""));
  EXPECT_FALSE(ParseDouble("+"));
}

TEST(TrimEnd, DropsTrailingLineBreaksAndSpacesOnly) {
  EXPECT_EQ(TrimEnd("12345\n"), "12345");
  EXPECT_EQ(TrimEnd("  a b \r\n \n"), "  a b");
  EXPECT_EQ(TrimEnd("\n\n"), "");
  EXPECT_EQ(TrimEnd("x\t"), "x\t");
}

// The published FNV-1a 64-bit test vectors.
TEST(Fnv1a64, KnownValues) {
  EXPECT_EQ(Fnv1a64(""), 0xcbf29ce484222325ull);
  EXPECT_EQ(Fnv1a64("a"), 0xaf63dc4c8601ec8cull);
  EXPECT_EQ(Fnv1a64("foobar"), 0x85944171f73967e8ull);
}

TEST(FormatNumber, ShortestTextThatReadsBack) {
  EXPECT_EQ(FormatNumber(0.5), "0.5");
  EXPECT_EQ(FormatNumber(2.0), "2");
  EXPECT_EQ(FormatNumber(-0.001), "-0.001");
  EXPECT_EQ(FormatNumber(1e300), "1e+300");
  EXPECT_EQ(FormatNumber(1e-9), "1e-09");
  EXPECT_EQ(FormatNumber(NAN), "nan");
  EXPECT_EQ(FormatNumber(-INFINITY), "-inf");
  for (double v : {0.1, 1.0 / 3.0, 123456.789, 5e-324}) EXPECT_EQ(*ParseDouble(FormatNumber(v)), v);
  EXPECT_EQ(FormatNumber(0.3f), "0.3");
  EXPECT_EQ(FormatNumber(-2.5f), "-2.5");
  EXPECT_EQ(FormatNumber(std::nanf("")), "nan");
}

TEST(ReadTextFile, MissingFileNamesThePath) {
  try {
    ReadTextFile("/nonexistent/doe/file.txt");
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("/nonexistent/doe/file.txt"));
  }
}

TEST(WriteTextFileAtomic, WritesAndLeavesNoTemporaryFile) {
  testing::TempDir dir;
  WriteTextFileAtomic(dir.path() / "a.txt", "hello\n");
  EXPECT_EQ(ReadTextFile(dir.path() / "a.txt"), "hello\n");
  size_t files = 0;
  for ([[maybe_unused]] const auto& entry : std::filesystem::directory_iterator(dir.path())) ++files;
  EXPECT_EQ(files, 1u);
}

TEST(WriteTextFileAtomic, UnwritableFolderIsAnInputError) {
  EXPECT_THROW(WriteTextFileAtomic("/nonexistent/doe/a.txt", "x"), InputError);
}

}  // namespace
}  // namespace doe
