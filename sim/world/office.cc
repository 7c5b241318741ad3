#include "sim/world/office.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <memory>
#include <string>
#include <utility>

#include <opencv2/core.hpp>

#include "core/error.h"
#include "core/text.h"
#include "sim/world/procedural_meshes.h"
#include "sim/world/procedural_textures.h"

namespace doe::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;
// Desks and the space around them (metres).
constexpr double kDeskWidth = 1.2, kDeskDepth = 0.7, kDeskHeight = 0.74, kDeskGap = 0.1;
constexpr double kChairZone = 0.7;       // in front of each desk, for its chair
constexpr double kChairReach = 0.345;    // no chair vertex is farther from the chair's axis
constexpr double kWalkway = 1.25;        // around the desks and chairs
constexpr double kWallZone = 0.45;       // along the north, east and west walls, for furniture
constexpr double kSouthClearance = 0.1;  // between the walkway and the south wall

using TexturePtr = std::shared_ptr<const Texture>;
using Vec3 = Eigen::Vector3f;

struct Plan {
  int rows = 0, per_row = 0;
  double area_width = 0, area_depth = 0;
  OfficeLayout layout;
};

// How the desks are arranged (rows of up to three) and the area they and their chairs take.
Plan DeskPlan(int desks) {
  Plan plan;
  plan.layout.walkway_width = kWalkway;
  if (desks <= 0) return plan;
  plan.rows = desks <= 3 ? 1 : 2;
  plan.per_row = (desks + plan.rows - 1) / plan.rows;
  plan.area_width = plan.per_row * kDeskWidth + (plan.per_row - 1) * kDeskGap;
  plan.area_depth = plan.rows * (kDeskDepth + kChairZone);
  return plan;
}

// The room the plan's desks need: walkways around them, and the furniture zones along the walls.
Eigen::Vector2d RoomFor(const Plan& plan) {
  return {plan.area_width + 2 * (kWalkway + kWallZone), plan.area_depth + 2 * kWalkway + kWallZone + kSouthClearance};
}

// A size rounded up to whole centimetres, for messages (4.45, not 4.449999999999999).
double Centimetres(double metres) { return std::ceil(metres * 100 - 1e-6) / 100; }

// Checks the ranges, then whether the desks fit with their walkways.
Plan MakePlan(const OfficeOptions& o) {
  auto range = [](const char* field, double v, double lo, double hi) {
    if (!(v >= lo && v <= hi))
      throw InputError(std::string("office ") + field + " = " + FormatNumber(v) + ": must be in [" +
                       FormatNumber(lo) + ", " + FormatNumber(hi) + "]");
  };
  range("width", o.width, 4.0, 30.0);
  range("depth", o.depth, 4.0, 30.0);
  range("height", o.height, 2.3, 6.0);
  range("detail", o.detail, 0.25, 4.0);
  if (o.desks < 0 || o.desks > 6)
    throw InputError("office desks = " + std::to_string(o.desks) + ": must be in 0..6");
  Plan plan = DeskPlan(o.desks);
  if (o.desks == 0) return plan;
  const Eigen::Vector2d need = RoomFor(plan);
  if (o.width < need.x() - 1e-9 || o.depth < need.y() - 1e-9)
    throw InputError("office desks = " + std::to_string(o.desks) + " need a room of at least " +
                     FormatNumber(Centimetres(need.x())) + " x " + FormatNumber(Centimetres(need.y())) +
                     " m (width x depth) to keep " + FormatNumber(kWalkway) +
                     " m walkways around them; got width = " + FormatNumber(o.width) + ", depth = " +
                     FormatNumber(o.depth));
  const double y1 = o.depth / 2 - kWallZone - kWalkway, y0 = y1 - plan.area_depth;
  const double x1 = plan.area_width / 2;
  OfficeLayout& l = plan.layout;
  l.desk_area = Eigen::AlignedBox2d(Eigen::Vector2d(-x1, y0), Eigen::Vector2d(x1, y1));
  l.walkway = Eigen::AlignedBox2d(Eigen::Vector2d(-x1 - kWalkway, y0 - kWalkway),
                                  Eigen::Vector2d(x1 + kWalkway, y1 + kWalkway));
  const double m = kWalkway / 2;
  l.walk_loop = {{-x1 - m, y0 - m}, {x1 + m, y0 - m}, {x1 + m, y1 + m}, {-x1 - m, y1 + m}};
  return plan;
}

Pose MakePose(double x, double y, double z, double yaw) {
  Pose p = Pose::Identity();
  p.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  p.translation() = Eigen::Vector3d(x, y, z);
  return p;
}

enum class Wall { kNorth, kSouth, kEast, kWest };

// Everything the builders share: options, random numbers, tessellation, shared materials, output.
class Office {
 public:
  explicit Office(const OfficeOptions& o) : o_(o), plan_(MakePlan(o)), rng_(Hash64(o.seed ^ 0x0ff1ceULL)) {
    room_edge_ = static_cast<float>(0.075 / o.detail);
    edge_ = static_cast<float>(0.05 / o.detail);
    small_edge_ = static_cast<float>(0.1 / o.detail);
    metal_ = Make(MetalTexture({256, 256}, Seed()));
    MetalOptions plastic;
    plastic.rgb = {0.13f, 0.13f, 0.14f};
    plastic.brushed = 0.0f;
    plastic.scratches = 0.4f;
    plastic_ = Make(MetalTexture({256, 256}, Seed(), plastic));
    NoiseOptions pages;
    pages.rgb_a = {0.80f, 0.77f, 0.68f};
    pages.rgb_b = {0.93f, 0.91f, 0.84f};
    pages.cells = 16;
    pages_ = Make(NoiseTexture({128, 128}, Seed(), pages));
    keyboard_ = Make(KeyboardTexture({512, 160}, Seed()));
    fabric_colours_ = {Vec3(0.20f, 0.24f, 0.34f), Vec3(0.30f, 0.30f, 0.32f), Vec3(0.45f, 0.12f, 0.10f),
                       Vec3(0.12f, 0.30f, 0.22f)};
  }

  std::vector<Object> Build() {
    BuildRoom();
    for (int r = 0; r < plan_.rows; ++r)
      for (int i = 0; i < plan_.per_row; ++i)
        if (r * plan_.per_row + i < o_.desks) BuildWorkplace(r, i);
    BuildWallFurniture();
    return std::move(objects_);
  }

 private:
  uint64_t Seed() { return rng_.Next(); }
  float Jitter(double amount) { return static_cast<float>(rng_.Uniform(-amount, amount)); }
  int Segments(int base) const { return std::max(6, static_cast<int>(std::lround(base * o_.detail))); }
  static TexturePtr Make(const cv::Mat& image) { return Texture::FromImage(image); }

  Object& Add(const std::string& class_name, const Pose& pose, const std::string& name = "") {
    Object object;
    object.name = name.empty() ? class_name + "_" + std::to_string(++counters_[class_name]) : name;
    object.class_name = class_name;
    object.world_from_object = pose;
    objects_.push_back(std::move(object));
    return objects_.back();
  }
  static void AddSurface(Object& object, TriangleMesh mesh, const TexturePtr& texture) {
    DOE_CHECK(texture != nullptr, "every surface has a texture");
    DOE_CHECK(MeshProblem(mesh).empty(), object.name + ": " + MeshProblem(mesh));
    object.surfaces.push_back({std::move(mesh), texture});
  }

  // Pose of something mounted on (or standing against) a wall: the object's -y faces into the room,
  // its +x runs to the right as seen from inside; `along` is measured along that right direction.
  Pose OnWall(Wall wall, double along, double z, double offset) const {
    const double w = o_.width / 2, d = o_.depth / 2;
    switch (wall) {
      case Wall::kNorth: return MakePose(along, d - offset, z, 0.0);
      case Wall::kSouth: return MakePose(-along, -d + offset, z, kPi);
      case Wall::kEast: return MakePose(w - offset, -along, z, -kPi / 2);
      case Wall::kWest: return MakePose(-w + offset, along, z, kPi / 2);
    }
    return Pose::Identity();
  }

  void BuildRoom() {
    const Vec3 min(static_cast<float>(-o_.width / 2), static_cast<float>(-o_.depth / 2), 0.0f);
    const Vec3 max(-min.x(), -min.y(), static_cast<float>(o_.height));
    TexturePtr floor_texture;
    MeshMapping floor_mapping;
    if (rng_.Chance(0.5)) {
      WoodOptions boards;
      boards.planks = 12;
      boards.rings = 6.0f;
      boards.rgb = Vec3(0.55f, 0.38f, 0.24f) * static_cast<float>(rng_.Uniform(0.8, 1.2));
      floor_texture = Make(WoodTexture({1024, 1024}, Seed(), boards));
      floor_mapping = TiledMapping(2.0f, room_edge_);
    } else {
      CarpetOptions carpet;
      carpet.rgb = rng_.Chance(0.5) ? Vec3(0.28f, 0.30f, 0.35f) : Vec3(0.36f, 0.31f, 0.26f);
      floor_texture = Make(CarpetTexture({512, 512}, Seed(), carpet));
      floor_mapping = TiledMapping(1.0f, room_edge_);
    }
    const std::array<Vec3, 4> paints = {Vec3(0.86f, 0.85f, 0.80f), Vec3(0.80f, 0.84f, 0.86f),
                                        Vec3(0.88f, 0.83f, 0.74f), Vec3(0.82f, 0.86f, 0.80f)};
    PlasterOptions paint;
    paint.rgb = paints[static_cast<size_t>(rng_.Int(0, 3))];
    paint.stains = 0.5f;
    PlasterOptions tiles;
    tiles.rgb = {0.92f, 0.92f, 0.90f};
    tiles.seams_x = tiles.seams_y = 2;
    tiles.stains = 0.5f;
    const RoomMeshes room = MakeRoom(min, max, floor_mapping, TiledMapping(1.4f, room_edge_),
                                     TiledMapping(1.2f, room_edge_), 0.005f);
    AddSurface(Add("floor", Pose::Identity(), "floor"), room.floor, floor_texture);
    AddSurface(Add("ceiling", Pose::Identity(), "ceiling"), room.ceiling,
               Make(PlasterTexture({512, 512}, Seed(), tiles)));
    const std::pair<const char*, const TriangleMesh*> walls[] = {{"wall_north", &room.wall_north},
                                                                 {"wall_south", &room.wall_south},
                                                                 {"wall_east", &room.wall_east},
                                                                 {"wall_west", &room.wall_west}};
    for (const auto& [name, mesh] : walls)
      AddSurface(Add("wall", Pose::Identity(), name), *mesh, Make(PlasterTexture({512, 512}, Seed(), paint)));
  }

  // One desk with its monitor(s), keyboard, mouse, chair and the lamp above it.
  void BuildWorkplace(int row, int index) {
    const Eigen::AlignedBox2d& area = plan_.layout.desk_area;
    const double x = area.min().x() + kDeskWidth / 2 + index * (kDeskWidth + kDeskGap);
    const double y = row == 0 ? area.min().y() + kChairZone + kDeskDepth / 2
                              : area.min().y() + kChairZone + 1.5 * kDeskDepth;
    const double yaw = row == 0 ? 0.0 : kPi;
    const Pose desk_pose = MakePose(x, y, 0.0, yaw);
    BuildDesk(desk_pose);
    const double top = kDeskHeight;
    if (rng_.Chance(0.35)) {  // two monitors side by side
      for (const double side : {-0.29, 0.29})
        BuildMonitor(desk_pose *
                     MakePose(side + Jitter(0.02), 0.12 + Jitter(0.03), top, -0.25 * side + Jitter(0.05)));
    } else {
      BuildMonitor(desk_pose * MakePose(Jitter(0.1), 0.12 + Jitter(0.04), top, Jitter(0.12)));
    }
    const double kx = Jitter(0.06);
    BuildKeyboard(desk_pose * MakePose(kx, -0.16 + Jitter(0.02), top, Jitter(0.08)));
    BuildMouse(desk_pose * MakePose(kx + 0.33 + Jitter(0.03), -0.15 + Jitter(0.03), top, Jitter(0.3)));
    BuildChair(desk_pose * MakePose(Jitter(0.05), -kDeskDepth / 2 - kChairZone / 2, 0.0, Jitter(0.35)));
    BuildLamp(MakePose(x, y, o_.height, 0.0));
  }

  void BuildDesk(const Pose& pose) {
    Object& desk = Add("desk", pose);
    WoodOptions wood;
    wood.rgb = rng_.Chance(0.5) ? Vec3(0.70f, 0.52f, 0.33f) : Vec3(0.50f, 0.34f, 0.21f);
    MeshMapping top_mapping;
    top_mapping.texture_size = {static_cast<float>(kDeskWidth), static_cast<float>(kDeskDepth)};
    top_mapping.max_edge = edge_;
    const float w = static_cast<float>(kDeskWidth / 2), d = static_cast<float>(kDeskDepth / 2);
    const float h = static_cast<float>(kDeskHeight);
    AddSurface(desk, MakeBox({-w, -d, h - 0.03f}, {w, d, h}, top_mapping),
               Make(WoodTexture({512, 512}, Seed(), wood)));
    TriangleMesh frame;
    const MeshMapping metal = TiledMapping(0.3f, edge_);
    for (const float sx : {-1.0f, 1.0f})
      for (const float sy : {-1.0f, 1.0f})
        frame.Append(MakeTube({sx * (w - 0.05f), sy * (d - 0.05f), 0.0f},
                              {sx * (w - 0.05f), sy * (d - 0.05f), h - 0.03f}, 0.025f, Segments(16), metal));
    frame.Append(
        MakeBox({-w + 0.08f, d - 0.07f, 0.35f}, {w - 0.08f, d - 0.05f, h - 0.03f}, metal));  // modesty panel
    AddSurface(desk, std::move(frame), metal_);
  }

  void BuildMonitor(const Pose& pose) {
    Object& monitor = Add("monitor", pose);
    const MeshMapping plastic = TiledMapping(0.25f, edge_ * 0.6f);
    TriangleMesh body;
    body.Append(MakeBox({-0.11f, -0.05f, 0.0f}, {0.11f, 0.13f, 0.015f}, plastic));    // foot
    body.Append(MakeBox({-0.025f, 0.05f, 0.015f}, {0.025f, 0.08f, 0.26f}, plastic));  // neck
    const float fw = 0.28f, z0 = 0.1f, z1 = 0.44f;
    body.Append(MakeBox({-fw, -0.02f, z0}, {fw, 0.015f, z1}, plastic));           // frame
    body.Append(MakeBox({-0.1f, 0.015f, 0.18f}, {0.1f, 0.05f, 0.36f}, plastic));  // back housing
    AddSurface(monitor, std::move(body), plastic_);
    MeshMapping screen;
    const float border = 0.012f;
    screen.texture_size = {2 * (fw - border), z1 - z0 - 2 * border};
    screen.max_edge = edge_ * 0.6f;
    AddSurface(monitor,
               MakeQuad({-fw + border, -0.0205f, z0 + border}, {2 * (fw - border), 0, 0},
                        {0, 0, z1 - z0 - 2 * border}, screen),
               Make(ScreenTexture({640, 384}, Seed())));
  }

  void BuildKeyboard(const Pose& pose) {
    Object& keyboard = Add("keyboard", pose);
    const Vec3 min(-0.22f, -0.07f, 0.0f), max(0.22f, 0.07f, 0.022f);
    MeshMapping keys;
    keys.texture_size = {max.x() - min.x(), max.y() - min.y()};
    keys.max_edge = edge_ * 0.5f;
    AddSurface(keyboard, MakeBox(min, max, keys, kBoxZMax), keyboard_);
    AddSurface(keyboard, MakeBox(min, max, TiledMapping(0.25f, edge_ * 0.5f), kBoxAllFaces & ~kBoxZMax),
               plastic_);
  }

  void BuildMouse(const Pose& pose) {
    Object& mouse = Add("mouse", pose);
    TriangleMesh shell = MakeSphere(0.03f, Segments(16), Segments(10), TiledMapping(0.1f));
    for (Vec3& p : shell.positions)
      p = Vec3(p.x() * 0.65f, p.y() * 1.6f, std::max(0.0f, p.z()) * 0.6f + 0.001f);
    for (size_t i = 0; i < shell.normals.size(); ++i) {
      const Vec3 n = shell.normals[i];
      shell.normals[i] = Vec3(n.x() / 0.65f, n.y() / 1.6f, n.z() / 0.6f).normalized();  // inverse-transpose
    }
    AddSurface(mouse, std::move(shell), plastic_);
  }

  // An office chair facing +y in its own frame (the back rest at -y).
  void BuildChair(const Pose& pose) {
    Object& chair = Add("chair", pose);
    const int seg = Segments(16);
    TriangleMesh base;
    const float phase = Jitter(kPi);
    for (int k = 0; k < 5; ++k) {
      const float a = phase + static_cast<float>(2 * kPi * k / 5);
      base.Append(Placed(MakeBox({0.02f, -0.02f, 0.06f}, {0.28f, 0.02f, 0.095f}, TiledMapping(0.2f, edge_)),
                         a, Vec3::Zero()));
      const Vec3 dir(std::cos(a), std::sin(a), 0.0f), side(-dir.y(), dir.x(), 0.0f);
      const Vec3 centre = 0.27f * dir + Vec3(0, 0, 0.032f);
      base.Append(MakeTube(centre - 0.012f * side, centre + 0.012f * side, 0.03f, seg, TiledMapping(0.1f)));
    }
    // Arm rests.
    for (const float sx : {-1.0f, 1.0f}) {
      base.Append(MakeBox({sx * 0.24f - 0.02f, -0.05f, 0.49f}, {sx * 0.24f + 0.02f, -0.01f, 0.68f},
                          TiledMapping(0.2f, edge_)));
      base.Append(MakeBox({sx * 0.24f - 0.03f, -0.16f, 0.68f}, {sx * 0.24f + 0.03f, 0.12f, 0.71f},
                          TiledMapping(0.2f, edge_)));
    }
    AddSurface(chair, std::move(base), plastic_);
    TriangleMesh column;
    CylinderShape gas;
    gas.radius_bottom = 0.03f;
    gas.radius_top = 0.022f;
    gas.height = 0.36f;
    gas.segments = Segments(24);
    column.Append(Placed(MakeCylinder(gas, TiledMapping(0.2f, edge_)), 0.0f, {0, 0, 0.06f}));
    column.Append(
        MakeBox({-0.03f, -0.25f, 0.43f}, {0.03f, -0.21f, 0.62f}, TiledMapping(0.2f, edge_)));  // back support
    AddSurface(chair, std::move(column), metal_);
    FabricOptions fabric;
    fabric.rgb = fabric_colours_[static_cast<size_t>(rng_.Int(0, 3))];
    fabric.rgb2 = fabric.rgb * 0.8f;
    fabric.thread_px = 3;
    fabric.twill = rng_.Chance(0.5);
    const MeshMapping cloth = TiledMapping(0.2f, edge_ * 0.7f);
    TriangleMesh cushions = MakeBox({-0.22f, -0.21f, 0.42f}, {0.22f, 0.22f, 0.49f}, cloth);
    TriangleMesh back = MakeBox({-0.21f, -0.03f, 0.0f}, {0.21f, 0.03f, 0.45f}, cloth);
    back.Transform(Eigen::AngleAxisf(0.08f, Vec3::UnitX()).toRotationMatrix(), {0.0f, -0.2f, 0.56f});
    cushions.Append(back);
    AddSurface(chair, std::move(cushions), Make(FabricTexture({384, 384}, Seed(), fabric)));
    for (const Surface& s : chair.surfaces)
      for (const Vec3& p : s.mesh.positions)
        DOE_CHECK(std::hypot(p.x(), p.y()) <= kChairReach, "chair parts stay within the chair zone");
  }

  void BuildLamp(const Pose& ceiling_pose) {
    Object& lamp = Add("lamp", ceiling_pose);
    PlasterOptions diffuser;
    diffuser.rgb = {0.97f, 0.97f, 0.95f};
    diffuser.seams_x = diffuser.seams_y = 6;
    diffuser.stains = 0.0f;
    if (!lamp_) lamp_ = Make(PlasterTexture({256, 256}, Seed(), diffuser));
    AddSurface(lamp, MakeBox({-0.3f, -0.3f, -0.025f}, {0.3f, 0.3f, -0.002f}, TiledMapping(0.6f, edge_)),
               lamp_);
  }

  // A shelf standing against a wall (back at +y), `levels` compartments filled with books.
  void BuildShelf(const Pose& pose, float width, float depth, float height, int levels) {
    Object& shelf = Add("shelf", pose);
    WoodOptions wood;
    wood.rgb = Vec3(0.74f, 0.58f, 0.40f) * static_cast<float>(rng_.Uniform(0.75, 1.1));
    wood.rings = 14.0f;
    const MeshMapping boards = TiledMapping(0.6f, edge_ * 1.5f);
    const float t = 0.02f, w = width / 2, d = depth / 2;
    TriangleMesh frame;
    frame.Append(MakeBox({-w, -d, 0.0f}, {-w + t, d, height}, boards));
    frame.Append(MakeBox({w - t, -d, 0.0f}, {w, d, height}, boards));
    frame.Append(MakeBox({-w + t, d - 0.01f, 0.0f}, {w - t, d, height}, boards));  // back panel
    const float pitch = (height - t) / levels;
    for (int i = 0; i <= levels; ++i) {
      const float z = i * pitch;
      frame.Append(MakeBox({-w + t, -d, i == 0 ? 0.0f : z},
                           {w - t, d - 0.01f, z + t + (i == 0 ? 0.06f : 0.0f)}, boards));
    }
    AddSurface(shelf, std::move(frame), Make(WoodTexture({512, 512}, Seed(), wood)));
    // Books: spines from one atlas, pages and covers from a shared paper texture.
    constexpr int kSpines = 48;
    TriangleMesh spines, pages;
    int spine = 0;
    for (int level = 0; level < levels; ++level) {
      const float z0 = level * pitch + t + (level == 0 ? 0.06f : 0.0f),
                  clear = (level + 1) * pitch - z0 - 0.01f;
      if (level == levels - 1 && rng_.Chance(0.3)) continue;  // an empty top shelf
      float x = -w + t + 0.005f + static_cast<float>(rng_.Uniform(0, 0.1));
      while (true) {
        if (rng_.Chance(0.04)) x += static_cast<float>(rng_.Uniform(0.04, 0.15));  // a gap
        const float bw = static_cast<float>(rng_.Uniform(0.018, 0.05));
        if (x + bw > w - t - 0.005f) break;
        const float bh = std::min(0.34f, clear * static_cast<float>(rng_.Uniform(0.62, 0.95)));
        const float bd = std::min(depth - 0.04f, static_cast<float>(rng_.Uniform(0.15, 0.24)));
        const float front = -d + 0.01f + static_cast<float>(rng_.Uniform(0, 0.025));
        const Vec3 min(x, front, z0), max(x + bw, front + bd, z0 + bh);
        MeshMapping atlas;
        atlas.texture_size = {bw * kSpines, bh};
        atlas.uv_offset = {static_cast<float>(spine % kSpines) / kSpines, 0.0f};
        atlas.max_edge = small_edge_;
        spines.Append(MakeBox(min, max, atlas, kBoxYMin));
        pages.Append(MakeBox(min, max, TiledMapping(0.15f, small_edge_), kBoxXMin | kBoxXMax | kBoxZMax));
        ++spine;
        x += bw + 0.001f;
      }
    }
    if (spine > 0) {
      AddSurface(shelf, std::move(spines), Make(BookSpinesTexture({kSpines * 24, 512}, Seed(), kSpines)));
      AddSurface(shelf, std::move(pages), pages_);
    }
  }

  // A poster (optionally framed) flat on a wall, centred at `along`, `z`.
  void BuildPoster(Wall wall, double along, double z, bool portrait) {
    const float w = portrait ? 0.594f : 0.841f, h = portrait ? 0.841f : 0.594f;
    Object& poster = Add("poster", OnWall(wall, along, z - h / 2, 0.0));
    MeshMapping print;
    print.texture_size = {w, h};
    print.max_edge = edge_;
    const cv::Size size = portrait ? cv::Size(512, 724) : cv::Size(724, 512);
    AddSurface(poster, MakeQuad({-w / 2, -0.006f, 0.0f}, {w, 0, 0}, {0, 0, h}, print),
               Make(PosterTexture(size, Seed())));
    if (rng_.Chance(0.5)) {
      const float f = 0.02f;
      const MeshMapping mapping = TiledMapping(0.3f, edge_);
      TriangleMesh frame;
      frame.Append(MakeBox({-w / 2 - f, -0.012f, -f}, {w / 2 + f, 0.0f, 0.0f}, mapping));
      frame.Append(MakeBox({-w / 2 - f, -0.012f, h}, {w / 2 + f, 0.0f, h + f}, mapping));
      frame.Append(MakeBox({-w / 2 - f, -0.012f, 0.0f}, {-w / 2, 0.0f, h}, mapping));
      frame.Append(MakeBox({w / 2, -0.012f, 0.0f}, {w / 2 + f, 0.0f, h}, mapping));
      AddSurface(poster, std::move(frame), rng_.Chance(0.5) ? metal_ : plastic_);
    }
  }

  void BuildWhiteboard(Wall wall, double along) {
    Object& board = Add("whiteboard", OnWall(wall, along, 0.9, 0.0));
    const float w = 1.2f, h = 0.9f;
    MeshMapping surface;
    surface.texture_size = {w, h};
    surface.max_edge = edge_;
    AddSurface(board, MakeQuad({-w / 2, -0.015f, 0.0f}, {w, 0, 0}, {0, 0, h}, surface),
               Make(WhiteboardTexture({800, 600}, Seed())));
    const float f = 0.025f;
    const MeshMapping mapping = TiledMapping(0.3f, edge_);
    TriangleMesh frame;
    frame.Append(MakeBox({-w / 2 - f, -0.025f, -f}, {w / 2 + f, 0.0f, 0.0f}, mapping));
    frame.Append(MakeBox({-w / 2 - f, -0.025f, h}, {w / 2 + f, 0.0f, h + f}, mapping));
    frame.Append(MakeBox({-w / 2 - f, -0.025f, 0.0f}, {-w / 2, 0.0f, h}, mapping));
    frame.Append(MakeBox({w / 2, -0.025f, 0.0f}, {w / 2 + f, 0.0f, h}, mapping));
    frame.Append(MakeBox({-0.3f, -0.08f, -f - 0.02f}, {0.3f, 0.0f, -f}, mapping));  // marker tray
    AddSurface(board, std::move(frame), metal_);
  }

  void BuildDoor(Wall wall, double along) {
    Object& door = Add("door", OnWall(wall, along, 0.0, 0.0));
    const float w = 0.9f, h = 2.05f;
    WoodOptions wood;
    wood.rgb = Vec3(0.62f, 0.45f, 0.30f) * static_cast<float>(rng_.Uniform(0.8, 1.15));
    wood.rings = 20.0f;
    cv::Mat grain = WoodTexture({512, 1024}, Seed(), wood);
    cv::rotate(grain, grain, cv::ROTATE_90_CLOCKWISE);  // grain along the door's height
    MeshMapping leaf;
    leaf.texture_size = {w, h};
    leaf.max_edge = edge_;
    AddSurface(door, MakeBox({-w / 2, -0.04f, 0.0f}, {w / 2, 0.0f, h}, leaf), Make(grain));
    const MeshMapping mapping = TiledMapping(0.3f, edge_);
    TriangleMesh metal;
    metal.Append(
        MakeTube({w / 2 - 0.08f, -0.04f, 1.0f}, {w / 2 - 0.08f, -0.09f, 1.0f}, 0.01f, Segments(12), mapping));
    metal.Append(MakeTube({w / 2 - 0.08f, -0.09f, 1.0f}, {w / 2 - 0.22f, -0.09f, 1.0f}, 0.011f, Segments(12),
                          mapping));
    metal.Append(MakeBox({w / 2 - 0.1f, -0.045f, 0.9f}, {w / 2 - 0.06f, -0.04f, 1.1f}, mapping));
    AddSurface(door, std::move(metal), metal_);
    NoiseOptions paint;
    paint.rgb_a = {0.86f, 0.86f, 0.84f};
    paint.rgb_b = {0.95f, 0.95f, 0.93f};
    TriangleMesh casing;
    const float c = 0.06f;
    casing.Append(MakeBox({-w / 2 - c, -0.015f, 0.0f}, {-w / 2, 0.0f, h + c}, mapping));
    casing.Append(MakeBox({w / 2, -0.015f, 0.0f}, {w / 2 + c, 0.0f, h + c}, mapping));
    casing.Append(MakeBox({-w / 2, -0.015f, h}, {w / 2, 0.0f, h + c}, mapping));
    AddSurface(door, std::move(casing), Make(NoiseTexture({128, 128}, Seed(), paint)));
  }

  void BuildPlant(double x, double y) {
    Object& plant = Add("plant", MakePose(x, y, 0.0, Jitter(kPi)));
    NoiseOptions clay;
    clay.rgb_a = {0.55f, 0.27f, 0.15f};
    clay.rgb_b = {0.72f, 0.40f, 0.24f};
    CylinderShape pot;
    pot.radius_bottom = 0.13f;
    pot.radius_top = 0.17f;
    pot.height = 0.32f;
    pot.segments = Segments(32);
    pot.cap_top = false;
    AddSurface(plant, MakeCylinder(pot, TiledMapping(0.4f, edge_)),
               Make(NoiseTexture({256, 256}, Seed(), clay)));
    NoiseOptions soil;
    soil.rgb_a = {0.10f, 0.07f, 0.05f};
    soil.rgb_b = {0.28f, 0.20f, 0.13f};
    soil.cells = 24;
    CylinderShape disc;
    disc.radius_bottom = disc.radius_top = 0.16f;
    disc.height = 0.005f;
    disc.segments = Segments(32);
    disc.cap_bottom = false;
    TriangleMesh earth = Placed(MakeCylinder(disc, TiledMapping(0.3f, edge_)), 0.0f, {0, 0, 0.31f});
    earth.Append(MakeTube({0, 0, 0.31f}, {0, 0, 0.7f}, 0.015f, Segments(8), TiledMapping(0.3f)));
    AddSurface(plant, std::move(earth), Make(NoiseTexture({128, 128}, Seed(), soil)));
    TriangleMesh foliage;
    const int blobs = 7;
    for (int i = 0; i < blobs; ++i) {
      const bool crown = i == blobs - 1;
      const float r = crown ? 0.12f : static_cast<float>(rng_.Uniform(0.08, 0.12));
      const float a = static_cast<float>(2 * kPi * i / (blobs - 1)) + Jitter(0.3);
      const float radial = crown ? 0.0f : 0.07f;
      const Vec3 centre(radial * std::cos(a), radial * std::sin(a),
                        crown ? 1.0f : static_cast<float>(rng_.Uniform(0.6, 0.9)));
      foliage.Append(Placed(MakeSphere(r, Segments(20), Segments(12), TiledMapping(0.25f)), 0.0f, centre));
    }
    AddSurface(plant, std::move(foliage), Make(LeavesTexture({256, 256}, Seed())));
  }

  // Cardboard boxes (some stacked) filling a strip along the east wall next to the north corner.
  void BuildBoxes() {
    const double x_max = o_.width / 2 - 0.015, x_min = o_.width / 2 - kWallZone + 0.01;
    const double y_top = o_.depth / 2 - 0.015, y_limit = o_.depth / 2 - 1.4;
    const TexturePtr cardboard[2] = {Make(CardboardTexture({512, 512}, Seed())),
                                     Make(CardboardTexture({512, 512}, Seed()))};
    double cursor = y_top;
    for (int guard = 0; guard < 8; ++guard) {
      const float sx = static_cast<float>(rng_.Uniform(0.3, 0.4)),
                  sy = static_cast<float>(rng_.Uniform(0.3, 0.45));
      const float sz = static_cast<float>(rng_.Uniform(0.25, 0.42));
      const double yaw = Jitter(0.08);
      const double ex = 0.5 * (std::abs(std::cos(yaw)) * sx + std::abs(std::sin(yaw)) * sy);
      const double ey = 0.5 * (std::abs(std::sin(yaw)) * sx + std::abs(std::cos(yaw)) * sy);
      if (cursor - 2 * ey < y_limit || x_max - 2 * ex < x_min) break;
      const double cx = x_max - ex, cy = cursor - ey;
      cursor -= 2 * ey + rng_.Uniform(0.02, 0.12);
      Object& box = Add("box", MakePose(cx, cy, 0.0, yaw));
      AddSurface(box, MakeBox({-sx / 2, -sy / 2, 0.0f}, {sx / 2, sy / 2, sz}, TiledMapping(0.5f, edge_)),
                 cardboard[rng_.Int(0, 1)]);
      if (rng_.Chance(0.6)) {  // a smaller box on top, turned a little
        const float k = static_cast<float>(rng_.Uniform(0.6, 0.85));
        Object& top = Add("box", MakePose(cx, cy, sz, yaw + Jitter(0.15)));
        AddSurface(top,
                   MakeBox({-k * sx / 2, -k * sy / 2, 0.0f}, {k * sx / 2, k * sy / 2, k * sz},
                           TiledMapping(0.5f, edge_)),
                   cardboard[rng_.Int(0, 1)]);
      }
    }
  }

  void BuildWallFurniture() {
    const double w = o_.width / 2, d = o_.depth / 2;
    const double area_y = plan_.layout.desk_area.isEmpty() ? 0.0 : plan_.layout.desk_area.center().y();
    // North wall: the book shelf between two posters.
    const float shelf_w = static_cast<float>(std::min(1.6, o_.width - 2.6));
    BuildShelf(OnWall(Wall::kNorth, 0.0, 0.0, 0.17), shelf_w, 0.32f,
               static_cast<float>(std::min(1.9, o_.height - 0.5)), 5);
    const double poster_x = shelf_w / 2 + 0.35 + 0.3;
    if (poster_x + 0.35 < w) {
      BuildPoster(Wall::kNorth, -poster_x + Jitter(0.1), 1.45 + Jitter(0.05), true);
      BuildPoster(Wall::kNorth, poster_x + Jitter(0.1), 1.45 + Jitter(0.05), rng_.Chance(0.7));
    }
    // West wall: a low shelf with a poster above it, the door near the south corner, a plant in the
    // north corner. Positions are along +y (the west wall's right as seen from inside).
    const double low_y = std::clamp(area_y, -d + 1.9, d - 1.0);
    BuildShelf(OnWall(Wall::kWest, low_y, 0.0, 0.16), 0.9f, 0.3f, 1.15f, 3);
    BuildPoster(Wall::kWest, low_y, 1.8, false);
    BuildDoor(Wall::kWest, -d + 0.75);
    BuildPlant(-w + 0.24, d - 0.24);
    // East wall: the whiteboard facing the desks, boxes towards the north corner.
    BuildWhiteboard(Wall::kEast, -std::clamp(area_y, -d + 1.0, d - 2.2));
    BuildBoxes();
    // South wall: two posters.
    BuildPoster(Wall::kSouth, -1.2 + Jitter(0.1), 1.5, true);
    BuildPoster(Wall::kSouth, 1.2 + Jitter(0.1), 1.5, rng_.Chance(0.5));
  }

  const OfficeOptions o_;
  const Plan plan_;
  Rng rng_;
  float room_edge_ = 0, edge_ = 0, small_edge_ = 0;
  TexturePtr metal_, plastic_, pages_, keyboard_, lamp_;
  std::array<Vec3, 4> fabric_colours_;
  std::map<std::string, int> counters_;
  std::vector<Object> objects_;
};

}  // namespace

void OfficeOptions::Check() const { MakePlan(*this); }

OfficeLayout PlanOffice(const OfficeOptions& options) { return MakePlan(options).layout; }

Eigen::Vector2d OfficeRoomForDesks(int desks) {
  if (desks < 0 || desks > 6) throw InputError("office desks = " + std::to_string(desks) + ": must be in 0..6");
  const Eigen::Vector2d smallest(4.0, 4.0);
  return desks == 0 ? smallest : RoomFor(DeskPlan(desks)).cwiseMax(smallest);
}

std::vector<Object> BuildOffice(const OfficeOptions& options) { return Office(options).Build(); }

}  // namespace doe::sim
