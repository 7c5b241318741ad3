#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>

#include "core/error.h"
#include "core/text.h"
#include "sim/scene/scene.h"
#include "sim/scene/yaml_reader.h"

namespace doe::sim {

namespace {

const std::vector<std::string> kProceduralTextures = {"wood",  "fabric",    "carpet",  "plaster", "poster", "screen",
                                                      "books", "cardboard", "checker", "metal",   "noise"};

// One of `names` (message as YamlMap::Choice) as the enum whose values are in the names' order.
template <typename Enum>
Enum ChoiceOf(YamlMap& m, const std::string& key, Enum fallback, const std::vector<std::string>& names) {
  const std::string name = m.Choice(key, names[static_cast<size_t>(fallback)], names);
  return static_cast<Enum>(std::find(names.begin(), names.end(), name) - names.begin());
}

std::filesystem::path Resolve(const std::filesystem::path& base, const std::string& path) {
  const std::filesystem::path p(path);
  return p.is_absolute() ? p : base / p;
}

void ParseCamera(YamlMap m, PinholeCamera* camera) {
  const std::string preset = m.Choice("preset", "fr3", {"fr1", "fr2", "fr3"});
  *camera = *PinholeCamera::Preset(preset);
  camera->fx = m.Double("fx", camera->fx, 1.0, 1e5);
  camera->fy = m.Double("fy", camera->fy, 1.0, 1e5);
  camera->cx = m.Double("cx", camera->cx, -1e5, 1e5);
  camera->cy = m.Double("cy", camera->cy, -1e5, 1e5);
  const int width = static_cast<int>(m.Int("width", camera->width, 1, 16384));
  const int height = static_cast<int>(m.Int("height", camera->height, 1, 16384));
  if (width != camera->width || height != camera->height) {
    // Explicit intrinsics stay as given; the preset's are scaled with the image.
    const bool explicit_intrinsics = m.Has("fx") || m.Has("fy") || m.Has("cx") || m.Has("cy");
    if (!explicit_intrinsics) *camera = camera->Resized(width, height);
    camera->width = width, camera->height = height;
  }
  if (YAML::Node d = m.Node("distortion")) {
    if (!d.IsSequence() || (d.size() != 4 && d.size() != 5))
      throw InputError(WhereIs(m.file(), d) + ": camera.distortion: expected a list [k1, k2, p1, p2, k3]");
    double k[5] = {0, 0, 0, 0, 0};
    for (size_t i = 0; i < d.size(); ++i) k[i] = NodeDouble(d[i], m.file(), "camera.distortion", -100, 100);
    camera->distortion = {k[0], k[1], k[2], k[3], k[4]};
  }
  m.Finish();
}

TextureDesc ParseTexture(const YAML::Node& node, const std::string& file, const std::filesystem::path& base,
                         const std::string& context, uint64_t scene_seed) {
  TextureDesc t;
  t.location.where = WhereIs(file, node);
  t.seed = scene_seed;
  if (node.IsScalar()) {  // shorthand: a procedural texture's name
    t.kind = TextureDesc::Kind::kProcedural;
    t.procedural = node.Scalar();
  } else {
    YamlMap m(node, file, context);
    const int kinds = m.Has("procedural") + m.Has("file") + m.Has("color");
    if (kinds != 1)
      throw InputError(m.Where() + ": " + context + ": give exactly one of 'procedural', 'file' or 'color'");
    if (m.Has("procedural")) {
      t.kind = TextureDesc::Kind::kProcedural;
      t.procedural = m.Choice("procedural", "", kProceduralTextures);
    }
    if (m.Has("file")) {
      t.kind = TextureDesc::Kind::kFile;
      t.file = Resolve(base, m.String("file", ""));
    }
    if (m.Has("color")) {
      t.kind = TextureDesc::Kind::kColor;
      t.color = m.Color("color", t.color, 1.0);
    }
    t.seed = static_cast<uint64_t>(m.Int("seed", static_cast<int64_t>(scene_seed), 0, INT64_MAX));
    t.world_size = m.Double("world_size", 1.0, 1e-3, 1e3);
    m.Finish();
  }
  if (t.kind == TextureDesc::Kind::kProcedural &&
      std::find(kProceduralTextures.begin(), kProceduralTextures.end(), t.procedural) == kProceduralTextures.end()) {
    std::string list;
    for (const auto& c : kProceduralTextures) list += (list.empty() ? "" : ", ") + c;
    throw InputError(t.location.where + ": " + context + ": unknown procedural texture '" + t.procedural +
                     "' (known: " + list + ")");
  }
  return t;
}

ObjectDesc ParseObject(YamlMap m, const std::filesystem::path& base, uint64_t scene_seed, size_t index,
                       const std::string& default_name = "") {
  ObjectDesc o;
  o.location.where = m.Where();
  const std::string shape = m.Choice("shape", "box", {"box", "cylinder", "mesh"});
  o.shape = shape == "box" ? ObjectDesc::Shape::kBox
            : shape == "cylinder" ? ObjectDesc::Shape::kCylinder
                                  : ObjectDesc::Shape::kMesh;
  o.name = m.String("name", default_name.empty() ? shape + "_" + std::to_string(index + 1) : default_name);
  o.class_name = m.String("class", shape);
  if (o.shape == ObjectDesc::Shape::kMesh) {
    o.mesh_file = Resolve(base, m.RequireString("mesh"));
    o.scale = m.Double("scale", 1.0, 1e-6, 1e6);
  } else if (o.shape == ObjectDesc::Shape::kBox) {
    o.size = m.Vector3("size", o.size);
    if ((o.size.array() <= 0).any()) throw InputError(m.Where() + ": box size must be positive");
  } else {
    const double radius = m.Double("radius", 0.2, 1e-4, 100);
    const double height = m.Double("height", 0.5, 1e-4, 100);
    o.size = {radius, radius, height};
  }
  if (YAML::Node t = m.Node("texture"))
    o.texture = ParseTexture(t, m.file(), base, "texture of " + o.name, scene_seed + 7919 * (index + 1));
  else if (o.shape != ObjectDesc::Shape::kMesh)
  {
    o.texture.kind = TextureDesc::Kind::kProcedural;
    o.texture.procedural = "noise";
    o.texture.seed = scene_seed + index;
    o.texture.location = o.location;
  }
  o.position = m.Vector3("position", o.position);
  o.rotation_deg = m.Vector3("rotation_deg", o.rotation_deg);
  m.Finish();
  return o;
}

void ParseWorld(YamlMap m, const std::filesystem::path& base, SceneDescription* scene) {
  OfficeDesc& office = scene->office;
  office.seed = scene->seed;
  if (YAML::Node n = m.Node("office")) {
    if (n.IsScalar()) {
      if (n.Scalar() == "false" || n.Scalar() == "no") office.enabled = false;
      else if (n.Scalar() != "true" && n.Scalar() != "yes")
        throw InputError(WhereIs(m.file(), n) + ": world.office: expected true, false or a mapping of options");
    } else {
      YamlMap o(n, m.file(), "world.office");
      // The ranges the office builder accepts (sim/world/office.cc), so that a value out of them is
      // reported here with its line; before, the parser took wider ones and the builder refused the
      // rest without a line (found by a property test).
      office.width = o.Double("width", office.width, 4.0, 30.0);
      office.depth = o.Double("depth", office.depth, 4.0, 30.0);
      office.height = o.Double("height", office.height, 2.3, 6.0);
      office.desks = static_cast<int>(o.Int("desks", office.desks, 0, 6));
      office.detail = o.Double("detail", office.detail, 0.25, 4.0);
      office.seed = static_cast<uint64_t>(o.Int("seed", static_cast<int64_t>(office.seed), 0, INT64_MAX));
      o.Finish();
      office.location.where = o.Where();  // for the builder's messages (desks that do not fit)
    }
  }
  if (YAML::Node list = m.Node("objects")) {
    if (!list.IsSequence()) throw InputError(WhereIs(m.file(), list) + ": world.objects: expected a list");
    for (size_t i = 0; i < list.size(); ++i)
      scene->objects.push_back(
          ParseObject(YamlMap(list[i], m.file(), "world.objects[" + std::to_string(i) + "]"), base, scene->seed, i));
  }
  m.Finish();
}

FloorPathDesc ParsePath(YamlMap& m, const std::string& context) {
  FloorPathDesc path;
  YAML::Node list = m.Node("path");
  if (!list || !list.IsSequence() || list.size() < 2)
    throw InputError(WhereIs(m.file(), list ? list : m.node()) + ": " + context +
                     ".path: expected a list of at least 2 floor points [[x, y], ...]");
  for (size_t i = 0; i < list.size(); ++i) {
    const YAML::Node p = list[i];
    if (!p.IsSequence() || p.size() != 2)
      throw InputError(WhereIs(m.file(), p) + ": " + context + ".path: expected a floor point [x, y]");
    path.points.emplace_back(NodeDouble(p[0], m.file(), context + ".path", -1e4, 1e4),
                             NodeDouble(p[1], m.file(), context + ".path", -1e4, 1e4));
    if (i > 0 && (path.points[i] - path.points[i - 1]).norm() < 1e-3)
      throw InputError(WhereIs(m.file(), p) + ": " + context + ".path: two consecutive points coincide");
  }
  path.loop = m.Bool("loop", path.loop);
  path.speed = m.Double("speed", path.speed, 0.01, 10.0);
  path.start = m.Double("start", path.start, 0.0, 1e5);
  return path;
}

PersonDesc ParsePerson(YamlMap m, const std::filesystem::path& base, uint64_t scene_seed, size_t index) {
  PersonDesc p;
  p.location.where = m.Where();
  p.name = m.String("name", "person_" + std::to_string(index + 1));
  const std::string model = m.String("model", "procedural");
  if (model != "procedural") p.model_file = Resolve(base, model);
  if (p.procedural()) {
    p.height = m.Double("height", p.height, 0.5, 2.5);
    p.build = m.Double("build", p.build, 0.7, 1.5);
    p.seed = static_cast<uint64_t>(m.Int("seed", static_cast<int64_t>(scene_seed * 1000 + index + 1), 0, INT64_MAX));
  } else {
    p.clip = m.String("clip", "");
    p.time_scale = m.Double("time_scale", 1.0, 0.01, 100.0);
    p.scale = m.Double("scale", 1.0, 1e-6, 1e6);
    p.rotation_deg = m.Vector3("rotation_deg", p.rotation_deg);
  }
  p.action = ChoiceOf(m, "action", PersonAction::kWalk, kPersonActions);
  const std::string context = "people[" + std::to_string(index) + "]";
  const bool scheduled = m.Has("begin") || m.Has("once") || m.Has("stand_up") || m.Has("push");
  if (scheduled && !p.procedural())
    throw InputError(m.Where() + ": " + context + ": begin, once, stand_up and push need the procedural humanoid (model: procedural)");
  if (p.action == PersonAction::kWalk) {
    p.path = ParsePath(m, context);
    if (p.procedural()) p.stride = m.Double("stride", p.stride, 0.2, 3.0);
    p.begin = m.Double("begin", p.begin, 0.0, 1e6);
    p.once = m.Bool("once", p.once);
    if (m.Has("push")) {
      YamlMap push = m.Map("push");
      if (!push.Has("position"))
        throw InputError(push.Where() + ": " + context + ".push.position: required (the object's place in the pusher's frame: x forward, z up)");
      p.push = ParseObject(push, base, scene_seed + 15485863, 2000 + index, p.name + "_push");
    }
  } else {
    if (p.action != PersonAction::kSit && m.Has("stand_up"))
      throw InputError(m.Where() + ": " + context + ".stand_up: only a seated person stands up (action: sit)");
    if (m.Has("begin") || m.Has("push"))
      throw InputError(m.Where() + ": " + context + ": begin and push are for a walking person (action: walk)");
    const Eigen::Vector3d at = m.RequireVector3("position");
    p.position = at.head<2>();
    p.yaw_deg = m.Double("yaw_deg", 0.0, -3600, 3600);
    if (p.action == PersonAction::kStand && p.procedural())
      p.turn_deg_per_s = m.Double("turn_deg_per_s", 0.0, -360, 360);
    if (p.action == PersonAction::kSit && p.procedural()) p.gesture = m.Double("gesture", 1.0, 0.0, 3.0);
    if (p.action == PersonAction::kSit && m.Has("stand_up")) {
      p.stand_up = m.Double("stand_up", 0.0, 0.0, 1e6);
      // After standing up the person walks `path` from the seat.
      p.path = ParsePath(m, context);
      if ((p.path.points.front() - p.position).norm() >= 1e-3) p.path.points.insert(p.path.points.begin(), p.position);
      if (p.path.start != 0.0) throw InputError(m.Where() + ": " + context + ".start: a person who stands up starts walking at the seat");
      p.stride = m.Double("stride", p.stride, 0.2, 3.0);
      p.once = m.Bool("once", p.once);
    } else if (m.Has("once")) {
      throw InputError(m.Where() + ": " + context + ".once: only a walk (or a sit with stand_up) ends");
    }
  }
  m.Finish();
  return p;
}

void ParsePeopleAndMovers(YamlMap& m, const std::filesystem::path& base, SceneDescription* scene) {
  if (YAML::Node list = m.Node("people")) {
    if (!list.IsSequence()) throw InputError(WhereIs(m.file(), list) + ": people: expected a list");
    for (size_t i = 0; i < list.size(); ++i)
      scene->people.push_back(
          ParsePerson(YamlMap(list[i], m.file(), "people[" + std::to_string(i) + "]"), base, scene->seed, i));
  }
  if (YAML::Node list = m.Node("movers")) {
    if (!list.IsSequence()) throw InputError(WhereIs(m.file(), list) + ": movers: expected a list");
    for (size_t i = 0; i < list.size(); ++i) {
      YamlMap mm(list[i], m.file(), "movers[" + std::to_string(i) + "]");
      MoverDesc mover;
      mover.path = ParsePath(mm, "movers[" + std::to_string(i) + "]");
      mover.face_path = mm.Bool("face_path", true);
      // The rest of the entry is an object (shape, size, texture, class, position z).
      mover.object = ParseObject(mm, base, scene->seed + 104729, 1000 + i, "mover_" + std::to_string(i + 1));
      scene->movers.push_back(mover);
    }
  }
}

void ParseLighting(YamlMap m, SceneDescription* scene) {
  scene->ambient = m.Color("ambient", scene->ambient, 10.0);
  if (YAML::Node list = m.Node("lights")) {
    if (!list.IsSequence()) throw InputError(WhereIs(m.file(), list) + ": lighting.lights: expected a list");
    scene->lights.clear();
    for (size_t i = 0; i < list.size(); ++i) {
      YamlMap l(list[i], m.file(), "lighting.lights[" + std::to_string(i) + "]");
      LightDesc light;
      const std::string type = l.Choice("type", "directional", {"directional", "point"});
      light.type = type == "point" ? LightDesc::Type::kPoint : LightDesc::Type::kDirectional;
      if (light.type == LightDesc::Type::kDirectional) {
        light.direction = l.Vector3("direction", light.direction);
        if (light.direction.norm() < 1e-9) throw InputError(l.Where() + ": light direction must not be zero");
      } else {
        light.position = l.Vector3("position", light.position);
      }
      light.color = l.Color("color", light.color, 100.0);
      light.shadows = l.Bool("shadows", light.shadows);
      l.Finish();
      scene->lights.push_back(light);
    }
  }
  m.Finish();
}

void ParseMotion(YamlMap m, const std::filesystem::path& base, SceneDescription* scene) {
  MotionDesc& motion = scene->motion;
  motion.location.where = m.Where();
  motion.seed = scene->seed;
  motion.type = ChoiceOf(m, "type", MotionType::kStatic, kMotionTypes);
  using enum MotionType;
  const MotionType type = motion.type;
  if (type == kStatic || type == kXyz || type == kRpy || type == kReplay) {
    motion.eye = m.Vector3("eye", motion.eye);
    motion.look_at = m.Vector3("look_at", motion.look_at);
    if ((motion.eye - motion.look_at).norm() < 1e-6)
      throw InputError(m.Where() + ": motion: eye and look_at must differ");
  }
  if (type == kStatic) {
    motion.jitter_m = m.Double("jitter", motion.jitter_m, 0.0, 1.0);
    motion.jitter_deg = m.Double("jitter_deg", motion.jitter_deg, 0.0, 45.0);
  }
  if (type == kXyz) motion.amplitude_m = m.Vector3("amplitude", motion.amplitude_m);
  if (type == kRpy) motion.amplitude_deg = m.Vector3("amplitude_deg", motion.amplitude_deg);
  if (type == kXyz || type == kRpy || type == kHalfsphere) motion.period = m.Double("period", motion.period, 0.1, 1e4);
  if (type == kHalfsphere) {
    motion.center = m.Vector3("center", motion.center);
    motion.radius = m.Double("radius", motion.radius, 0.01, 100.0);
    motion.target = m.Vector3("target", motion.target);
    motion.azimuth_deg = m.Double("azimuth_deg", motion.azimuth_deg, 0.0, 90.0);
    motion.elevation_deg = m.Double("elevation_deg", motion.elevation_deg, 0.0, 90.0);
  }
  if (type == kWaypoints) {
    YAML::Node list = m.Node("waypoints");
    if (!list || !list.IsSequence() || list.size() < 2)
      throw InputError(m.Where() + ": motion.waypoints: expected a list of at least 2 waypoints");
    for (size_t i = 0; i < list.size(); ++i) {
      YamlMap w(list[i], m.file(), "motion.waypoints[" + std::to_string(i) + "]");
      MotionDesc::Waypoint p;
      p.time = w.RequireDouble("time", 0.0, 1e6);
      p.eye = w.RequireVector3("eye");
      p.look_at = w.RequireVector3("look_at");
      w.Finish();
      if (!motion.waypoints.empty() && p.time <= motion.waypoints.back().time)
        throw InputError(w.Where() + ": motion.waypoints: times must increase");
      motion.waypoints.push_back(p);
    }
  }
  if (type == kReplay) motion.replay_file = Resolve(base, m.RequireString("file"));
  motion.seed = static_cast<uint64_t>(m.Int("seed", static_cast<int64_t>(motion.seed), 0, INT64_MAX));
  m.Finish();
}

// A sub-section written as true / false, or as a mapping of options (which turns it on).
std::optional<YamlMap> Toggle(YamlMap& m, const std::string& key, bool* enabled) {
  YAML::Node n = m.Node(key);
  if (!n) return std::nullopt;
  if (n.IsMap()) {
    *enabled = true;
    return YamlMap(n, m.file(), "sensor." + key);
  }
  const std::string v = n.IsScalar() ? n.Scalar() : "";
  if (v == "true" || v == "yes") *enabled = true;
  else if (v == "false" || v == "no") *enabled = false;
  else throw InputError(WhereIs(m.file(), n) + ": sensor." + key + ": expected true, false or a mapping of options");
  return std::nullopt;
}

void ParseSensor(const YAML::Node& node, const std::string& file, SensorDesc* sensor) {
  const uint64_t scene_seed = sensor->seed;
  auto profile = [&](const std::string& name, const YAML::Node& at) {
    try {
      *sensor = SensorProfile(name, scene_seed);
    } catch (const InputError& e) {
      throw InputError(WhereIs(file, at) + ": sensor.profile: " + e.what());
    }
  };
  if (node.IsScalar()) {  // shorthand: `sensor: kinect_v1`
    profile(node.Scalar(), node);
    return;
  }
  YamlMap m(node, file, "sensor");
  if (YAML::Node p = m.Node("profile")) profile(p.IsScalar() ? p.Scalar() : "", p);
  SensorDesc& s = *sensor;
  s.seed = static_cast<uint64_t>(m.Int("seed", static_cast<int64_t>(scene_seed), 0, INT64_MAX));
  if (m.Has("depth")) {
    YamlMap d = m.Map("depth");
    s.depth_model = ChoiceOf(d, "model", s.depth_model, kDepthModels);
    s.lateral_jitter_px = d.Double("lateral_jitter", s.lateral_jitter_px, 0.0, 10.0);
    s.disparity_sigma = d.Double("disparity_sigma", s.disparity_sigma, 0.0, 10.0);
    d.Finish();
  } else {
    m.Node("depth");
  }
  if (std::optional<YamlMap> d = Toggle(m, "dropouts", &s.dropouts)) {
    if (YAML::Node r = d->Node("range")) {
      if (!r.IsSequence() || r.size() != 2)
        throw InputError(WhereIs(file, r) + ": sensor.dropouts.range: expected [min, max] in metres");
      s.min_range = NodeDouble(r[0], file, "sensor.dropouts.range", 0.0, 100.0);
      s.max_range = NodeDouble(r[1], file, "sensor.dropouts.range", 0.0, 100.0);
      if (s.min_range >= s.max_range)
        throw InputError(WhereIs(file, r) + ": sensor.dropouts.range: min must be below max");
    }
    s.grazing_start_deg = d->Double("grazing_start_deg", s.grazing_start_deg, 0.0, 90.0);
    s.grazing_deg = d->Double("grazing_deg", s.grazing_deg, 0.0, 90.0);
    if (s.grazing_start_deg > s.grazing_deg)
      throw InputError(d->Where() + ": sensor.dropouts: grazing_start_deg must not exceed grazing_deg");
    s.dark_threshold = d->Double("dark", s.dark_threshold, 0.0, 1.0);
    s.edge_jump = d->Double("edge_jump", s.edge_jump, 0.0, 100.0);
    s.edge_radius = static_cast<int>(d->Int("edge_radius", s.edge_radius, 1, 16));
    d->Finish();
  }
  if (m.Has("color")) {
    YamlMap c = m.Map("color");
    s.color_noise = c.Bool("noise", s.color_noise);
    s.sigma_signal = c.Vector3("sigma_signal", s.sigma_signal);
    s.sigma_constant = c.Vector3("sigma_constant", s.sigma_constant);
    if ((s.sigma_signal.array() < 0).any() || (s.sigma_constant.array() < 0).any() ||
        (s.sigma_signal.array() > 1).any() || (s.sigma_constant.array() > 1).any())
      throw InputError(c.Where() + ": sensor.color: sigmas must be in [0, 1]");
    s.gain_drift = c.Double("gain_drift", s.gain_drift, 0.0, 10.0);
    c.Finish();
  } else {
    m.Node("color");
  }
  bool blur = s.blur_samples > 1;
  if (std::optional<YamlMap> b = Toggle(m, "motion_blur", &blur)) {
    s.blur_samples = static_cast<int>(b->Int("samples", std::max(s.blur_samples, 5), 1, 64));
    s.exposure = b->Double("exposure", s.exposure > 0 ? s.exposure : 0.02, 0.0, 10.0);
    b->Finish();
  } else if (blur && s.blur_samples <= 1) {  // `motion_blur: true` on a profile without it
    s.blur_samples = 5, s.exposure = 0.02;
  } else if (!blur) {
    s.blur_samples = 1, s.exposure = 0;
  }
  bool rolling = s.readout > 0;
  if (std::optional<YamlMap> r = Toggle(m, "rolling_shutter", &rolling)) {
    s.readout = r->Double("readout", s.readout > 0 ? s.readout : 0.03, 0.0, 10.0);
    s.band_rows = static_cast<int>(r->Int("band_rows", s.band_rows, 1, 16384));
    r->Finish();
  } else if (rolling && s.readout <= 0) {
    s.readout = 0.03;
  } else if (!rolling) {
    s.readout = 0;
  }
  if (YAML::Node d = m.Node("distortion")) {
    if (d.IsSequence()) {
      if (d.size() != 4 && d.size() != 5)
        throw InputError(WhereIs(file, d) + ": sensor.distortion: expected a list [k1, k2, p1, p2, k3]");
      double k[5] = {0, 0, 0, 0, 0};
      for (size_t i = 0; i < d.size(); ++i) k[i] = NodeDouble(d[i], file, "sensor.distortion", -100, 100);
      s.distortion = true;
      s.coefficients = {k[0], k[1], k[2], k[3], k[4]};
    } else {
      const std::string v = d.IsScalar() ? d.Scalar() : "";
      if (v == "false" || v == "no" || v == "none") {
        s.distortion = false;
      } else if (v == "true" || v == "yes" || v == "fr1" || v == "fr2") {
        s.distortion = true;
        s.coefficients = PinholeCamera::Preset(v == "fr2" ? "fr2" : "fr1")->distortion;
      } else {
        throw InputError(WhereIs(file, d) + ": sensor.distortion: expected false, true, fr1, fr2 or a list [k1, k2, p1, p2, k3]");
      }
    }
  }
  m.Finish();
}

}  // namespace

SceneDescription ParseSceneText(const std::string& text, const std::string& file,
                                const std::filesystem::path& base_dir, std::optional<uint64_t> seed) {
  SceneDescription scene;
  scene.text = text;
  scene.file = file;  // names the text in the builder's messages too
  YAML::Node root = LoadYaml(text, file);
  if (!root.IsDefined() || root.IsNull()) throw InputError(file + ": the scene file is empty");
  YamlMap m(root, file, "");
  scene.name = m.String("name", std::filesystem::path(file).stem().string());
  scene.seed = static_cast<uint64_t>(m.Int("seed", 1, 0, INT64_MAX));
  if (seed) scene.seed = *seed;
  scene.fps = m.Double("fps", 30.0, 0.1, 1000.0);
  if (m.Has("frames") && m.Has("duration"))
    throw InputError(m.Where() + ": give either 'frames' or 'duration', not both");
  scene.frames = static_cast<int>(m.Int("frames", 300, 1, kMaxFrames));
  if (m.Has("duration")) {
    const double duration = m.Double("duration", 10.0, 1e-3, kMaxFrames / scene.fps);
    scene.frames = std::max(1, static_cast<int>(std::llround(duration * scene.fps)));
  } else {
    m.Double("duration", 0, 0, 0);  // marks the key as known for Finish's suggestions
  }
  if (m.Has("camera")) ParseCamera(m.Map("camera"), &scene.camera);
  else m.Node("camera");
  scene.camera.Check();
  // Default lighting: a ceiling lamp and a window-like directional light.
  LightDesc sun, lamp;
  sun.type = LightDesc::Type::kDirectional;
  sun.direction = {0.3, 0.5, -1.0};
  sun.color = {0.55f, 0.55f, 0.5f};
  lamp.type = LightDesc::Type::kPoint;
  lamp.position = {0.0, 0.0, 2.5};
  lamp.color = {0.5f, 0.5f, 0.55f};
  scene.lights = {sun, lamp};
  scene.office.seed = scene.seed;
  if (m.Has("world")) ParseWorld(m.Map("world"), base_dir, &scene);
  else m.Node("world");
  ParsePeopleAndMovers(m, base_dir, &scene);
  if (m.Has("ground_truth")) {
    YamlMap g = m.Map("ground_truth");
    scene.ground_truth.moving_threshold = g.Double("moving_threshold", 0.002, 1e-6, 1.0);
    g.Finish();
  } else {
    m.Node("ground_truth");
  }
  scene.detector.seed = scene.seed;
  if (m.Has("detector")) {
    YamlMap d = m.Map("detector");
    scene.detector.profile = d.Choice("profile", "yolo-tiny", kDetectorProfiles);
    scene.detector.seed = static_cast<uint64_t>(d.Int("seed", static_cast<int64_t>(scene.seed), 0, INT64_MAX));
    scene.detector.latency = d.Bool("latency", false);
    d.Finish();
  } else {
    m.Node("detector");
  }
  if (m.Has("lighting")) ParseLighting(m.Map("lighting"), &scene);
  else m.Node("lighting");
  scene.motion.seed = scene.seed;
  if (m.Has("motion")) ParseMotion(m.Map("motion"), base_dir, &scene);
  else m.Node("motion");
  if (m.Has("render")) {
    YamlMap r = m.Map("render");
    scene.render.backend = r.Choice("backend", "embree", {"embree", "osmesa"});
    scene.render.supersample = static_cast<int>(r.Int("supersample", 1, 1, 8));
    scene.render.shadows = r.Bool("shadows", false);
    r.Finish();
  } else {
    m.Node("render");
  }
  scene.sensor.seed = scene.seed;
  if (YAML::Node n = m.Node("sensor")) ParseSensor(n, file, &scene.sensor);
  if (m.Has("output")) {
    YamlMap o = m.Map("output");
    scene.output.start_time = o.Double("start_time", 0.0, 0.0, 1e10);
    scene.output.png_compression = static_cast<int>(o.Int("png_compression", 1, 0, 9));
    o.Finish();
  } else {
    m.Node("output");
  }
  m.Finish();
  return scene;
}

SceneDescription ParseSceneFile(const std::filesystem::path& path, std::optional<uint64_t> seed) {
  // A scene file is hand-written YAML of a few kB; 16 MB leaves room for long inline waypoint lists.
  SceneDescription scene = ParseSceneText(ReadTextFile(path, uintmax_t{16} << 20), path.string(), path.parent_path(), seed);
  scene.file = path;
  return scene;
}

}  // namespace doe::sim
