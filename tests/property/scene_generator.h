// Generated worlds for the rendering properties: a scene file's worth of parameters (the office's size
// and desks, boxes and cylinders with textures, walking, standing and sitting people, a pushed box,
// directional and point lights with or without shadows, a small camera anywhere in the room, a sensor
// profile), written out as scene-file text. The text is what the
// properties parse and render, so a counterexample is a scene file anyone can render with `doe render`.
#pragma once

#include <algorithm>
#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <rapidcheck.h>

#include "sim/scene/scene.h"
#include "sim/world/office.h"
#include "tests/property/generators.h"

namespace doe::property {

inline const std::vector<std::string> kGeneratedTextures = {"wood", "fabric", "carpet", "plaster", "poster",
                                                            "screen", "books", "cardboard", "checker", "metal", "noise"};

struct GeneratedObject {
  bool cylinder = false;
  Eigen::Vector3d size{0.4, 0.4, 0.4};  // box: x, y, z; cylinder: radius, -, height
  Eigen::Vector3d position{0, 0, 0};    // x, y on the floor, z: height of its base
  double yaw_deg = 0;
  int texture = 0;                      // index into kGeneratedTextures
};

struct GeneratedPerson {
  int action = 0;                        // 0 walk, 1 stand, 2 sit
  std::vector<Eigen::Vector2d> path;     // walk: >= 2 points
  Eigen::Vector2d position{0, 0};        // stand, sit
  double yaw_deg = 0, height = 1.75, build = 1.0, speed = 1.0, start = 0.0;
  int seed = 1;
};

struct GeneratedMover {
  Eigen::Vector3d size{0.5, 0.4, 0.45};
  Eigen::Vector2d from{0, 0}, to{1, 0};
  double speed = 0.5;
};

struct GeneratedLight {
  bool point = false;
  Eigen::Vector3d at{0.3, 0.5, -1.0};  // directional: the travel direction; point: the position
  bool shadows = true;
};

struct GeneratedScene {
  int seed = 1;
  double width = 6, depth = 5, height = 2.8;
  int desks = 2;
  double detail = 1.0;  // the office's tessellation
  std::vector<GeneratedObject> objects;
  std::vector<GeneratedPerson> people;
  std::vector<GeneratedMover> movers;
  std::vector<GeneratedLight> lights = {GeneratedLight{}};
  bool render_shadows = false;            // render: {shadows}
  int image_width = 160, image_height = 120;
  std::string preset = "fr3";              // the camera preset: fr1 and fr2 have the TUM lenses' distortion
  bool pinhole = false;                    // distortion [0, 0, 0, 0, 0] whatever the preset
  bool explicit_intrinsics = false;        // fx, fy, cx, cy as below rather than the preset's, scaled
  double fx = 535.4, fy = 539.2, cx = 320.1, cy = 247.6;
  int frames = 3;
  Eigen::Vector3d eye{0, -1.8, 1.3}, look_at{0, 1, 0.9};
  Eigen::Vector3d amplitude{0, 0, 0};     // xyz motion when non-zero, else static (no jitter)
  std::string sensor = "clean";           // a sensor profile (sim::kSensorProfiles)
  int sensor_seed = 1;

  // The scene file.
  std::string Yaml() const {
    std::ostringstream y;
    y.precision(6);
    const auto v3 = [](const Eigen::Vector3d& v) {
      char b[128];
      std::snprintf(b, sizeof(b), "[%.4f, %.4f, %.4f]", v.x(), v.y(), v.z());
      return std::string(b);
    };
    const auto v2 = [](const Eigen::Vector2d& v) {
      char b[96];
      std::snprintf(b, sizeof(b), "[%.4f, %.4f]", v.x(), v.y());
      return std::string(b);
    };
    y << "# A generated world (tests/property/scene_generator.h).\nname: generated\nseed: " << seed
      << "\nframes: " << frames << "\ncamera: {preset: " << preset << ", width: " << image_width
      << ", height: " << image_height;
    if (explicit_intrinsics) y << ", fx: " << fx << ", fy: " << fy << ", cx: " << cx << ", cy: " << cy;
    if (pinhole) y << ", distortion: [0, 0, 0, 0, 0]";
    y << "}\nworld:\n  office: {width: " << width << ", depth: " << depth << ", height: " << height
      << ", desks: " << desks << ", detail: " << detail << "}\n";
    if (!objects.empty()) {
      y << "  objects:\n";
      for (size_t i = 0; i < objects.size(); ++i) {
        const GeneratedObject& o = objects[i];
        y << "    - {name: object_" << i << ", ";
        if (o.cylinder) {
          y << "shape: cylinder, radius: " << o.size.x() << ", height: " << o.size.z();
        } else {
          y << "shape: box, size: " << v3(o.size);
        }
        y << ", position: " << v3(o.position) << ", rotation_deg: [0, 0, " << o.yaw_deg << "], texture: "
          << kGeneratedTextures[static_cast<size_t>(o.texture)] << "}\n";
      }
    }
    y << "lighting:\n  lights:\n";
    for (const GeneratedLight& l : lights)
      y << "    - {type: " << (l.point ? "point, position: " : "directional, direction: ") << v3(l.at)
        << ", shadows: " << (l.shadows ? "true" : "false") << "}\n";
    if (render_shadows) y << "render: {shadows: true}\n";
    if (!people.empty()) {
      y << "people:\n";
      for (size_t i = 0; i < people.size(); ++i) {
        const GeneratedPerson& p = people[i];
        y << "  - {name: person_" << i << ", height: " << p.height << ", build: " << p.build << ", seed: " << p.seed;
        if (p.action == 0) {
          y << ", action: walk, path: [";
          for (size_t k = 0; k < p.path.size(); ++k) y << (k ? ", " : "") << v2(p.path[k]);
          y << "], speed: " << p.speed << ", start: " << p.start;
        } else {
          y << ", action: " << (p.action == 1 ? "stand" : "sit") << ", position: ["
            << v2(p.position).substr(1, v2(p.position).size() - 2) << ", 0], yaw_deg: " << p.yaw_deg;
        }
        y << "}\n";
      }
    }
    if (!movers.empty()) {
      y << "movers:\n";
      for (size_t i = 0; i < movers.size(); ++i) {
        const GeneratedMover& m = movers[i];
        y << "  - {name: mover_" << i << ", class: box, shape: box, size: " << v3(m.size) << ", texture: cardboard, path: ["
          << v2(m.from) << ", " << v2(m.to) << "], loop: false, speed: " << m.speed << "}\n";
      }
    }
    if (sensor != "clean") y << "sensor: {profile: " << sensor << ", seed: " << sensor_seed << "}\n";
    if (amplitude.isZero()) {
      y << "motion: {type: static, eye: " << v3(eye) << ", look_at: " << v3(look_at) << ", jitter: 0, jitter_deg: 0}\n";
    } else {
      y << "motion: {type: xyz, eye: " << v3(eye) << ", look_at: " << v3(look_at) << ", amplitude: " << v3(amplitude)
        << ", period: 2}\n";
    }
    return y.str();
  }
};

// A point on the office floor, `margin` metres inside its walls.
inline rc::Gen<Eigen::Vector2d> FloorPoint(double width, double depth, double margin) {
  return rc::gen::apply([](double x, double y) { return Eigen::Vector2d(x, y); },
                        Symmetric(width / 2 - margin, 1000), Symmetric(depth / 2 - margin, 1000));
}

// What to put in a generated world.
struct SceneOptions {
  int max_objects = 3, max_people = 2, max_movers = 1;
  bool moving_camera = true;
  bool sensors = false;  // a sensor profile other than clean half the time
  int min_actors = 0;    // at least this many people and movers together
};

inline rc::Gen<GeneratedScene> Scene(SceneOptions options = {}) {
  return rc::gen::exec([options] {
    GeneratedScene s;
    s.seed = *rc::gen::inRange(1, 1000);
    s.width = *Real(4.0, 9.0, 50);
    s.depth = *Real(4.0, 8.0, 40);
    s.height = *Real(2.3, 3.5, 12);
    int fitting = 0;  // the most desks (up to 3) that fit with their walkways (sim/world/office.h)
    while (fitting < 3) {
      const Eigen::Vector2d need = sim::OfficeRoomForDesks(fitting + 1);
      if (s.width < need.x() || s.depth < need.y()) break;
      ++fitting;
    }
    s.desks = *rc::gen::inRange(0, fitting + 1);
    s.detail = *Real(0.25, 1.5, 25);
    const int n_objects = *rc::gen::inRange(0, options.max_objects + 1);
    for (int i = 0; i < n_objects; ++i) {
      GeneratedObject o;
      o.cylinder = *rc::gen::arbitrary<bool>();
      o.size = Eigen::Vector3d(*Real(0.1, 0.8, 70), *Real(0.1, 0.8, 70), *Real(0.1, 1.5, 70));
      const Eigen::Vector2d at = *FloorPoint(s.width, s.depth, 0.5);
      o.position = Eigen::Vector3d(at.x(), at.y(), *Real(0.0, 0.8, 8));
      o.yaw_deg = *Symmetric(180.0, 36);
      o.texture = *rc::gen::inRange(0, static_cast<int>(kGeneratedTextures.size()));
      s.objects.push_back(o);
    }
    const int n_people = *rc::gen::inRange(std::min(options.min_actors, options.max_people), options.max_people + 1);
    for (int i = 0; i < n_people; ++i) {
      GeneratedPerson p;
      p.action = *rc::gen::inRange(0, 3);
      p.height = *Real(1.5, 1.95, 45);
      p.build = *Real(0.8, 1.3, 50);
      p.seed = *rc::gen::inRange(1, 1000);
      if (p.action == 0) {
        const int points = *rc::gen::inRange(2, 5);
        for (int k = 0; k < points; ++k) p.path.push_back(*FloorPoint(s.width, s.depth, 0.4));
        // Consecutive points apart, so that the path has a length and a heading.
        for (size_t k = 1; k < p.path.size(); ++k)
          if ((p.path[k] - p.path[k - 1]).norm() < 0.3) p.path[k] = p.path[k - 1] + Eigen::Vector2d(0.3, 0.0);
        p.speed = *Real(0.3, 1.6, 13);
        p.start = *Real(0.0, 3.0, 30);
      } else {
        p.position = *FloorPoint(s.width, s.depth, 0.5);
        p.yaw_deg = *Symmetric(180.0, 36);
      }
      s.people.push_back(p);
    }
    const int n_movers = *rc::gen::inRange(std::min(std::max(0, options.min_actors - n_people), options.max_movers),
                                           options.max_movers + 1);
    for (int i = 0; i < n_movers; ++i) {
      GeneratedMover m;
      m.size = Eigen::Vector3d(*Real(0.2, 0.8, 60), *Real(0.2, 0.8, 60), *Real(0.2, 0.8, 60));
      m.from = *FloorPoint(s.width, s.depth, 0.6);
      m.to = *FloorPoint(s.width, s.depth, 0.6);
      if ((m.to - m.from).norm() < 0.3) m.to = m.from + Eigen::Vector2d(0.3, 0.0);
      m.speed = *Real(0.2, 1.0, 8);
      s.movers.push_back(m);
    }
    s.lights.resize(static_cast<size_t>(*rc::gen::inRange(1, 3)));
    for (GeneratedLight& l : s.lights) {
      l.point = *rc::gen::arbitrary<bool>();
      if (l.point) {
        const Eigen::Vector2d at = *FloorPoint(s.width, s.depth, 0.2);
        l.at = Eigen::Vector3d(at.x(), at.y(), *Real(0.5, s.height - 0.1, 20));
      } else {
        l.at = Eigen::Vector3d(*Symmetric(1.0, 20), *Symmetric(1.0, 20), -*Real(0.2, 1.0, 8));
      }
      l.shadows = *rc::gen::arbitrary<bool>();
    }
    s.render_shadows = *rc::gen::arbitrary<bool>();
    const int size = *rc::gen::inRange(0, 3);
    s.image_width = 80 * (size + 1), s.image_height = 60 * (size + 1);
    s.preset = *rc::gen::element<std::string>("fr3", "fr1", "fr2");
    if (*rc::gen::arbitrary<bool>()) {
      s.explicit_intrinsics = true;
      s.fx = s.image_width * *Real(0.5, 1.5, 20);  // fields of view of about 37-90 degrees
      s.fy = s.fx * *Real(0.95, 1.05, 10);
      s.cx = s.image_width / 2.0 + *Symmetric(0.1 * s.image_width, 8);
      s.cy = s.image_height / 2.0 + *Symmetric(0.1 * s.image_height, 8);
    }
    s.frames = *rc::gen::inRange(2, 5);
    const Eigen::Vector2d eye = *FloorPoint(s.width, s.depth, 0.3);
    s.eye = Eigen::Vector3d(eye.x(), eye.y(), *Real(0.3, s.height - 0.3, 100));
    const Eigen::Vector2d target = *FloorPoint(s.width, s.depth, 0.1);
    s.look_at = Eigen::Vector3d(target.x(), target.y(), *Real(0.0, s.height, 100));
    // LookAt needs a horizontal component (the up vector is z).
    if ((s.look_at.head<2>() - s.eye.head<2>()).norm() < 0.3) s.look_at.x() = s.eye.x() + (s.eye.x() > 0 ? -0.5 : 0.5);
    if (options.moving_camera && *rc::gen::arbitrary<bool>())
      s.amplitude = Eigen::Vector3d(*Real(0.0, 0.2, 20), *Real(0.0, 0.2, 20), *Real(0.0, 0.2, 20));
    if (options.sensors && *rc::gen::arbitrary<bool>()) {
      s.sensor = *rc::gen::elementOf(sim::kSensorProfiles);
      s.sensor_seed = *rc::gen::inRange(1, 1000);
    }
    return s;
  });
}

inline std::ostream& operator<<(std::ostream& os, const GeneratedScene& s) { return os << "\n" << s.Yaml(); }

}  // namespace doe::property
