#include "core/tum_dataset.h"

#include <algorithm>
#include <fstream>
#include <sstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/error.h"
#include "tests/core/test_util.h"
#include "core/text.h"

namespace doe {
namespace {

using ::testing::HasSubstr;

TEST(TumList, ReadsRealTumHeaderAndLines) {
  testing::TempDir dir;
  std::ofstream(dir.path() / "rgb.txt") << "# color images\n# file: 'rgbd_dataset_freiburg1_xyz.bag'\n"
                                           "# timestamp filename\n"
                                           "1305031102.175304 rgb/1305031102.175304.png\n"
                                           "1305031102.211214 rgb/1305031102.211214.png\n";
  const auto entries = ReadTumList(dir.path() / "rgb.txt");
  ASSERT_EQ(entries.size(), 2u);
  EXPECT_DOUBLE_EQ(entries[0].stamp, 1305031102.175304);
  EXPECT_EQ(entries[1].path, "rgb/1305031102.211214.png");
}

TEST(TumList, TextOverloadAndHugeStampsFormatInFull) {
  const auto entries = ParseTumList("1e308 rgb/a.png\n0.5,rgb/b.png\n", "rgb.txt");
  ASSERT_EQ(entries.size(), 2u);
  EXPECT_EQ(entries[0].path, "rgb/b.png");
  // FormatStamp once cut such a stamp to 63 characters (found by tests/fuzz, tum_list).
  EXPECT_EQ(ParseTumList(FormatTumList(entries, "x"), "again")[1].stamp, 1e308);
  EXPECT_THAT([] {
    try {
      ParseTumList("1 a\n1.0 b\n", "depth.txt");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  }(), HasSubstr("depth.txt: timestamp 1.000000 is listed twice"));
}

TEST(TumList, BadLinesNameFileAndLine) {
  testing::TempDir dir;
  std::ofstream(dir.path() / "depth.txt") << "# h\n1.0 depth/1.png\n2.0\n";
  try {
    ReadTumList(dir.path() / "depth.txt");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("depth.txt:3: expected 'timestamp filename'"));
  }
  std::ofstream(dir.path() / "rgb.txt") << "x rgb/1.png\n";
  EXPECT_THROW(ReadTumList(dir.path() / "rgb.txt"), InputError);
}

TEST(TumDataset, WriteThenOpenRoundTrip) {
  testing::TempDir dir;
  const std::filesystem::path root = dir.path() / "seq";
  const Trajectory gt = testing::SmoothTrajectory(5, 30.0, 1305031102.0);
  {
    TumDatasetWriter writer(root);
    for (size_t i = 0; i < gt.size(); ++i) {
      cv::Mat color(24, 32, CV_8UC3, cv::Scalar(static_cast<double>(10 * i), 20, 30));
      cv::Mat1f depth(24, 32, 1.0f + 0.1f * static_cast<float>(i));
      writer.AddFrame(gt.stamps[i], color, depth);
    }
    EXPECT_FALSE(std::filesystem::exists(root / "rgb.txt"));  // not complete before Finish
    writer.Finish(gt, "written by tum_dataset_test");
  }
  const TumDataset d = TumDataset::Open(root);
  ASSERT_EQ(d.size(), 5u);
  ASSERT_TRUE(d.groundtruth());
  EXPECT_EQ(d.groundtruth()->size(), 5u);
  const RgbdFrame f = d.LoadFrame(3);
  EXPECT_NEAR(f.timestamp, gt.stamps[3], 1e-6);
  EXPECT_EQ(f.color.at<cv::Vec3b>(0, 0)[0], 30);
  EXPECT_NEAR(f.depth(5, 5), 1.3f, 1e-4);
  EXPECT_TRUE(std::filesystem::exists(root / "associations.txt"));
  EXPECT_EQ(SplitDataLines(ReadTextFile(root / "associations.txt")).front().fields.size(), 4u);
  // As associate.py writes it: one line per frame and nothing else (ORB-SLAM3's rgbd_tum reads every
  // line as a frame).
  std::istringstream associations(ReadTextFile(root / "associations.txt"));
  std::string line;
  int lines = 0;
  while (std::getline(associations, line)) {
    ++lines;
    EXPECT_NE(line.rfind('#', 0), 0u) << line;
    EXPECT_EQ(std::count(line.begin(), line.end(), ' '), 3) << line;
  }
  EXPECT_EQ(lines, 5);
}

TEST(TumDataset, PairsColourAndDepthLikeTheBenchmark) {
  testing::TempDir dir;
  std::ofstream(dir.path() / "rgb.txt") << "1.000 rgb/a.png\n1.033 rgb/b.png\n1.100 rgb/c.png\n";
  std::ofstream(dir.path() / "depth.txt") << "1.010 depth/a.png\n1.040 depth/b.png\n1.300 depth/c.png\n";
  const TumDataset d = TumDataset::Open(dir.path());
  EXPECT_EQ(d.size(), 2u);  // 1.100 has no depth within 0.02 s
  EXPECT_FALSE(d.groundtruth());
  ASSERT_EQ(d.warnings().size(), 1u);
  EXPECT_THAT(d.warnings()[0], HasSubstr("1 colour image(s) have no depth"));
  // The listed images do not exist: loading names the missing file.
  try {
    d.LoadFrame(0);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("rgb/a.png"));
  }
}

TEST(TumDataset, MissingListsAreClearErrors) {
  testing::TempDir dir;
  try {
    TumDataset::Open(dir.path());
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("rgb.txt: no such file"));
  }
  EXPECT_THROW(TumDataset::Open(dir.path() / "absent"), InputError);
}

TEST(TumDatasetWriter, RefusesANonEmptyFolder) {
  testing::TempDir dir;
  std::ofstream(dir.path() / "x") << "x";
  EXPECT_THROW(TumDatasetWriter{dir.path()}, InputError);
}

}  // namespace
}  // namespace doe
