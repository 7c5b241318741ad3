// `doe render` as a user runs it: the dataset layout, reading it back, determinism across thread
// counts, and bad input (exit code 2, a message naming the file, nothing left behind).
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/camera_yaml.h"
#include "core/detections.h"
#include "core/text.h"
#include "core/tum_dataset.h"
#include "tests/core/orbslam3_settings.h"
#include "tests/core/test_util.h"
#include "tests/tools/cli_runner.h"

namespace doe {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;
using testing::RunDoe;
using testing::Slurp;

const std::string kScenes = std::string(DOE_SOURCE_DIR) + "/scenes/";

size_t EntriesIn(const std::filesystem::path& folder) {
  size_t n = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(folder)) ++n;
  return n;
}

TEST(RenderCli, WritesATumDatasetThatReadsBack) {
  testing::TempDir dir;
  const auto out = dir.path() / "ds";
  const auto r = RunDoe({"render", kScenes + "office_xyz.yaml", "-o", out.string(), "--frames", "6", "--size",
                         "160x120", "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* f : {"rgb.txt", "depth.txt", "groundtruth.txt", "associations.txt", "instances.json", "camera.yaml",
                        "scene.yaml", "manifest.json"})
    EXPECT_TRUE(std::filesystem::exists(out / f)) << f;
  EXPECT_EQ(EntriesIn(out / "rgb"), 6u);
  EXPECT_EQ(EntriesIn(out / "depth"), 6u);
  EXPECT_EQ(EntriesIn(out / "mask"), 6u);
  const TumDataset d = TumDataset::Open(out);
  ASSERT_EQ(d.size(), 6u);
  ASSERT_TRUE(d.groundtruth());
  EXPECT_EQ(d.groundtruth()->size(), 6u);
  EXPECT_NEAR(d.stamp(1) - d.stamp(0), 1.0 / 30.0, 1e-6);
  const RgbdFrame f = d.LoadFrame(3);
  EXPECT_EQ(f.color.cols, 160);
  EXPECT_GT(cv::countNonZero(f.depth > 0), 160 * 120 * 9 / 10);  // inside a closed room
  const CameraSettings cam = ReadCameraYaml(out / "camera.yaml");
  EXPECT_NEAR(cam.camera.fx, 535.4 / 4, 1e-6);
  EXPECT_EQ(cam.camera.width, 160);
  testing::ExpectOrbSlam3Loads(out / "camera.yaml");
  EXPECT_EQ(Slurp(out / "associations.txt").find('#'), std::string::npos);
  const auto manifest = nlohmann::json::parse(Slurp(out / "manifest.json"));
  EXPECT_EQ(manifest["frames"], 6);
  EXPECT_EQ(manifest["complete"], true);
  const auto instances = nlohmann::json::parse(Slurp(out / "instances.json"));
  EXPECT_GT(instances["instances"].size(), 10u);
  EXPECT_EQ(Slurp(out / "scene.yaml"), Slurp(kScenes + "office_xyz.yaml"));
  // Every instance id in a mask is listed in instances.json.
  const cv::Mat mask = cv::imread((out / "mask" / (FormatStamp(d.stamp(3)) + ".png")).string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(mask.type(), CV_16UC1);
  double max_id = 0;
  cv::minMaxLoc(mask, nullptr, &max_id);
  EXPECT_GE(max_id, 1.0);
  EXPECT_LE(max_id, static_cast<double>(instances["instances"].size()));
  // No temporary folder is left beside the dataset.
  EXPECT_EQ(EntriesIn(dir.path()), 1u);
}

TEST(RenderCli, WalkingSceneHasBoxesThatContainTheirPixelsAndDetections) {
  testing::TempDir dir;
  const auto out = dir.path() / "walk";
  const auto r = RunDoe({"render", kScenes + "walking_xyz.yaml", "-o", out.string(), "--frames", "64", "--size",
                         "160x120", "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto boxes = nlohmann::json::parse(Slurp(out / "boxes.json"))["frames"];
  const auto detections = nlohmann::json::parse(Slurp(out / "detections.json"))["frames"];
  ASSERT_EQ(boxes.size(), 64u);
  ASSERT_EQ(detections.size(), 64u);
  size_t checked = 0, detected = 0, moving_frames = 0;
  for (const auto& frame : boxes) {
    const std::string name = frame["timestamp"].get<std::string>() + ".png";
    const cv::Mat mask = cv::imread((out / "mask" / name).string(), cv::IMREAD_UNCHANGED);
    const cv::Mat moving = cv::imread((out / "moving" / name).string(), cv::IMREAD_UNCHANGED);
    ASSERT_EQ(moving.type(), CV_8UC1);
    if (!frame["boxes"].empty() && cv::countNonZero(moving) > 0) ++moving_frames;
    for (const auto& box : frame["boxes"]) {
      EXPECT_EQ(box["class"], "person");
      const int id = box["instance"];
      const int visible = box["visible_pixels"];
      EXPECT_EQ(cv::countNonZero(mask == id), visible);
      if (visible == 0) continue;
      const auto vb = box["visible_box"], fb = box["full_box"];
      cv::Rect tight = cv::boundingRect(mask == id);
      // The tight box is the pixels' box, half a pixel out on every side; the full box contains it.
      EXPECT_DOUBLE_EQ(vb[0].get<double>(), tight.x - 0.5);
      EXPECT_DOUBLE_EQ(vb[2].get<double>(), tight.width);
      EXPECT_LE(fb[0].get<double>(), vb[0].get<double>());
      EXPECT_LE(fb[1].get<double>(), vb[1].get<double>());
      EXPECT_GE(fb[0].get<double>() + fb[2].get<double>(), vb[0].get<double>() + vb[2].get<double>());
      EXPECT_GE(fb[1].get<double>() + fb[3].get<double>(), vb[1].get<double>() + vb[3].get<double>());
      EXPECT_GT(box["visible_fraction"].get<double>(), 0.0);
      EXPECT_LE(box["visible_fraction"].get<double>(), 1.0);
      ++checked;
    }
  }
  for (const auto& frame : detections) detected += frame["detections"].size();
  EXPECT_EQ(ReadDetectionsJson(out / "detections.json").size(), 64u);  // the reader takes its own files
  EXPECT_GT(checked, 20u);
  EXPECT_GT(detected, 10u);
  EXPECT_GT(moving_frames, 20u);
}

TEST(RenderCli, OneAndTwoThreadsGiveByteIdenticalDatasets) {
  testing::TempDir dir;
  const std::vector<std::string> common = {"render", kScenes + "walking_halfsphere.yaml", "--frames", "4",
                                           "--size", "160x120", "-q"};
  auto run = [&](const std::string& name, const std::string& threads) {
    std::vector<std::string> args = common;
    args.insert(args.end(), {"-o", (dir.path() / name).string(), "--threads", threads});
    return RunDoe(args);
  };
  ASSERT_EQ(run("one", "1").exit_code, 0);
  ASSERT_EQ(run("two", "2").exit_code, 0);
  size_t compared = 0;
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir.path() / "one")) {
    if (!e.is_regular_file()) continue;
    const auto relative = std::filesystem::relative(e.path(), dir.path() / "one");
    ASSERT_EQ(Slurp(e.path()), Slurp(dir.path() / "two" / relative)) << relative;
    ++compared;
  }
  // Metadata files, and rgb, depth, mask and moving per frame (the sensor is clean: depth_gt.txt lists depth/).
  EXPECT_EQ(compared, 11u + 4u * 4u);
}

TEST(RenderCli, SensorProfileIsDeterministicAndOverridesTheScene) {
  testing::TempDir dir;
  auto run = [&](const std::string& name, const std::string& threads, const std::string& sensor) {
    return RunDoe({"render", kScenes + "walking_xyz_kinect.yaml", "--frames", "2", "--size", "160x120", "-q", "-o",
                   (dir.path() / name).string(), "--threads", threads, "--sensor", sensor});
  };
  ASSERT_EQ(run("one", "1", "full").exit_code, 0);
  ASSERT_EQ(run("two", "2", "full").exit_code, 0);
  size_t compared = 0;
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir.path() / "one")) {
    if (!e.is_regular_file()) continue;
    const auto relative = std::filesystem::relative(e.path(), dir.path() / "one");
    ASSERT_EQ(Slurp(e.path()), Slurp(dir.path() / "two" / relative)) << relative;
    ++compared;
  }
  EXPECT_EQ(compared, 11u + 2u * 5u);
  EXPECT_THAT(Slurp(dir.path() / "one" / "manifest.json"), HasSubstr("\"profile\": \"full\""));
  EXPECT_THAT(Slurp(dir.path() / "one" / "camera.yaml"), HasSubstr("Camera1.k1: 0.2624"));
  // The sensor's depth differs from the clean depth beside it; with --sensor clean the depth is the
  // clean depth, and depth_gt.txt lists depth/ instead of a copy.
  EXPECT_NE(Slurp(dir.path() / "one" / "depth" / "0.000000.png"), Slurp(dir.path() / "one" / "depth_gt" / "0.000000.png"));
  EXPECT_THAT(Slurp(dir.path() / "one" / "depth_gt.txt"), HasSubstr(" depth_gt/0.000000.png\n"));
  ASSERT_EQ(run("clean", "2", "clean").exit_code, 0);
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "clean" / "depth_gt"));
  const std::string clean_list = Slurp(dir.path() / "clean" / "depth_gt.txt");
  EXPECT_THAT(clean_list, HasSubstr("0.000000 depth/0.000000.png\n"));
  EXPECT_THAT(clean_list, HasSubstr("0.033333 depth/0.033333.png\n"));
  EXPECT_THAT(clean_list, Not(HasSubstr("depth_gt/")));
  const auto bad = run("bad", "2", "kinect_v2");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_THAT(bad.err, HasSubstr("unknown sensor profile 'kinect_v2' (known: clean, kinect_v1"));
}

TEST(RenderCli, SeedChangesTheOutputAndOverridesTheScene) {
  testing::TempDir dir;
  for (const char* seed : {"1", "2"})
    ASSERT_EQ(RunDoe({"render", kScenes + "office_static.yaml", "-o", (dir.path() / seed).string(), "--frames", "1",
                      "--size", "160x120", "--seed", seed, "-q"})
                  .exit_code,
              0);
  EXPECT_NE(Slurp(dir.path() / "1" / "rgb" / "0.000000.png"), Slurp(dir.path() / "2" / "rgb" / "0.000000.png"));
  EXPECT_THAT(Slurp(dir.path() / "2" / "manifest.json"), HasSubstr("\"seed\": 2"));
}

class RenderCliBadInput : public ::testing::Test {
 protected:
  std::string Scene(const std::string& text) {
    const auto p = dir_.path() / "scene.yaml";
    std::ofstream(p) << text;
    return p.string();
  }
  // Runs doe render into dir/out and checks the failure: exit 2, message, nothing left behind.
  void ExpectFailure(const std::vector<std::string>& extra, const std::string& message) {
    std::vector<std::string> args = {"render"};
    args.insert(args.end(), extra.begin(), extra.end());
    args.insert(args.end(), {"-q"});
    const auto r = RunDoe(args);
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_THAT(r.err, HasSubstr(message));
    for (const auto& e : std::filesystem::directory_iterator(dir_.path()))
      EXPECT_TRUE(e.path().filename() == "scene.yaml" || e.path().filename() == "keep") << e.path();
  }
  std::string Out() const { return (dir_.path() / "out").string(); }
  testing::TempDir dir_;
};

TEST_F(RenderCliBadInput, MalformedSceneNamesTheLine) {
  ExpectFailure({Scene("name: x\nfsp: 30\n"), "-o", Out()}, "scene.yaml:2:1: unknown key 'fsp' (did you mean 'fps'?)");
  ExpectFailure({Scene("name: [unclosed\n"), "-o", Out()}, "YAML syntax error");
  ExpectFailure({Scene("camera: {fx: 0}\n"), "-o", Out()}, "camera.fx: expected a number in [1, 1e+05], got 0");
  ExpectFailure({Scene("frames: 0\n"), "-o", Out()}, "frames: expected a whole number in [1, 1000000]");
}

TEST_F(RenderCliBadInput, MissingFilesAreNamed) {
  ExpectFailure({(dir_.path() / "absent.yaml").string(), "-o", Out()}, "absent.yaml: no such file");
  ExpectFailure({Scene("frames: 2\nworld:\n  objects:\n    - {shape: mesh, mesh: nothere.obj}\n"), "-o", Out()},
                "nothere.obj");
  ExpectFailure({Scene("frames: 2\nworld:\n  objects:\n    - {shape: box, texture: {file: nothere.png}}\n"), "-o", Out()},
                "scene.yaml:4:29: texture file");
  std::ofstream(dir_.path() / "keep") << "1 0 0 0 0 0 0 1\n";
  ExpectFailure({Scene("frames: 2\nmotion: {type: replay, file: keep}\n"), "-o", Out()}, "keep");
}

TEST_F(RenderCliBadInput, BadPeopleModels) {
  const std::string walk = ", action: walk, path: [[0, -1], [1, -1]]}\n";
  ExpectFailure({Scene("frames: 2\npeople:\n  - {model: nobody.glb" + walk), "-o", Out()}, "nobody.glb");
  ExpectFailure({Scene("frames: 2\npeople:\n  - {model: /usr/share/assimp/models/OBJ/box.obj" + walk), "-o", Out()},
                "has no skin");
  const std::string x = "/usr/share/assimp/models/X/BCN_Epileptic.X";
  if (std::filesystem::exists(x)) {
    ExpectFailure({Scene("frames: 2\npeople:\n  - {model: " + x + ", clip: dance" + walk), "-o", Out()},
                  "Epileptisch");  // the unknown clip's message lists the available ones
  }
  ExpectFailure({Scene("frames: 2\npeople:\n  - {action: walk, path: [[0, 0]]}\n"), "-o", Out()},
                "at least 2 floor points");
}

TEST_F(RenderCliBadInput, FlagsOutOfRangeAndExistingOutput) {
  const std::string scene = Scene("frames: 2\n");
  ExpectFailure({scene, "-o", Out(), "--frames", "0"}, "--frames");
  ExpectFailure({scene, "-o", Out(), "--size", "100000x10"}, "--size");
  ExpectFailure({scene, "-o", Out(), "--size", "big"}, "--size");
  ExpectFailure({scene, "-o", Out(), "--backend", "vulkan"}, "--backend");
  std::filesystem::create_directories(dir_.path() / "keep_dir");
  const auto r = RunDoe({"render", scene, "-o", (dir_.path() / "keep_dir").string(), "-q"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("exists (use --force to replace it)"));
  std::filesystem::remove_all(dir_.path() / "keep_dir");
}

}  // namespace
}  // namespace doe
