#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/error.h"
#include "core/text.h"
#include "sim/scene/scene.h"

namespace doe::sim {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

std::string ErrorOf(const std::string& text) {
  try {
    ParseSceneText(text, "scene.yaml", "/base");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(SceneParser, DefaultsAreTumFr3At30Hz) {
  const SceneDescription s = ParseSceneText("name: x\n", "scene.yaml", "/base");
  EXPECT_EQ(s.name, "x");
  EXPECT_DOUBLE_EQ(s.camera.fx, 535.4);
  EXPECT_DOUBLE_EQ(s.camera.cy, 247.6);
  EXPECT_EQ(s.camera.width, 640);
  EXPECT_DOUBLE_EQ(s.fps, 30.0);
  EXPECT_TRUE(s.office.enabled);
  EXPECT_EQ(s.motion.type, MotionType::kStatic);
  EXPECT_EQ(s.lights.size(), 2u);
}

TEST(SceneParser, FullScene) {
  const SceneDescription s = ParseSceneText(R"(
name: office_xyz
seed: 7
fps: 15
duration: 4
camera: {preset: fr1, width: 320, height: 240}
world:
  office: {width: 7, desks: 3}
  objects:
    - {name: crate, shape: box, size: [0.4, 0.5, 0.6], position: [1, 2, 0.3], texture: cardboard}
    - {shape: mesh, mesh: models/statue.obj, scale: 0.5, texture: {file: tex.png, world_size: 0.25}}
    - {shape: cylinder, radius: 0.1, height: 1.0, texture: {color: [1, 0, 0]}}
lighting:
  ambient: 0.2
  lights:
    - {type: point, position: [0, 0, 2], color: [0.5, 0.5, 0.4], shadows: false}
motion: {type: xyz, eye: [0, -2, 1.2], look_at: [0, 1, 1], amplitude: [0.3, 0.1, 0.2], period: 8}
render: {supersample: 2, shadows: true}
output: {start_time: 1000, png_compression: 3}
)",
                                            "scene.yaml", "/base");
  EXPECT_EQ(s.seed, 7u);
  EXPECT_EQ(s.frames, 60);
  EXPECT_EQ(s.camera.width, 320);
  EXPECT_NEAR(s.camera.fx, 517.3 / 2, 1e-9);  // the fr1 preset scaled to the image size
  EXPECT_DOUBLE_EQ(s.office.width, 7.0);
  EXPECT_EQ(s.office.desks, 3);
  ASSERT_EQ(s.objects.size(), 3u);
  EXPECT_EQ(s.objects[0].name, "crate");
  EXPECT_EQ(s.objects[0].texture.procedural, "cardboard");
  EXPECT_EQ(s.objects[1].mesh_file, "/base/models/statue.obj");
  EXPECT_EQ(s.objects[1].texture.file, "/base/tex.png");
  EXPECT_DOUBLE_EQ(s.objects[1].texture.world_size, 0.25);
  EXPECT_EQ(s.objects[2].texture.kind, TextureDesc::Kind::kColor);
  EXPECT_DOUBLE_EQ(s.objects[2].size.z(), 1.0);
  ASSERT_EQ(s.lights.size(), 1u);
  EXPECT_EQ(s.lights[0].type, LightDesc::Type::kPoint);
  EXPECT_FLOAT_EQ(s.ambient.x(), 0.2f);
  EXPECT_EQ(MotionTypeName(s.motion.type), "xyz");
  EXPECT_DOUBLE_EQ(s.motion.amplitude_m.x(), 0.3);
  EXPECT_EQ(s.render.supersample, 2);
  EXPECT_DOUBLE_EQ(s.output.start_time, 1000.0);
}

TEST(SceneParser, UnknownKeyPointsAtLineAndSuggests) {
  EXPECT_THAT(ErrorOf("name: x\nfsp: 30\n"), HasSubstr("scene.yaml:2:1: unknown key 'fsp' (did you mean 'fps'?)"));
  EXPECT_THAT(ErrorOf("camera:\n  fx: 500\n  widht: 10\n"),
              HasSubstr("scene.yaml:3:3: unknown key 'widht' in camera (did you mean 'width'?)"));
  // A key valid for one motion type is unknown for another.
  EXPECT_THAT(ErrorOf("motion: {type: xyz, radius: 0.5}\n"), HasSubstr("unknown key 'radius' in motion"));
}

TEST(SceneParser, WrongTypesAndRangesSayWhatWasExpected) {
  EXPECT_THAT(ErrorOf("fps: fast\n"), HasSubstr("scene.yaml:1:6: fps: expected a number, got 'fast'"));
  EXPECT_THAT(ErrorOf("frames: 0\n"), HasSubstr("scene.yaml:1:9: frames: expected a whole number in [1, 1000000]"));
  EXPECT_THAT(ErrorOf("frames: 1000000000\n"), HasSubstr("frames: expected a whole number in [1, 1000000]"));
  EXPECT_THAT(ErrorOf("camera: {fx: -5}\n"), HasSubstr("camera.fx: expected a number in [1, 1e+05], got -5"));
  EXPECT_THAT(ErrorOf("camera: {width: 100000}\n"), HasSubstr("camera.width"));
  EXPECT_THAT(ErrorOf("motion: {type: spiral}\n"), HasSubstr("expected one of static, xyz, rpy"));
  EXPECT_THAT(ErrorOf("world: {objects: [{shape: box, size: [1, 2]}]}\n"), HasSubstr("expected a list of 3 numbers"));
  EXPECT_THAT(ErrorOf("world: {objects: [{texture: marble}]}\n"), HasSubstr("unknown procedural texture 'marble'"));
  EXPECT_THAT(ErrorOf("frames: 10\nduration: 2\n"), HasSubstr("either 'frames' or 'duration'"));
  EXPECT_THAT(ErrorOf("render: {shadows: maybe}\n"), HasSubstr("expected true or false"));
}

// Found by a property test: the parser took office sizes the builder then refused, without a line
// ("world.office: office width = 3: must be in [4, 30]"). The parser now checks the builder's ranges.
TEST(SceneParser, OfficeRangesAreTheBuildersAndNameTheLine) {
  EXPECT_THAT(ErrorOf("world:\n  office: {width: 3}\n"),
              HasSubstr("scene.yaml:2:19: world.office.width: expected a number in [4, 30], got 3"));
  EXPECT_THAT(ErrorOf("world: {office: {depth: 31}}\n"), HasSubstr("world.office.depth: expected a number in [4, 30]"));
  EXPECT_THAT(ErrorOf("world: {office: {height: 2}}\n"), HasSubstr("world.office.height: expected a number in [2.3, 6]"));
  EXPECT_THAT(ErrorOf("world: {office: {desks: 7}}\n"), HasSubstr("world.office.desks: expected a whole number in [0, 6]"));
  EXPECT_THAT(ErrorOf("world: {office: {detail: 0.1}}\n"), HasSubstr("world.office.detail: expected a number in [0.25, 4]"));
  EXPECT_EQ(ErrorOf("world: {office: {width: 4, depth: 30, height: 6, desks: 0, detail: 0.25}}\n"), "");
  EXPECT_EQ(ErrorOf("world: {office: {width: 30, depth: 30, height: 6, desks: 6, detail: 0.25}}\n"), "");
}

TEST(SceneParser, SyntaxErrorsAndEmptyFiles) {
  EXPECT_THAT(ErrorOf("name: [unclosed\n"), HasSubstr("scene.yaml:"));
  EXPECT_THAT(ErrorOf("name: [unclosed\n"), HasSubstr("YAML syntax error"));
  EXPECT_THAT(ErrorOf(""), HasSubstr("empty"));
  EXPECT_THAT(ErrorOf("- a\n- b\n"), HasSubstr("expected a mapping"));
}

// yaml-cpp recurses per nesting level (Debian's 0.7 stops at its own depth limit with the message
// "bad file"); doe refuses deep nesting first, naming where it goes too deep.
TEST(SceneParser, DeepNestingIsRefusedWithItsPosition) {
  EXPECT_THAT(ErrorOf("name: " + std::string(100000, '[')), HasSubstr("scene.yaml:1:70: nested more than 64 levels deep"));
  EXPECT_THAT(ErrorOf("a: " + std::string(5000, '{')), HasSubstr("nested more than 64 levels deep"));
  std::string dashes;
  for (int i = 0; i < 3000; ++i) dashes += "- ";
  EXPECT_THAT(ErrorOf("a:\n  " + dashes + "x\n"), HasSubstr("scene.yaml:2:"));
  std::string indented;
  for (int i = 0; i < 80; ++i) indented += std::string(static_cast<size_t>(i), ' ') + "k" + std::to_string(i) + ":\n";
  EXPECT_THAT(ErrorOf(indented), HasSubstr("scene.yaml:65:65: nested more than 64 levels deep"));
  // Brackets in quotes and comments are not nesting; 64 levels are allowed.
  EXPECT_THAT(ErrorOf("name: '" + std::string(100, '[') + "' # " + std::string(100, '{') + "\n"), Not(HasSubstr("nested")));
  EXPECT_THAT(ErrorOf("name: \"\\\"" + std::string(100, '[') + "\"\n"), Not(HasSubstr("nested")));
  EXPECT_THAT(ErrorOf("x: " + std::string(63, '[') + std::string(63, ']') + "\n"), HasSubstr("unknown key 'x'"));
}

TEST(SceneParser, WaypointsAndReplay) {
  const SceneDescription s = ParseSceneText(
      "motion:\n  type: waypoints\n  waypoints:\n    - {time: 0, eye: [0, 0, 1], look_at: [0, 1, 1]}\n"
      "    - {time: 2, eye: [1, 0, 1], look_at: [0, 1, 1]}\n",
      "scene.yaml", "/base");
  EXPECT_EQ(s.motion.waypoints.size(), 2u);
  EXPECT_THAT(ErrorOf("motion:\n  type: waypoints\n  waypoints:\n    - {time: 0, eye: [0, 0, 1], look_at: [0, 1, 1]}\n"),
              HasSubstr("at least 2 waypoints"));
  EXPECT_THAT(ErrorOf("motion:\n  type: waypoints\n  waypoints:\n    - {time: 1, eye: [0, 0, 1], look_at: [0, 1, 1]}\n"
                      "    - {time: 1, eye: [1, 0, 1], look_at: [0, 1, 1]}\n"),
              HasSubstr("times must increase"));
  EXPECT_EQ(ParseSceneText("motion: {type: replay, file: gt.txt}\n", "s", "/b").motion.replay_file, "/b/gt.txt");
  EXPECT_THAT(ErrorOf("motion: {type: replay}\n"), HasSubstr("missing key 'file'"));
}

}  // namespace
}  // namespace doe::sim

namespace doe::sim {
namespace {

TEST(SceneParser, PeopleMoversGroundTruthAndDetector) {
  const SceneDescription s = ParseSceneText(R"(
people:
  - {name: walker, action: walk, path: [[-2, -1], [2, -1], [2, 1]], speed: 1.1, stride: 1.3, height: 1.8}
  - {name: sitter, action: sit, position: [0.5, 1.2, 0], yaw_deg: -90, gesture: 0.5}
  - {name: cesium, model: CesiumMan.glb, clip: walk, rotation_deg: [90, 0, 0], action: walk,
     path: [[0, 0], [1, 0]], loop: false}
movers:
  - {shape: box, size: [0.4, 0.4, 0.4], texture: cardboard, path: [[1, 1], [1, -1]], speed: 0.3}
ground_truth: {moving_threshold: 0.005}
detector: {profile: perfect, seed: 4}
)",
                                            "scene.yaml", "/base");
  ASSERT_EQ(s.people.size(), 3u);
  EXPECT_EQ(s.people[0].path.points.size(), 3u);
  EXPECT_DOUBLE_EQ(s.people[0].path.speed, 1.1);
  EXPECT_DOUBLE_EQ(s.people[0].stride, 1.3);
  EXPECT_EQ(s.people[1].action, PersonAction::kSit);
  EXPECT_EQ(PersonActionName(s.people[1].action), "sit");
  EXPECT_TRUE(s.people[0].procedural());
  EXPECT_DOUBLE_EQ(s.people[1].position.y(), 1.2);
  EXPECT_DOUBLE_EQ(s.people[1].gesture, 0.5);
  EXPECT_EQ(s.people[2].model_file, "/base/CesiumMan.glb");
  EXPECT_FALSE(s.people[2].procedural());
  EXPECT_FALSE(s.people[2].path.loop);
  ASSERT_EQ(s.movers.size(), 1u);
  EXPECT_EQ(s.movers[0].object.name, "mover_1");
  EXPECT_DOUBLE_EQ(s.movers[0].path.speed, 0.3);
  EXPECT_DOUBLE_EQ(s.ground_truth.moving_threshold, 0.005);
  EXPECT_EQ(s.detector.profile, "perfect");
  EXPECT_EQ(s.detector.seed, 4u);
}

TEST(SceneWarnings, PeopleInsideWallsAreWarnedNotRefused) {
  const SceneDescription s = ParseSceneText(
      "people:\n  - {name: ghost, action: sit, position: [2.95, 0, 0]}\n"
      "  - {name: fine, action: walk, path: [[0, 0], [1, 0]]}\n"
      "movers:\n  - {path: [[0, 0], [0, 9]]}\n",
      "scene.yaml", "/base");
  const auto warnings = SceneWarnings(s);
  ASSERT_EQ(warnings.size(), 2u);
  EXPECT_THAT(warnings[0], HasSubstr("scene.yaml:2:5: person 'ghost' at [2.95, 0.00] is inside or beyond a wall"));
  EXPECT_THAT(warnings[1], HasSubstr("mover 'mover_1' at [0.00, 9.00]"));
}

TEST(SceneParser, PeopleErrors) {
  EXPECT_THAT(ErrorOf("people: [{action: walk, path: [[0, 0]]}]\n"), HasSubstr("at least 2 floor points"));
  EXPECT_THAT(ErrorOf("people: [{action: sit}]\n"), HasSubstr("missing key 'position'"));
  EXPECT_THAT(ErrorOf("people: [{action: dance, position: [0, 0, 0]}]\n"), HasSubstr("expected one of walk, stand, sit"));
  EXPECT_THAT(ErrorOf("people: [{action: sit, position: [0, 0, 0], speed: 3}]\n"), HasSubstr("unknown key 'speed'"));
  EXPECT_THAT(ErrorOf("detector: {profile: yolo-v9}\n"), HasSubstr("expected one of yolo-tiny, perfect"));
}

}  // namespace
}  // namespace doe::sim
