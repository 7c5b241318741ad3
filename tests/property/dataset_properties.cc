// Properties of rendered datasets (`doe render` as a library call) on generated worlds, sensor
// profiles included: the bytes do not depend on the thread count, boxes.json agrees with mask/ and
// with each mover's silhouette rendered alone, and the filter's two reference variants are exact (the
// oracle removes precisely the moving keypoints, `none` nothing), and doe+'s long baseline sees no
// motion in a world where nothing moves. A failing world is left as a scene
// file with the command that renders it, under build/property-failures/<test>/.
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <tbb/global_control.h>

#include "core/png_reader.h"
#include "core/tum_dataset.h"
#include "sim/dataset/detector.h"
#include "sim/dataset/render_dataset.h"
#include "sim/render/embree_renderer.h"
#include "tests/property/generated_world.h"

namespace doe::property {
namespace {

// A folder of its own under the temporary directory, removed when the property is done with it.
struct ScratchFolder {
  explicit ScratchFolder(const std::string& what)
      : path(std::filesystem::temp_directory_path() / ("doe-property-" + what + "-" + std::to_string(::getpid()))) {
    std::filesystem::remove_all(path);
  }
  ~ScratchFolder() {
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }
  std::filesystem::path path;
};

std::filesystem::path Render(const sim::SceneDescription& scene, const std::filesystem::path& output) {
  sim::RenderDatasetOptions o;
  o.output = output;
  o.force = true;
  o.program_version = "property";
  sim::RenderDataset(scene, o);
  return output;
}

std::map<std::string, std::string> FilesOf(const std::filesystem::path& root) {
  std::map<std::string, std::string> files;
  for (const auto& e : std::filesystem::recursive_directory_iterator(root)) {
    if (!e.is_regular_file()) continue;
    std::ifstream in(e.path(), std::ios::binary);
    std::ostringstream bytes;
    bytes << in.rdbuf();
    files[std::filesystem::relative(e.path(), root).string()] = bytes.str();
  }
  return files;
}

// A dataset does not depend on the thread count: rendered with 1 and with 2 threads, every file of
// it is byte for byte the same (sensor noise, blur and rolling shutter included).
DOE_PROPERTY(RenderProperty, DatasetsAreByteIdenticalForOneAndTwoThreads, 6, ()) {
  SceneOptions options;
  options.sensors = true;
  const GeneratedScene g = *Scene(options);
  const sim::SceneDescription scene = Parse(g);
  RC_TAG(g.sensor);
  const ScratchFolder root("threads");
  std::map<std::string, std::string> by_threads[2];
  for (int threads : {1, 2}) {
    const tbb::global_control parallelism(tbb::global_control::max_allowed_parallelism, static_cast<size_t>(threads));
    by_threads[threads - 1] = FilesOf(Render(scene, root.path / std::to_string(threads)));
  }
  RC_ASSERT(!by_threads[0].empty());
  for (const auto& [name, bytes] : by_threads[0]) {
    const auto other = by_threads[1].find(name);
    if (other == by_threads[1].end() || other->second != bytes)
      FailWith(g, name + " differs between 1 and 2 threads",
               "# and with --threads 1 and --threads 2 into two folders; compare them with cmp -r\n");
  }
  RC_ASSERT(by_threads[1].size() == by_threads[0].size());
}

bool Near(const cv::Rect2d& a, const cv::Rect2d& b) {
  return std::abs(a.x - b.x) < 1e-6 && std::abs(a.y - b.y) < 1e-6 && std::abs(a.width - b.width) < 1e-6 &&
         std::abs(a.height - b.height) < 1e-6;
}

std::string Text(const cv::Rect2d& r) {
  std::ostringstream s;
  s << "[" << r.x << ", " << r.y << ", " << r.width << " x " << r.height << "]";
  return s.str();
}

// The pixels of one instance in an instance image: how many, and their box in the pixel-centre
// convention of boxes.json (pixel (u, v) covers [u - 0.5, u + 0.5)).
struct Extent {
  int count = 0, x0 = INT32_MAX, y0 = INT32_MAX, x1 = -1, y1 = -1;
  void Add(int x, int y) {
    ++count, x0 = std::min(x0, x), y0 = std::min(y0, y), x1 = std::max(x1, x), y1 = std::max(y1, y);
  }
  cv::Rect2d Box() const { return count ? cv::Rect2d(x0 - 0.5, y0 - 0.5, x1 - x0 + 1, y1 - y0 + 1) : cv::Rect2d(); }
};

std::map<uint16_t, Extent> Extents(const cv::Mat_<uint16_t>& instance) {
  std::map<uint16_t, Extent> e;
  for (int y = 0; y < instance.rows; ++y)
    for (int x = 0; x < instance.cols; ++x)
      if (instance(y, x)) e[instance(y, x)].Add(x, y);
  return e;
}

// boxes.json is what mask/ and the movers' silhouettes say: every visible person or mover of a frame
// has one box, whose visible box is the tight box of its pixels in mask/ and whose pixel count is
// theirs; without a sensor that changes the pixel grid or the exposure (distortion, rolling shutter,
// blur), its full box and visible fraction are those of the object rendered with everything else
// taken out of the world.
DOE_PROPERTY(RenderProperty, BoxesAgreeWithTheMasksAndTheSilhouettes, 6, ()) {
  SceneOptions options;
  options.sensors = true;
  options.min_actors = 1;
  const GeneratedScene g = *Scene(options);
  StagedWorld w = Build(g);
  const ScratchFolder root("boxes");
  const auto dataset = Render(w.scene, root.path / "dataset");
  const sim::BoxesByTimestamp boxes = sim::ReadBoxesJson(dataset / "boxes.json");
  const sim::SensorDesc& sensor = w.scene.sensor;
  const bool pinhole_grid = !sensor.distortion && sensor.readout == 0 && sensor.blur_samples <= 1;
  RC_TAG(pinhole_grid ? "silhouettes checked" : "masks only (" + g.sensor + ")");
  std::map<uint16_t, size_t> actor_of;  // instance id -> index into w.actors
  for (size_t a = 0; a < w.actors.size(); ++a) actor_of[w.world.objects[w.actors[a]->object()].instance_id] = a;

  // The world with every object but the actors moved 10 km below the floor: nothing can occlude them.
  sim::World apart = w.world;
  Pose far = Pose::Identity();
  far.translation().z() = -1e4;
  std::set<size_t> actor_objects;
  for (const auto& actor : w.actors) actor_objects.insert(actor->object());
  for (size_t i = 0; i < apart.objects.size(); ++i)
    if (!actor_objects.count(i)) apart.objects[i].world_from_object = far * apart.objects[i].world_from_object;
  const auto alone = pinhole_grid ? sim::MakeEmbreeRenderer(apart) : nullptr;

  for (int k = 0; k < w.scene.frames; ++k) {
    const double t = k / w.scene.fps;
    const std::string stamp = FormatStamp(w.scene.output.start_time + t);
    const auto frame_boxes = boxes.find(stamp);
    RC_ASSERT(frame_boxes != boxes.end());
    const cv::Mat_<uint16_t> mask = ReadImageFile(dataset / "mask" / (stamp + ".png"), cv::IMREAD_UNCHANGED);
    const std::map<uint16_t, Extent> extents = Extents(mask);
    std::set<uint16_t> boxed;
    for (const sim::GroundTruthBox& box : frame_boxes->second) {
      const std::string where = "frame " + std::to_string(k) + ", instance " + std::to_string(box.instance_id);
      if (!actor_of.count(box.instance_id)) FailWith(g, where + ": a box for an object that does not move");
      boxed.insert(box.instance_id);
      const auto e = extents.find(box.instance_id);
      const Extent visible = e == extents.end() ? Extent{} : e->second;
      if (box.visible_pixels != visible.count || !Near(box.visible_box, visible.Box()))
        FailWith(g, where + ": boxes.json has " + std::to_string(box.visible_pixels) + " visible pixels in " +
                        Text(box.visible_box) + ", mask/ " + std::to_string(visible.count) + " in " + Text(visible.Box()));
      if (!alone) continue;
      const size_t a = actor_of.at(box.instance_id);
      for (auto& actor : w.actors) actor->Stage(t, alone.get());
      for (size_t other = 0; other < w.actors.size(); ++other)
        if (other != a) alone->SetObjectPose(w.actors[other]->object(), far);
      alone->AdvanceFrame();
      sim::RenderedFrame only;
      alone->Render(w.scene.camera, w.motion->WorldFromCamera(t), &only);
      const auto whole = Extents(only.instance);
      const auto o = whole.find(box.instance_id);
      const Extent silhouette = o == whole.end() ? Extent{} : o->second;
      const double fraction = silhouette.count ? std::min(1.0, static_cast<double>(visible.count) / silhouette.count) : 0.0;
      if (!Near(box.full_box, silhouette.Box()) || std::abs(box.visible_fraction - fraction) > 1e-9) {
        std::ostringstream m;
        m << where << ": boxes.json has the full box " << Text(box.full_box) << " and visible fraction "
          << box.visible_fraction << "; rendered alone, the object covers " << silhouette.count << " pixels in "
          << Text(silhouette.Box()) << " (fraction " << fraction << ")";
        FailWith(g, m.str());
      }
    }
    for (const auto& [id, extent] : extents)
      if (actor_of.count(id) && !boxed.count(id))
        FailWith(g, "frame " + std::to_string(k) + ": instance " + std::to_string(id) + " has " +
                        std::to_string(extent.count) + " pixels in mask/ and no box");
  }
}

nlohmann::json RunFilter(const std::filesystem::path& dataset, const std::string& variant,
                         const std::filesystem::path& output) {
  const std::string command = std::string(DOE_BINARY) + " filter " + dataset.string() + " -o " + output.string() +
                              " --variant " + variant + " --force -q > " + (output.string() + ".log") + " 2>&1";
  const int status = std::system(command.c_str());
  RC_ASSERT(status == 0);
  std::ifstream in(output / "metrics.json");
  return nlohmann::json::parse(in);
}

// The filter's reference variants are exact on any dataset: the oracle removes every keypoint on a
// moving pixel and nothing else (no false positive, no false negative), `none` removes nothing and
// keeps every static keypoint, and both see the same keypoints and the same truth. The camera looks
// at the world's first person or mover.
DOE_PROPERTY(FilterProperty, OracleIsExactAndNoneRemovesNothing, 6, ()) {
  SceneOptions options;
  options.sensors = true;
  options.min_actors = 1;
  GeneratedScene g = *Scene(options);
  g.image_width = std::max(g.image_width, 320), g.image_height = std::max(g.image_height, 240);
  if (!AimAtFirstActor(&g, 0.0)) RC_DISCARD("the camera stands at the person or mover");
  const sim::SceneDescription scene = Parse(g);
  const ScratchFolder root("filter");
  const auto dataset = Render(scene, root.path / "dataset");
  const nlohmann::json oracle = RunFilter(dataset, "oracle", root.path / "oracle");
  const nlohmann::json none = RunFilter(dataset, "none", root.path / "none");
  const nlohmann::json& o = oracle.at("filter");
  const nlohmann::json& n = none.at("filter");
  const long moving = o.at("tp").get<long>() + o.at("fn").get<long>();
  RC_TAG(moving > 0 ? "moving keypoints" : "no moving keypoint");
  const auto fail = [&](const std::string& what) {
    FailWith(g, what + " (oracle: " + o.dump() + "; none: " + n.dump() + ")",
             "# then: " + std::string(DOE_BINARY) + " filter <dataset> -o <out> --variant oracle (and none)\n");
  };
  if (oracle.at("keypoints") != none.at("keypoints")) fail("the variants saw different keypoints");
  if (o.at("fp").get<long>() != 0 || o.at("fn").get<long>() != 0) fail("the oracle is not exact");
  if (n.at("tp").get<long>() != 0 || n.at("fp").get<long>() != 0) fail("none removed keypoints");
  if (n.at("fn").get<long>() != moving || n.at("tn") != o.at("tn")) fail("the variants saw different truth");
  if (n.at("static_keypoints_kept") != n.at("static_keypoints")) fail("none did not keep every static keypoint");
}

// doe+'s long baseline sees no motion in a world where nothing moves: over 12 frames of a generated
// static world (no people, no movers; a moving camera half the time, sensor noise half the time), it
// removes at most 1 % of the keypoints. Its depth comparison 5 frames back composes five of doe+'s
// pose estimates; an error in them, or a static depth edge taken for motion, shows here.
DOE_PROPERTY(FilterProperty, TheLongBaselineSeesNoMotionInAStaticWorld, 6, ()) {
  SceneOptions options;
  options.sensors = true;
  options.max_people = 0, options.max_movers = 0;
  GeneratedScene g = *Scene(options);
  g.image_width = std::max(g.image_width, 320), g.image_height = std::max(g.image_height, 240);
  g.frames = 12;
  const sim::SceneDescription scene = Parse(g);
  const ScratchFolder root("baseline");
  const auto dataset = Render(scene, root.path / "dataset");
  const nlohmann::json metrics = RunFilter(dataset, "doe+", root.path / "doeplus");
  std::ifstream in(root.path / "doeplus" / "features.csv");
  std::string line;
  std::getline(in, line);  // timestamp,x,y,octave,label,reason,...
  long keypoints = 0, by_baseline = 0;
  while (std::getline(in, line)) {
    ++keypoints;
    std::stringstream row(line);
    std::string field;
    for (int c = 0; c < 6 && std::getline(row, field, ','); ++c) {}
    by_baseline += field == "long_baseline";
  }
  RC_TAG(g.amplitude.norm() > 0 ? "moving camera" : "still camera");
  RC_TAG(keypoints > 0 ? "keypoints" : "no keypoint");
  if (keypoints != metrics.at("keypoints").get<long>())
    FailWith(g, "features.csv has " + std::to_string(keypoints) + " rows, metrics.json " + metrics.at("keypoints").dump() + " keypoints", "");
  if (by_baseline > keypoints / 100)
    FailWith(g, "the long baseline removed " + std::to_string(by_baseline) + " of " + std::to_string(keypoints) + " keypoints of a static world",
             "# then: " + std::string(DOE_BINARY) + " filter <dataset> -o <out> --variant doe+ (features.csv, reason long_baseline)\n");
}

}  // namespace
}  // namespace doe::property
