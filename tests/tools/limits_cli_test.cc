// Absurd inputs are refused before anything is allocated for them: each command below runs under a
// 3 GB address-space limit (ulimit -v), so a refusal that came after a 30 GB image buffer, a 10^9-frame
// table or a 2 GB read would be an allocation failure (exit 1), not the clear message (exit 2) the
// tests ask for.
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "tests/core/test_util.h"
#include "tests/tools/cli_runner.h"

namespace doe {
namespace {

using ::testing::HasSubstr;
using testing::RunDoe;

const std::string kScene = std::string(DOE_SOURCE_DIR) + "/scenes/office_xyz.yaml";

testing::RunResult Bounded(const std::vector<std::string>& args) {
#ifdef DOE_SANITIZED
  // ASan reserves terabytes of address space for its shadow memory: no ulimit -v under it (its
  // allocator reports a failed huge allocation itself, which would not be the exit code 2 asked for).
  return RunDoe(args);
#else
  return testing::RunDoeUnder("sh -c 'ulimit -v 3000000 && exec \"$0\" \"$@\"'", args);
#endif
}

void Write(const std::filesystem::path& p, const std::string& text) { std::ofstream(p, std::ios::binary) << text; }

// A file of `bytes` bytes that takes no disk space (sparse).
void Sparse(const std::filesystem::path& p, uintmax_t bytes) {
  Write(p, "");
  std::filesystem::resize_file(p, bytes);
}

TEST(LimitsCli, HugeImageSizeIsRefused) {
  testing::TempDir dir;
  auto r = Bounded({"render", kScene, "-o", (dir.path() / "a").string(), "--size", "100000x100000", "--frames", "1"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_THAT(r.err, HasSubstr("100000x100000"));
  Write(dir.path() / "big.yaml", "frames: 1\ncamera: {width: 100000, height: 100000}\n");
  r = Bounded({"render", (dir.path() / "big.yaml").string(), "-o", (dir.path() / "b").string()});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_THAT(r.err, HasSubstr("big.yaml:2:"));
  EXPECT_THAT(r.err, HasSubstr("100000"));
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "b"));
}

TEST(LimitsCli, BillionFramesAreRefused) {
  testing::TempDir dir;
  auto r = Bounded({"render", kScene, "-o", (dir.path() / "a").string(), "--frames", "1000000000"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_THAT(r.err, HasSubstr("1000000000"));
  Write(dir.path() / "long.yaml", "fps: 30\nframes: 1000000000\n");
  r = Bounded({"render", (dir.path() / "long.yaml").string(), "-o", (dir.path() / "b").string()});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_THAT(r.err, HasSubstr("long.yaml:2:"));
  Write(dir.path() / "longer.yaml", "duration: 1e9\n");
  r = Bounded({"run", (dir.path() / "longer.yaml").string(), "-o", (dir.path() / "c").string()});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_THAT(r.err, HasSubstr("longer.yaml:1:"));
  std::filesystem::copy_file(kScene, dir.path() / "office_xyz.yaml");
  Write(dir.path() / "sweep.yaml", "scenes: [office_xyz.yaml]\nframes: 1000000000\n");
  r = Bounded({"sweep", (dir.path() / "sweep.yaml").string(), "-o", (dir.path() / "d").string()});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_THAT(r.err, HasSubstr("sweep.yaml:2:"));
}

TEST(LimitsCli, TwoGigabyteMeshAndTrajectoryAreRefusedUnread) {
  testing::TempDir dir;
  Sparse(dir.path() / "huge.glb", uintmax_t{2} << 30);
  Write(dir.path() / "mesh.yaml",
        "frames: 1\nworld:\n  objects:\n    - {shape: mesh, mesh: huge.glb, position: [0, 1, 0]}\n");
  auto r = Bounded({"render", (dir.path() / "mesh.yaml").string(), "-o", (dir.path() / "a").string()});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_THAT(r.err, HasSubstr("huge.glb"));
  EXPECT_THAT(r.err, HasSubstr("2.0 GB, more than the 1.0 GB accepted"));
  Sparse(dir.path() / "huge.txt", uintmax_t{2} << 30);
  Write(dir.path() / "gt.txt", "0 0 0 0 0 0 0 1\n1 1 0 0 0 0 0 1\n2 2 0 0 0 0 0 1\n");
  r = Bounded({"eval", (dir.path() / "gt.txt").string(), (dir.path() / "huge.txt").string()});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_THAT(r.err, HasSubstr("huge.txt: 2.0 GB"));
  Sparse(dir.path() / "huge.yaml", uintmax_t{2} << 30);
  r = Bounded({"render", (dir.path() / "huge.yaml").string(), "-o", (dir.path() / "b").string()});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_THAT(r.err, HasSubstr("huge.yaml: 2.0 GB"));
}

TEST(LimitsCli, ImageClaimingHugeSizeIsRefusedBeforeDecoding) {
  testing::TempDir dir;
  const auto dataset = dir.path() / "d";
  ASSERT_EQ(RunDoe({"render", kScene, "-o", dataset.string(), "--frames", "3", "--size", "160x120", "-q"}).exit_code, 0);
  // A PNG whose header announces 100000 x 100000 pixels (30 GB decoded), then garbage.
  // Signature (8), IHDR length and type (8), width and height 100000 (8), depth, colour type,
  // compression, filter, interlace (5), then a CRC and data that are never looked at.
  std::string png("\x89PNG\r\n\x1a\n\0\0\0\x0dIHDR\0\x01\x86\xa0\0\x01\x86\xa0\x08\x02\0\0\0", 29);
  png += std::string(68, 'x');
  std::filesystem::path first;
  for (const auto& e : std::filesystem::directory_iterator(dataset / "rgb"))
    if (first.empty() || e.path() < first) first = e.path();
  Write(first, png);
  const auto r = Bounded({"track", dataset.string(), "-o", (dir.path() / "t").string(), "-q"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_THAT(r.err, HasSubstr(first.filename().string()));
  EXPECT_THAT(r.err, HasSubstr("PNG header says 100000x100000"));
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "t"));
}

TEST(LimitsCli, OverlongOutputPathIsAClearError) {
  testing::TempDir dir;
  const std::string name(5000, 'a');  // beyond NAME_MAX and PATH_MAX
  const auto r = Bounded({"render", kScene, "-o", (dir.path() / name).string(), "--frames", "1", "-q"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_THAT(r.err, HasSubstr("name too long"));
}

}  // namespace
}  // namespace doe
