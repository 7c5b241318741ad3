// Properties of the simulator on generated worlds (tests/property/scene_generator.h): rooms of any size
// with desks, boxes and cylinders, walking, standing and sitting people, a pushed box, any light, a
// small camera anywhere in the room looking anywhere. A failing world is written as a scene file with
// the `doe render` command that renders it, under build/property-failures/<test>/.
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include <opencv2/imgproc.hpp>
#include <tbb/global_control.h>

#include "core/camera.h"
#include "core/error.h"
#include "sim/dataset/camera_motion.h"
#include "sim/dataset/render_dataset.h"
#include "sim/dataset/world_builder.h"
#include "sim/render/embree_renderer.h"
#include "sim/render/make_renderer.h"
#if DOE_HAVE_OSMESA
#include "sim/render/osmesa_renderer.h"
#endif
#include "sim/scene/scene.h"
#include "tests/property/generated_world.h"

namespace doe::property {
namespace {

// Pixels of one view seen again in another: for every pixel of `a` with a surface, its 3D point
// projected into `b`; mutually visible when b's depth around the projection (the 2 x 2 pixels about it)
// does not lie in front of the point. Agreeing when the point's depth is within 1 cm + 1 % of b's
// depth at the nearest pixel, or between the depths of those 2 x 2 pixels (a surface seen at a grazing
// angle changes depth faster than a pixel).
struct Reprojection {
  long visible = 0, agree = 0;
  double Fraction() const { return visible ? static_cast<double>(agree) / static_cast<double>(visible) : 1.0; }
};

Reprojection Reproject(const PinholeCamera& camera, const Pose& a, const cv::Mat1f& da, const Pose& b,
                       const cv::Mat1f& db) {
  Reprojection r;
  const Pose b_from_a = b.inverse() * a;
  for (int v = 0; v < camera.height; ++v)
    for (int u = 0; u < camera.width; ++u) {
      const double z = da(v, u);
      if (z <= 0) continue;
      const Eigen::Vector3d p = b_from_a * camera.BackProject({u, v}, z);
      const auto px = camera.ProjectIfVisible(p);
      if (!px) continue;
      const int u0 = static_cast<int>(std::floor(px->x())), v0 = static_cast<int>(std::floor(px->y()));
      if (u0 < 0 || v0 < 0 || u0 + 1 >= camera.width || v0 + 1 >= camera.height) continue;
      double lo = 1e9, hi = 0;
      bool holes = false;
      for (int dv = 0; dv < 2; ++dv)
        for (int du = 0; du < 2; ++du) {
          const double zb = db(v0 + dv, u0 + du);
          holes = holes || zb <= 0;
          lo = std::min(lo, zb), hi = std::max(hi, zb);
        }
      const double tolerance = 0.01 + 0.01 * p.z();
      if (holes || p.z() > hi + tolerance) continue;  // occluded in b, or at its edge of nothing
      ++r.visible;
      const double nearest = db(static_cast<int>(std::lround(px->y())), static_cast<int>(std::lround(px->x())));
      if (std::abs(p.z() - nearest) <= tolerance || (p.z() >= lo - tolerance && p.z() <= hi + tolerance)) ++r.agree;
    }
  return r;
}

// Static geometry is where it was: the depth of one view, re-projected into a second view nearby,
// matches that view's depth on at least 99 % of the pixels both see (Embree or OSMesa, either at
// random; the world frozen at t = 0).
DOE_PROPERTY(RenderProperty, StaticPixelsReprojectBetweenTwoViews, 12, ()) {
  GeneratedScene g = *Scene({3, 2, 1, false});
  const Eigen::Vector3d step = *Vector(0.3), turn = *Vector(0.5);
#if DOE_HAVE_OSMESA
  const bool osmesa = *rc::gen::arbitrary<bool>();
#else
  const bool osmesa = false;
#endif
  if (osmesa) g.pinhole = true;  // the OSMesa backend renders pinhole cameras only
  RC_TAG(osmesa ? "osmesa" : "embree");
  StagedWorld w = Build(g);
#if DOE_HAVE_OSMESA
  const auto renderer = osmesa ? sim::MakeOsmesaRenderer(w.world) : sim::MakeEmbreeRenderer(w.world);
#else
  const auto renderer = sim::MakeEmbreeRenderer(w.world);
#endif
  Stage(w, *renderer, 0.0);
  const PinholeCamera camera = w.scene.camera;
  const Pose a = w.motion->WorldFromCamera(0.0);
  Pose b;
  try {
    b = sim::LookAt(g.eye + step, g.look_at + turn);
  } catch (const InputError&) {
    RC_DISCARD("the second view looks straight up or down");
  }
  sim::RenderedFrame fa, fb;
  renderer->Render(camera, a, &fa);
  renderer->Render(camera, b, &fb);
  const Reprojection ab = Reproject(camera, a, fa.depth, b, fb.depth);
  RC_TAG(ab.visible > camera.width * camera.height / 4 ? "mostly overlapping views" : "little overlap");
  if (ab.Fraction() < 0.99) {
    std::ostringstream m;
    m << "re-projected depth agrees on " << ab.agree << " of " << ab.visible << " mutually visible pixels ("
      << ab.Fraction() << "); second view: eye " << (g.eye + step).transpose() << ", look_at "
      << (g.look_at + turn).transpose();
    FailWith(g, m.str(), osmesa ? "# with render: {backend: osmesa} in the scene file\n" : "");
  }
}

// Embree (ray casting) and OSMesa (rasterisation) see the same world: away from depth edges, depth
// within 1 mm + 0.1 % and the same instance id on at least 99 % of the pixels (the agreement the
// README reports for the office, as a property of any world; people and movers staged at t = 0.5).
DOE_PROPERTY(RenderProperty, EmbreeAndOsmesaAgree, 12, ()) {
#if !DOE_HAVE_OSMESA
  RC_DISCARD("this build has no OSMesa backend");
#else
  GeneratedScene g = *Scene();
  g.image_width = std::max(g.image_width, 160), g.image_height = std::max(g.image_height, 120);
  g.pinhole = true;  // the OSMesa backend renders pinhole cameras only
  StagedWorld w = Build(g);
  const auto rt = sim::MakeEmbreeRenderer(w.world);
  const auto gl = sim::MakeOsmesaRenderer(w.world);
  Stage(w, *rt, 0.5);
  Stage(w, *gl, 0.5);
  const PinholeCamera camera = w.scene.camera;
  const Pose pose = w.motion->WorldFromCamera(0.5);
  sim::RenderedFrame a, b;
  rt->Render(camera, pose, &a);
  gl->Render(camera, pose, &b);
  // Depth edges (jumps of 1 cm + 1 % between 4-neighbours, or surface / nothing) in either image,
  // widened by 2 px: the backends may put an edge a pixel apart.
  cv::Mat edges = cv::Mat::zeros(a.depth.size(), CV_8UC1);
  for (const cv::Mat1f* d : {&a.depth, &b.depth})
    for (int y = 0; y < d->rows; ++y)
      for (int x = 0; x < d->cols; ++x)
        for (const auto& [dx, dy] : {std::pair{1, 0}, std::pair{0, 1}}) {
          if (x + dx >= d->cols || y + dy >= d->rows) continue;
          const float z = (*d)(y, x), n = (*d)(y + dy, x + dx);
          if ((z <= 0) != (n <= 0) || std::abs(z - n) > 0.01f + 0.01f * std::max(z, n))
            edges.at<uint8_t>(y, x) = edges.at<uint8_t>(y + dy, x + dx) = 255;
        }
  cv::dilate(edges, edges, cv::getStructuringElement(cv::MORPH_RECT, {5, 5}));
  long total = 0, depth_ok = 0, id_ok = 0;
  for (int y = 0; y < a.depth.rows; ++y)
    for (int x = 0; x < a.depth.cols; ++x) {
      if (edges.at<uint8_t>(y, x)) continue;
      ++total;
      const double z = a.depth(y, x);
      depth_ok += std::abs(b.depth(y, x) - z) <= 0.001 + 0.001 * z;
      id_ok += a.instance(y, x) == b.instance(y, x);
    }
  RC_PRE(total > 0);
  const double depth = static_cast<double>(depth_ok) / total, ids = static_cast<double>(id_ok) / total;
  if (depth < 0.99 || ids < 0.99) {
    std::ostringstream m;
    m << "Embree and OSMesa agree on depth at " << depth << " and on instance ids at " << ids << " of " << total
      << " pixels away from depth edges (t = 0.5 s)";
    FailWith(g, m.str(), "# and again with render: {backend: osmesa} in the scene file; compare depth/ and mask/\n");
  }
#endif
}

// A 3 x 3-widened mask of the pixels whose surface moved more than `threshold` metres (0: at all).
cv::Mat MovedPixels(const cv::Mat3f& displacement, float threshold) {
  cv::Mat mask(displacement.size(), CV_8UC1);
  for (int y = 0; y < displacement.rows; ++y)
    for (int x = 0; x < displacement.cols; ++x) {
      const cv::Vec3f d = displacement(y, x);
      mask.at<uint8_t>(y, x) = d.dot(d) > threshold * threshold ? 255 : 0;
    }
  cv::dilate(mask, mask, cv::getStructuringElement(cv::MORPH_RECT, {3, 3}));
  return mask;
}

// The motion ground truth explains every change a still camera sees: rendered from one pose at two
// times a frame period apart, every pixel whose instance id changes, or whose depth changes by more
// than 1 cm + 1 % (or between a surface and nothing), saw a surface that moved, at the pixel or next
// to it: in the later frame (its motion since the earlier one, as moving/ records it) or in the
// earlier one (its motion until the later one). How many of the changes the 2 mm threshold of
// moving/ covers as well is tagged, not asserted: slower motion still moves a silhouette across a
// pixel centre now and then. The camera looks at the world's first person or mover.
DOE_PROPERTY(RenderProperty, ChangedPixelsSawAMovingSurface, 12, ()) {
  SceneOptions options;
  options.min_actors = 1;
  GeneratedScene g = *Scene(options);
  const double t0 = *Real(0.0, 4.0, 400);
  if (!AimAtFirstActor(&g, t0)) RC_DISCARD("the camera stands at the person or mover");
  StagedWorld w = Build(g);
  const double t1 = t0 + 1.0 / w.scene.fps;
  const auto renderer = sim::MakeEmbreeRenderer(w.world);
  const PinholeCamera camera = w.scene.camera;
  const Pose pose = w.motion->WorldFromCamera(t0);
  sim::RenderedFrame later, earlier;
  Stage(w, *renderer, t0);
  Stage(w, *renderer, t1);
  renderer->Render(camera, pose, &later);    // displacement: from t0 to t1, of what is seen at t1
  Stage(w, *renderer, t0);
  renderer->Render(camera, pose, &earlier);  // displacement: from t1 to t0, of what is seen at t0
  const float threshold = static_cast<float>(w.scene.ground_truth.moving_threshold);
  const cv::Mat moved = MovedPixels(later.displacement, 0) | MovedPixels(earlier.displacement, 0);
  const cv::Mat masked = MovedPixels(later.displacement, threshold) | MovedPixels(earlier.displacement, threshold);
  long changed = 0, unexplained = 0, beyond_mask = 0;
  for (int y = 0; y < camera.height; ++y)
    for (int x = 0; x < camera.width; ++x) {
      const float a = earlier.depth(y, x), b = later.depth(y, x);
      const bool change = earlier.instance(y, x) != later.instance(y, x) || (a <= 0) != (b <= 0) ||
                          std::abs(a - b) > 0.01f + 0.01f * std::max(a, b);
      if (!change) continue;
      ++changed;
      unexplained += moved.at<uint8_t>(y, x) == 0;
      beyond_mask += masked.at<uint8_t>(y, x) == 0;
    }
  RC_TAG(changed == 0 ? "nothing changed" : beyond_mask == 0 ? "moving/ covers every change" : "some changes below the threshold");
  if (unexplained > 0) {
    std::ostringstream m;
    m << unexplained << " of " << changed << " pixels that changed between t = " << t0 << " and " << t1
      << " s saw no moving surface";
    FailWith(g, m.str());
  }
}

// The scene text a generated world is written as parses back to that world.
DOE_PROPERTY(SceneProperty, GeneratedScenesParseBackToTheirValues, 100, ()) {
  SceneOptions options;
  options.sensors = true;
  const GeneratedScene g = *Scene(options);
  const sim::SceneDescription s = Parse(g);
  const auto near = [](double a, double b) { return std::abs(a - b) <= 5e-5 * (1 + std::abs(b)); };
  const auto near3 = [&](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    return near(a.x(), b.x()) && near(a.y(), b.y()) && near(a.z(), b.z());
  };
  RC_ASSERT(s.camera.width == g.image_width && s.camera.height == g.image_height);
  if (g.explicit_intrinsics)
    RC_ASSERT(near(s.camera.fx, g.fx) && near(s.camera.fy, g.fy) && near(s.camera.cx, g.cx) && near(s.camera.cy, g.cy));
  RC_ASSERT(s.camera.distortion.IsZero() == (g.pinhole || g.preset == "fr3"));
  RC_ASSERT(s.frames == g.frames);
  RC_ASSERT(s.office.enabled && near(s.office.width, g.width) && near(s.office.depth, g.depth) &&
            near(s.office.height, g.height) && s.office.desks == g.desks &&
            near(s.office.detail, g.detail));
  RC_ASSERT(s.objects.size() == g.objects.size());
  for (size_t i = 0; i < g.objects.size(); ++i) {
    const auto& o = s.objects[i];
    RC_ASSERT((o.shape == sim::ObjectDesc::Shape::kCylinder) == g.objects[i].cylinder);
    RC_ASSERT(near3(o.position, g.objects[i].position));
    RC_ASSERT(near(o.rotation_deg.z(), g.objects[i].yaw_deg));
    RC_ASSERT(o.texture.procedural == kGeneratedTextures[static_cast<size_t>(g.objects[i].texture)]);
  }
  RC_ASSERT(s.people.size() == g.people.size());
  for (size_t i = 0; i < g.people.size(); ++i) {
    const auto& p = s.people[i];
    RC_ASSERT(static_cast<int>(p.action) == g.people[i].action);
    RC_ASSERT(near(p.height, g.people[i].height) && near(p.build, g.people[i].build));
    if (g.people[i].action == 0) {
      RC_ASSERT(p.path.points.size() == g.people[i].path.size());
      for (size_t k = 0; k < p.path.points.size(); ++k)
        RC_ASSERT(near(p.path.points[k].x(), g.people[i].path[k].x()) && near(p.path.points[k].y(), g.people[i].path[k].y()));
      RC_ASSERT(near(p.path.speed, g.people[i].speed));
    } else {
      RC_ASSERT(near(p.position.x(), g.people[i].position.x()) && near(p.position.y(), g.people[i].position.y()));
      RC_ASSERT(near(p.yaw_deg, g.people[i].yaw_deg));
    }
  }
  RC_ASSERT(s.movers.size() == g.movers.size());
  RC_ASSERT(near3(s.motion.eye, g.eye) && near3(s.motion.look_at, g.look_at));
  RC_ASSERT(s.motion.type == (g.amplitude.isZero() ? sim::MotionType::kStatic : sim::MotionType::kXyz));
  RC_ASSERT(s.sensor.profile == g.sensor);
  RC_ASSERT(s.lights.size() == g.lights.size() && s.render.shadows == g.render_shadows);
  for (size_t i = 0; i < g.lights.size(); ++i) {
    const sim::LightDesc& l = s.lights[i];
    RC_ASSERT((l.type == sim::LightDesc::Type::kPoint) == g.lights[i].point && l.shadows == g.lights[i].shadows);
    RC_ASSERT(near3(g.lights[i].point ? l.position : l.direction, g.lights[i].at));
  }
  if (g.sensor != "clean") RC_ASSERT(s.sensor.seed == static_cast<uint64_t>(g.sensor_seed));
}

}  // namespace
}  // namespace doe::property
