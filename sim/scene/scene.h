// A scene file parsed into plain data (see scenes/README.md for the format). Nothing here touches a
// renderer: the world builder (sim/dataset/world_builder.h) turns a SceneDescription into a World, so the
// parser is testable on its own. Paths are resolved relative to the scene file.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/camera.h"

namespace doe::sim {

// The named choices of a scene file are parsed once into enums; each has its list of names (in enum
// order, the values the parser accepts) and a name function for messages and manifests.

// Sensor depth noise (SensorDesc::depth_model).
enum class DepthModel { kNone, kKinectV1, kNguyen };
inline const std::vector<std::string> kDepthModels = {"none", "kinect_v1", "nguyen"};
inline const std::string& DepthModelName(DepthModel m) { return kDepthModels[static_cast<size_t>(m)]; }

// How the camera moves (MotionDesc::type).
enum class MotionType { kStatic, kXyz, kRpy, kHalfsphere, kWaypoints, kReplay };
inline const std::vector<std::string> kMotionTypes = {"static", "xyz", "rpy", "halfsphere", "waypoints", "replay"};
inline const std::string& MotionTypeName(MotionType t) { return kMotionTypes[static_cast<size_t>(t)]; }

// What a person does (PersonDesc::action).
enum class PersonAction { kWalk, kStand, kSit };
inline const std::vector<std::string> kPersonActions = {"walk", "stand", "sit"};
inline const std::string& PersonActionName(PersonAction a) { return kPersonActions[static_cast<size_t>(a)]; }

// The simulated detector's profiles (DetectorDesc::profile, sim/dataset/detector.h's
// DetectorProfile::FromName, `doe run --detector-profile`).
inline const std::vector<std::string> kDetectorProfiles = {"yolo-tiny", "perfect"};

// Where in the scene file an entity was written, for messages at build time ("file:line:col").
struct SourceLocation {
  std::string where;
};

struct TextureDesc {
  enum class Kind { kNone, kProcedural, kFile, kColor };
  Kind kind = Kind::kNone;
  std::string procedural;           // kProcedural: wood, fabric, poster, ...
  std::filesystem::path file;       // kFile: a PNG or JPEG
  Eigen::Vector3f color{0.7f, 0.7f, 0.7f};  // kColor: rgb in [0, 1]
  uint64_t seed = 1;                // kProcedural
  double world_size = 1.0;          // metres covered by one repeat of the texture
  SourceLocation location;
};

struct ObjectDesc {
  enum class Shape { kBox, kCylinder, kMesh };
  std::string name;
  std::string class_name;            // defaults to the shape ("box", "cylinder") or "mesh"
  Shape shape = Shape::kBox;
  Eigen::Vector3d size{0.5, 0.5, 0.5};  // box: extents; cylinder: (radius, unused, height)
  std::filesystem::path mesh_file;   // kMesh: OBJ, glTF, Collada, ... (through assimp)
  double scale = 1.0;                // kMesh: uniform scale
  TextureDesc texture;               // kNone on a mesh: the file's own texture, or grey
  Eigen::Vector3d position{0, 0, 0};     // world position of the object's origin (metres)
  Eigen::Vector3d rotation_deg{0, 0, 0}; // roll, pitch, yaw about x, y, z (R = Rz Ry Rx)
  SourceLocation location;
};

struct OfficeDesc {
  bool enabled = true;       // the built-in procedural office
  double width = 6.0, depth = 5.0, height = 2.8;
  int desks = 2;
  double detail = 1.0;       // tessellation multiplier
  uint64_t seed = 1;         // defaults to the scene seed
  SourceLocation location;   // of the `office` mapping, when it is one
};

struct LightDesc {
  enum class Type { kDirectional, kPoint };
  Type type = Type::kDirectional;
  Eigen::Vector3d direction{0.3, 0.5, -1.0};  // kDirectional: travel direction
  Eigen::Vector3d position{0, 0, 2.5};        // kPoint
  Eigen::Vector3f color{0.6f, 0.6f, 0.6f};
  bool shadows = true;
};

struct MotionDesc {
  MotionType type = MotionType::kStatic;
  Eigen::Vector3d eye{0.0, -1.8, 1.3};       // anchor position (static, xyz, rpy, replay)
  Eigen::Vector3d look_at{0.0, 1.0, 0.9};    // anchor viewing target
  double jitter_m = 0.005, jitter_deg = 0.3; // static: hand-held jitter amplitude
  Eigen::Vector3d amplitude_m{0.25, 0.15, 0.25};    // xyz: along camera x, y, z
  Eigen::Vector3d amplitude_deg{15.0, 15.0, 20.0};  // rpy: roll, pitch, yaw
  double period = 12.0;                      // seconds, xyz / rpy / halfsphere
  Eigen::Vector3d center{0.0, -1.4, 1.3};    // halfsphere: sphere centre
  double radius = 0.5;                       // halfsphere
  double azimuth_deg = 60.0;                 // halfsphere: peak sideways angle (period: `period`)
  double elevation_deg = 35.0;               // halfsphere: peak up/down angle (period: 2/3 `period`)
  Eigen::Vector3d target{0.0, 1.0, 0.9};     // halfsphere: point looked at
  struct Waypoint {
    double time = 0;
    Eigen::Vector3d eye, look_at;
  };
  std::vector<Waypoint> waypoints;           // waypoints: >= 2, times increasing
  std::filesystem::path replay_file;         // replay: a TUM trajectory
  uint64_t seed = 1;                         // defaults to the scene seed
  SourceLocation location;
};

// A path on the floor: waypoints (x, y) walked at constant speed, heading along the path.
struct FloorPathDesc {
  std::vector<Eigen::Vector2d> points;  // >= 2 waypoints, metres, world frame
  bool loop = true;                     // closed loop (back to the first point) or back and forth
  double speed = 1.2;                   // m/s along the path
  double start = 0.0;                   // distance along the path at t = 0, metres
};

struct PersonDesc {
  std::string name;
  // The model: a file (glTF, Collada, FBX, X) or, when empty (`model: procedural`), the built-in humanoid.
  std::filesystem::path model_file;
  bool procedural() const { return model_file.empty(); }
  // Procedural humanoid.
  double height = 1.75;
  double build = 1.0;
  uint64_t seed = 1;
  // Model files: the clip to play ("" = the first), its speed, and how the file's frame maps onto the
  // person frame (z up, facing +x): scale and rotation_deg (roll, pitch, yaw; R = Rz Ry Rx).
  std::string clip;
  double time_scale = 1.0;
  double scale = 1.0;
  Eigen::Vector3d rotation_deg{0, 0, 0};
  // What the person does: walk along `path`, or stand / sit at `position` facing `yaw_deg`.
  PersonAction action = PersonAction::kWalk;
  FloorPathDesc path;
  double stride = 1.4;                  // walk: metres per full gait cycle
  Eigen::Vector2d position{0, 0};       // stand, sit: floor position (sit: of the pelvis' projection)
  double yaw_deg = 0.0;                 // stand, sit: heading (0 = facing +x)
  double turn_deg_per_s = 0.0;          // stand: turning in place
  double gesture = 1.0;                 // sit: amplitude of hand and head motion (0 = still)
  // Changes of action during the sequence (procedural humanoid; sim/people/person_schedule.h).
  double begin = 0.0;                   // walk: seconds standing at the path's start before walking
  bool once = false;                    // walk: walk the path once (one lap, or to its far end), then stand
  std::optional<double> stand_up;       // sit: time to stand up and walk `path`, which starts at the seat
  // walk: an object pushed ahead (a trolley, a chair); its `position` is its place in the pusher's frame
  // (x forward, z up). It moves exactly while the person walks or turns: "movable" in instances.json.
  std::optional<ObjectDesc> push;
  SourceLocation location;
};

// A rigid object of a class the detector does not know, moved along a floor path (a pushed box).
struct MoverDesc {
  ObjectDesc object;                    // shape, size, texture, class; position.z = height above floor
  FloorPathDesc path;
  bool face_path = true;                // turn with the path's heading
};

struct GroundTruthDesc {
  double moving_threshold = 0.002;      // metres of world motion since the previous frame: "moving"
};

struct DetectorDesc {
  std::string profile = "yolo-tiny";    // one of kDetectorProfiles
  uint64_t seed = 1;                    // defaults to the scene seed
  bool latency = false;                 // report each frame's detections one frame late
};

struct RenderDesc {
  std::string backend = "embree";
  int supersample = 1;      // s x s colour samples per pixel
  bool shadows = false;     // hard shadows for lights that cast them
};

// Sensor realism (sim/dataset/sensor.h; REFERENCE.md section 5): noise, dropouts, motion blur, rolling
// shutter and lens distortion on top of the clean render. A named profile sets every field; the
// scene's `sensor:` keys then override single fields. The clean images stay beside the sensor ones.
struct SensorDesc {
  std::string profile = "clean";        // see kSensorProfiles
  uint64_t seed = 1;                    // defaults to the scene seed
  // Depth noise: none, kinect_v1 (ICL-NUIM / Handa et al. 2014), nguyen (Nguyen et al. 2012).
  DepthModel depth_model = DepthModel::kNone;
  double lateral_jitter_px = 0.5;       // kinect_v1: sigma of the lateral jitter (pixels)
  double disparity_sigma = 1.0 / 6.0;   // kinect_v1: sigma of the disparity noise (1/8-pixel units)
  // Dropouts (depth 0): outside the working range, at grazing incidence, on very dark surfaces, and
  // around depth discontinuities.
  bool dropouts = false;
  double min_range = 0.5, max_range = 4.5;              // metres of z-depth
  double grazing_start_deg = 60.0, grazing_deg = 82.0;  // drop probability 0 at start, rising to 1 at grazing
  double dark_threshold = 0.02;         // clean luminance in [0, 1] below which nothing is measured
  double edge_jump = 0.1;               // metres of depth jump to a 4-neighbour that makes a hole; 0 = off
  int edge_radius = 1;                  // pixels dropped on both sides of such a jump
  // Colour: ICL-NUIM CCD noise, variance sigma_signal^2 * I + sigma_constant^2 per channel (r, g, b,
  // values in [0, 1]); exposure / gain drift as a random walk of log(gain).
  bool color_noise = false;
  Eigen::Vector3d sigma_signal{0.0104, 0.0066, 0.0106};
  Eigen::Vector3d sigma_constant{0.0045, 0.0038, 0.005};
  double gain_drift = 0.0;              // sigma of log(gain) per sqrt(second); 0 = off
  // Motion blur: `blur_samples` renders spread evenly over `exposure` seconds, colours averaged.
  int blur_samples = 1;
  double exposure = 0.0;
  // Rolling shutter: row y is captured `readout` * ((y + 0.5) / height - 0.5) seconds after the frame
  // time, in bands of `band_rows` rows rendered at the band centre's time.
  double readout = 0.0;
  int band_rows = 16;
  // Lens distortion applied to the ideal render by an image remap; camera.yaml states it.
  bool distortion = false;
  Distortion coefficients;

  bool IsClean() const;  // nothing to do: the images are the renderer's
};

// The profile names a scene's `sensor.profile` or `doe render --sensor` accepts.
inline const std::vector<std::string> kSensorProfiles = {
    "clean",       "kinect_v1",    "nguyen",          "depth_noise", "dropouts",
    "color_noise", "motion_blur", "rolling_shutter", "distortion",  "full"};
// The settings of a profile (InputError naming the known ones for any other name); `seed` is kept.
SensorDesc SensorProfile(const std::string& name, uint64_t seed = 1);

struct OutputDesc {
  double start_time = 0.0;  // seconds: the first frame's timestamp
  int png_compression = 1;  // zlib level 0-9 for the PNGs
};

struct SceneDescription {
  std::filesystem::path file;    // the scene file (empty for text)
  std::string text;              // the file's text, copied into datasets
  std::string name;
  uint64_t seed = 1;
  PinholeCamera camera;          // default TUM fr3, 640x480
  double fps = 30.0;
  int frames = 300;              // from `frames`, or `duration` x fps
  OfficeDesc office;
  std::vector<ObjectDesc> objects;
  std::vector<PersonDesc> people;
  std::vector<MoverDesc> movers;
  GroundTruthDesc ground_truth;
  DetectorDesc detector;
  Eigen::Vector3f ambient{0.35f, 0.35f, 0.35f};
  std::vector<LightDesc> lights;
  MotionDesc motion;
  RenderDesc render;
  SensorDesc sensor;
  OutputDesc output;
};

// Upper bounds that refuse absurd values before anything is allocated.
inline constexpr int kMaxFrames = 1000000;

// Reads and parses a scene file; InputError "file:line:col: ..." for anything wrong. A seed
// override replaces the file's `seed` before the seeds derived from it (office, motion, textures).
SceneDescription ParseSceneFile(const std::filesystem::path& path, std::optional<uint64_t> seed = std::nullopt);
// Parses scene text; `file` names it in messages; relative paths resolve against `base_dir`.
SceneDescription ParseSceneText(const std::string& text, const std::string& file,
                                const std::filesystem::path& base_dir, std::optional<uint64_t> seed = std::nullopt);

// Warnings about a scene that is allowed but probably not meant: a person or mover whose path or place
// lies outside the office's floor (inside or beyond a wall). One message per entity, with its position.
std::vector<std::string> SceneWarnings(const SceneDescription& scene);

}  // namespace doe::sim
