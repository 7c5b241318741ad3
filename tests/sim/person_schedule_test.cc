// People whose action changes during the sequence (sim/people/person_schedule.h): standing before a
// walk, stopping after a walk walked once, standing up from a seat and walking away, and pushing an
// object that moves exactly while its pusher does.
#include <cmath>
#include <numbers>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/error.h"
#include "sim/dataset/world_builder.h"
#include "sim/people/person_schedule.h"
#include "sim/render/embree_renderer.h"
#include "sim/scene/scene.h"

namespace doe::sim {
namespace {

using ::testing::HasSubstr;

PersonDesc OnlyPerson(const std::string& yaml) {
  const SceneDescription s = ParseSceneText("people:\n  - " + yaml + "\n", "scene.yaml", "/base");
  EXPECT_EQ(s.people.size(), 1u);
  return s.people.at(0);
}

std::string ErrorOf(const std::string& text) {
  try {
    ParseSceneText(text, "scene.yaml", "/base");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

Eigen::Vector2d FloorAt(const PersonPhase& p) { return p.world_from_person.translation().head<2>(); }

double HeadingOf(const PersonPhase& p) {
  const Eigen::Vector3d x = p.world_from_person.linear().col(0);
  return std::atan2(x.y(), x.x());
}

TEST(PersonSchedule, StandsUntilBeginThenWalksOnceAndStopsAtTheEnd) {
  const PersonDesc desc = OnlyPerson("{action: walk, path: [[0, 0], [4, 0], [4, 2]], loop: false, speed: 1.0, begin: 2, once: true}");
  const PersonSchedule schedule(desc);
  EXPECT_DOUBLE_EQ(schedule.walk_start(), 2.0);
  // 6 m at 1 m/s, plus half a ramp to start and half a ramp to stop.
  EXPECT_NEAR(schedule.walk_end(), 2.0 + 6.0 + PersonSchedule::kRamp, 1e-12);
  for (double t : {0.0, 1.0, 1.999}) {
    const PersonPhase p = schedule.At(t);
    EXPECT_EQ(p.walk, 0.0) << t;
    EXPECT_NEAR(FloorAt(p).norm(), 0.0, 1e-12) << t;
    EXPECT_NEAR(HeadingOf(p), 0.0, 1e-9) << t;
  }
  // At full speed in the middle: 1 m/s along +x, walking motion alone.
  const PersonPhase a = schedule.At(4.0), b = schedule.At(4.1);
  EXPECT_EQ(a.walk, 1.0);
  EXPECT_NEAR((FloorAt(b) - FloorAt(a)).norm() / 0.1, 1.0, 1e-9);
  // After the end it stands at the far end, facing along the last stretch (+y), and stays there.
  for (double t : {schedule.walk_end(), schedule.walk_end() + 5.0, 100.0}) {
    const PersonPhase p = schedule.At(t);
    EXPECT_EQ(p.walk, 0.0) << t;
    EXPECT_NEAR((FloorAt(p) - Eigen::Vector2d(4, 2)).norm(), 0.0, 1e-9) << t;
    EXPECT_NEAR(HeadingOf(p), std::numbers::pi / 2, 1e-6) << t;
    EXPECT_NEAR(p.walked, 6.0, 1e-9) << t;
  }
}

TEST(PersonSchedule, SpeedRampsWithoutJumps) {
  const PersonDesc desc = OnlyPerson("{action: walk, path: [[0, 0], [3, 0]], loop: false, speed: 1.2, begin: 1, once: true}");
  const PersonSchedule schedule(desc);
  const double dt = 1e-3;
  double previous = schedule.At(0).walked;
  for (double t = dt; t < 6.0; t += dt) {
    const PersonPhase p = schedule.At(t);
    const double step = p.walked - previous;
    ASSERT_GE(step, -1e-12) << t;
    // Never faster than the walking speed, and the weight of the gait is the speed's share.
    ASSERT_LE(step, 1.2 * dt * (1 + 1e-9)) << t;
    ASSERT_NEAR(step / dt, 1.2 * 0.5 * (p.walk + schedule.At(t - dt).walk), 0.02) << t;
    previous = p.walked;
  }
}

TEST(PersonSchedule, SitsStandsUpTurnsAndWalksAwayFromTheSeat) {
  const PersonDesc desc = OnlyPerson(
      "{action: sit, position: [1, 1, 0], yaw_deg: 90, stand_up: 3, path: [[1, 0], [3, 0]], loop: false, once: true, speed: 0.8}");
  ASSERT_TRUE(desc.stand_up.has_value());
  ASSERT_EQ(desc.path.points.size(), 3u);  // the seat first
  EXPECT_EQ(desc.path.points.front(), Eigen::Vector2d(1, 1));
  const PersonSchedule schedule(desc);
  EXPECT_NEAR(schedule.walk_start(), 3.0 + PersonSchedule::kStandUp + PersonSchedule::kTurn, 1e-12);
  const PersonPhase seated = schedule.At(2.9);
  EXPECT_EQ(seated.sit, 1.0);
  EXPECT_NEAR(HeadingOf(seated), std::numbers::pi / 2, 1e-9);
  const PersonPhase rising = schedule.At(3.0 + 0.5 * PersonSchedule::kStandUp);
  EXPECT_GT(rising.sit, 0.0);
  EXPECT_LT(rising.sit, 1.0);
  EXPECT_EQ(rising.walk, 0.0);
  // Standing at the seat, turned towards the path (-y) just before the walk begins.
  const PersonPhase turned = schedule.At(schedule.walk_start() - 1e-6);
  EXPECT_EQ(turned.sit, 0.0);
  EXPECT_NEAR((FloorAt(turned) - Eigen::Vector2d(1, 1)).norm(), 0.0, 1e-9);
  EXPECT_NEAR(HeadingOf(turned), -std::numbers::pi / 2, 1e-3);
  // The turn is smooth: no step of more than a few degrees per millisecond.
  for (double t = 3.0; t < schedule.walk_start() + 1.0; t += 1e-3)
    ASSERT_LT(std::abs(std::remainder(HeadingOf(schedule.At(t + 1e-3)) - HeadingOf(schedule.At(t)), 2 * std::numbers::pi)), 0.01) << t;
  const PersonPhase gone = schedule.At(60.0);
  EXPECT_NEAR((FloorAt(gone) - Eigen::Vector2d(3, 0)).norm(), 0.0, 1e-9);
}

TEST(PersonSchedule, ParserRejectsWhatCannotHappen) {
  EXPECT_THAT(ErrorOf("people: [{action: walk, path: [[0, 0], [1, 0]], push: {shape: box}}]\n"),
              HasSubstr("people[0].push.position: required"));
  EXPECT_THAT(ErrorOf("people: [{action: stand, position: [0, 0, 0], stand_up: 2}]\n"),
              HasSubstr("people[0].stand_up: only a seated person stands up"));
  EXPECT_THAT(ErrorOf("people: [{action: sit, position: [0, 0, 0], begin: 2}]\n"),
              HasSubstr("begin and push are for a walking person"));
  EXPECT_THAT(ErrorOf("people: [{action: stand, position: [0, 0, 0], once: true}]\n"), HasSubstr("people[0].once"));
  EXPECT_THAT(ErrorOf("people: [{model: man.glb, action: walk, path: [[0, 0], [1, 0]], begin: 1}]\n"),
              HasSubstr("need the procedural humanoid"));
  EXPECT_THAT(ErrorOf("people: [{action: sit, position: [0, 0, 0], stand_up: 2}]\n"), HasSubstr("people[0].path"));
  EXPECT_THAT(ErrorOf("people: [{action: walk, path: [[0, 0], [1, 0]], begin: -1}]\n"), HasSubstr("begin"));
}

// A trolley pushed by a person who starts at 1 s, seen from 2.5 m: it is movable in the world, does not
// move (no moving pixel) while its pusher stands, moves while they walk, and keeps its place in the
// pusher's frame.
TEST(PersonSchedule, PushedObjectMovesOnlyWhileItsPusherWalks) {
  SceneDescription scene = ParseSceneText(R"(
world: {office: false, objects: [{shape: box, size: [8, 8, 0.01], position: [0, 0, -0.01], texture: checker}]}
people:
  - {name: pusher, action: walk, path: [[-1.5, 0], [1.5, 0]], loop: false, once: true, begin: 1, speed: 0.8,
     push: {name: trolley, class: trolley, shape: box, size: [0.8, 0.5, 0.9], texture: cardboard, position: [0.8, 0, 0.1]}}
motion: {type: static, eye: [0, -2.5, 1.2], look_at: [0, 0, 0.6], jitter: 0, jitter_deg: 0}
)",
                                          "scene.yaml", "/base");
  scene.camera = scene.camera.Resized(160, 120);
  std::vector<std::unique_ptr<Actor>> actors;
  const World world = BuildWorld(scene, &actors);
  ASSERT_EQ(actors.size(), 2u);
  const Object* trolley = nullptr;
  for (const Object& o : world.objects)
    if (o.name == "trolley") trolley = &o;
  ASSERT_NE(trolley, nullptr);
  EXPECT_TRUE(trolley->movable);
  EXPECT_TRUE(trolley->dynamic);
  EXPECT_EQ(trolley->class_name, "trolley");
  for (const Object& o : world.objects) EXPECT_EQ(o.movable, &o == trolley) << o.name;

  const auto renderer = MakeEmbreeRenderer(world);
  const Pose eye = BuildCameraMotion(scene)->WorldFromCamera(0);
  const double dt = 1.0 / 30;
  auto moving_trolley_pixels = [&](double t, int* seen) {
    for (const auto& a : actors) a->Stage(t - dt, renderer.get());
    renderer->AdvanceFrame();
    for (const auto& a : actors) a->Stage(t, renderer.get());
    renderer->AdvanceFrame();
    RenderedFrame frame;
    renderer->Render(scene.camera, eye, &frame);
    int moving = 0;
    *seen = 0;
    for (int v = 0; v < frame.instance.rows; ++v)
      for (int u = 0; u < frame.instance.cols; ++u) {
        if (frame.instance(v, u) != trolley->instance_id) continue;
        ++*seen;
        const cv::Vec3f d = frame.displacement(v, u);
        moving += std::sqrt(d.dot(d)) > scene.ground_truth.moving_threshold;
      }
    return moving;
  };
  int seen = 0;
  EXPECT_EQ(moving_trolley_pixels(0.5, &seen), 0);
  EXPECT_GT(seen, 100);
  EXPECT_GT(moving_trolley_pixels(2.5, &seen), 0.9 * seen);
  EXPECT_GT(seen, 100);

  // Its place in the pusher's frame is fixed.
  const PersonSchedule schedule(scene.people[0]);
  for (double t : {0.0, 1.2, 3.0}) {
    const Pose person = schedule.At(t).world_from_person;
    const Eigen::Vector3d ahead = person * Eigen::Vector3d(0.8, 0, 0.1);
    EXPECT_NEAR(ahead.y(), 0.0, 1e-9);
    EXPECT_NEAR(ahead.x(), -1.5 + 0.8 + schedule.At(t).walked, 1e-9) << t;
  }
}

}  // namespace
}  // namespace doe::sim
