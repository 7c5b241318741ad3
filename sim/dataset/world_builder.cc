#include "sim/dataset/world_builder.h"

#include <cmath>
#include <numbers>

#include <map>
#include <set>
#include <tuple>

#include <opencv2/imgcodecs.hpp>

#include "core/error.h"
#include "core/image.h"
#include "core/trajectory.h"
#include "sim/world/mesh_loader.h"
#include "sim/world/office.h"
#include "sim/world/procedural_meshes.h"
#include "sim/world/procedural_textures.h"

namespace doe::sim {

namespace {

// Rethrows an InputError with the scene file's position of the entity in front, unless the message
// already names a position in the scene file (e.g. of the entity's texture).
template <typename F>
auto At(const SourceLocation& location, F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const InputError& e) {
    const std::string file = location.where.substr(0, location.where.find(':'));
    if (std::string_view(e.what()).starts_with(file + ":")) throw;
    throw InputError(location.where + ": " + e.what());
  }
}

constexpr int kProceduralSize = 512;

cv::Mat ProceduralImage(const std::string& name, uint64_t seed) {
  const cv::Size size(kProceduralSize, kProceduralSize);
  if (name == "wood") return WoodTexture(size, seed);
  if (name == "fabric") return FabricTexture(size, seed);
  if (name == "carpet") return CarpetTexture(size, seed);
  if (name == "plaster") return PlasterTexture(size, seed);
  if (name == "poster") return PosterTexture(size, seed);
  if (name == "screen") return ScreenTexture(size, seed);
  if (name == "books") return BookSpinesTexture(size, seed, 24);
  if (name == "cardboard") return CardboardTexture(size, seed);
  if (name == "checker") return CheckerTexture(size, 8);
  if (name == "metal") return MetalTexture(size, seed);
  if (name == "noise") return NoiseTexture(size, seed);
  throw InputError("unknown procedural texture '" + name + "'");
}

std::shared_ptr<const Texture> MakeTexture(const TextureDesc& desc) {
  switch (desc.kind) {
    case TextureDesc::Kind::kProcedural: return Texture::FromImage(ProceduralImage(desc.procedural, desc.seed));
    case TextureDesc::Kind::kColor: return Texture::Constant(desc.color);
    case TextureDesc::Kind::kFile: {
      std::error_code ec;
      if (!std::filesystem::is_regular_file(desc.file, ec))
        throw InputError(desc.location.where + ": texture file " + desc.file.string() + " does not exist");
      CheckImageFile(desc.file);
      const cv::Mat image = cv::imread(desc.file.string(), cv::IMREAD_COLOR);
      if (image.empty())
        throw InputError(desc.location.where + ": texture file " + desc.file.string() + " cannot be decoded");
      return Texture::FromImage(image);
    }
    case TextureDesc::Kind::kNone: break;
  }
  return Texture::Constant({0.6f, 0.6f, 0.6f});
}

Pose ObjectPose(const ObjectDesc& o) {
  const Eigen::Vector3d r = o.rotation_deg * (std::numbers::pi / 180.0);
  Pose pose = Pose::Identity();
  pose.linear() = (Eigen::AngleAxisd(r.z(), Eigen::Vector3d::UnitZ()) *
                   Eigen::AngleAxisd(r.y(), Eigen::Vector3d::UnitY()) *
                   Eigen::AngleAxisd(r.x(), Eigen::Vector3d::UnitX()))
                      .toRotationMatrix();
  pose.translation() = o.position;
  return pose;
}

Object BuildObject(const ObjectDesc& desc) {
  Object object;
  object.name = desc.name;
  object.class_name = desc.class_name;
  object.world_from_object = ObjectPose(desc);
  Surface surface;
  const auto world_size = static_cast<float>(desc.texture.world_size);
  if (desc.shape == ObjectDesc::Shape::kBox) {
    const Eigen::Vector3f half = (0.5 * desc.size).cast<float>();
    surface.mesh = MakeBox(Eigen::Vector3f(-half.x(), -half.y(), 0.0f),
                           Eigen::Vector3f(half.x(), half.y(), 2.0f * half.z()), TiledMapping(world_size, 0.1f));
    surface.texture = MakeTexture(desc.texture);
  } else if (desc.shape == ObjectDesc::Shape::kCylinder) {
    CylinderShape shape;
    shape.radius_bottom = shape.radius_top = static_cast<float>(desc.size.x());
    shape.height = static_cast<float>(desc.size.z());
    shape.segments = 48;
    surface.mesh = MakeCylinder(shape, TiledMapping(world_size));
    surface.texture = MakeTexture(desc.texture);
  } else {
    LoadedMesh loaded = LoadMeshFile(desc.mesh_file, static_cast<float>(desc.scale));
    surface.mesh = std::move(loaded.mesh);
    if (desc.texture.kind != TextureDesc::Kind::kNone) surface.texture = MakeTexture(desc.texture);
    else if (!loaded.texture.empty()) surface.texture = Texture::FromImage(loaded.texture);
    else surface.texture = Texture::Constant({0.6f, 0.6f, 0.6f});
  }
  object.surfaces.push_back(std::move(surface));
  return object;
}

}  // namespace

World BuildWorld(const SceneDescription& scene, std::vector<std::unique_ptr<Actor>>* actors) {
  World world;
  if (scene.office.enabled) {
    OfficeOptions office;
    office.width = scene.office.width;
    office.depth = scene.office.depth;
    office.height = scene.office.height;
    office.desks = scene.office.desks;
    office.detail = scene.office.detail;
    office.seed = scene.office.seed;
    try {
      world.objects = BuildOffice(office);
    } catch (const InputError& e) {
      const std::string& where = scene.office.location.where;
      throw InputError((where.empty() ? scene.file.string() : where) + ": world.office: " + e.what());
    }
  }
  for (const ObjectDesc& desc : scene.objects)
    world.objects.push_back(At(desc.location, [&] { return BuildObject(desc); }));
  const size_t first_scene_object = world.objects.size() - scene.objects.size();
  std::vector<std::unique_ptr<Actor>> built;
  for (const PersonDesc& person : scene.people) {
    built.push_back(AddPerson(person, &world));
    if (!person.push) continue;
    Object object = At(person.push->location, [&] { return BuildObject(*person.push); });
    object.dynamic = true;
    object.movable = true;
    world.objects.push_back(std::move(object));
    built.push_back(MakePushedActor(world.objects.size() - 1, person));
  }
  for (const MoverDesc& mover : scene.movers) {
    Object object = At(mover.object.location, [&] { return BuildObject(mover.object); });
    object.dynamic = true;
    world.objects.push_back(std::move(object));
    built.push_back(MakeMoverActor(world.objects.size() - 1, mover));
  }
  if (actors) *actors = std::move(built);
  if (world.objects.empty()) throw InputError(scene.file.string() + ": the scene has no objects (office: false and no objects)");
  if (world.objects.size() > 65535) throw InputError(scene.file.string() + ": more than 65535 objects");

  std::set<std::string> names;
  for (size_t i = 0; i < world.objects.size(); ++i) {
    Object& o = world.objects[i];
    if (!names.insert(o.name).second) {
      const bool from_objects = i >= first_scene_object && i < first_scene_object + scene.objects.size();
      const std::string where =
          from_objects ? scene.objects[i - first_scene_object].location.where : scene.file.string();
      throw InputError(where + ": object name '" + o.name + "' is used twice");
    }
    o.instance_id = static_cast<uint16_t>(i + 1);
  }
  world.ambient = scene.ambient;
  for (const LightDesc& l : scene.lights) {
    Light light;
    light.type = l.type == LightDesc::Type::kPoint ? Light::Type::kPoint : Light::Type::kDirectional;
    light.direction = l.direction.normalized();
    light.position = l.position;
    light.color = l.color;
    light.cast_shadows = l.shadows;
    world.lights.push_back(light);
  }
  return world;
}

std::unique_ptr<CameraMotion> BuildCameraMotion(const SceneDescription& scene) {
  const MotionDesc& m = scene.motion;
  return At(m.location, [&]() -> std::unique_ptr<CameraMotion> {
    auto anchor = [&] { return LookAt(m.eye, m.look_at); };  // static, xyz, rpy, replay
    switch (m.type) {
      case MotionType::kHalfsphere: {
        HalfsphereMotionOptions o;
        o.centre = m.center;
        o.radius_m = m.radius;
        o.target = m.target;
        o.azimuth_deg = m.azimuth_deg;
        o.elevation_deg = m.elevation_deg;
        o.azimuth_period_s = m.period;
        o.elevation_period_s = m.period * 2.0 / 3.0;
        return MakeHalfsphereMotion(o);
      }
      case MotionType::kWaypoints: {
        WaypointMotionOptions o;
        for (const auto& w : m.waypoints) o.keys.push_back({w.time, LookAt(w.eye, w.look_at)});
        return MakeWaypointMotion(o);
      }
      case MotionType::kStatic: {
        StaticMotionOptions o;
        o.anchor = anchor();
        o.jitter.translation_m = m.jitter_m;
        o.jitter.rotation_deg = m.jitter_deg;
        o.jitter.seed = m.seed;
        return MakeStaticMotion(o);
      }
      case MotionType::kXyz: {
        XyzMotionOptions o;
        o.anchor = anchor();
        o.amplitude_m = m.amplitude_m;
        o.period_s = m.period;
        o.jitter.seed = m.seed;
        return MakeXyzMotion(o);
      }
      case MotionType::kRpy: {
        RpyMotionOptions o;
        o.anchor = anchor();
        o.roll_deg = m.amplitude_deg.x();
        o.pitch_deg = m.amplitude_deg.y();
        o.yaw_deg = m.amplitude_deg.z();
        o.period_s = m.period;
        o.jitter.seed = m.seed;
        return MakeRpyMotion(o);
      }
      case MotionType::kReplay: {
        ReplayMotionOptions o;
        TrajectoryFile file = ReadTumTrajectory(m.replay_file);
        o.trajectory = std::move(file.trajectory);
        o.anchor = anchor();
        o.source = m.replay_file.string();
        return MakeReplayMotion(o);
      }
    }
    throw InputError("unknown motion type " + std::to_string(static_cast<int>(m.type)));
  });
}

}  // namespace doe::sim
