#include "sim/dataset/render_dataset.h"

#include <tbb/task_arena.h>
#include <tbb/task_group.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <optional>
#include <system_error>

#include <nlohmann/json.hpp>

#include <opencv2/imgcodecs.hpp>

#include "core/camera_yaml.h"
#include "core/dynamic_share.h"
#include "core/error.h"
#include "core/image.h"
#include "core/output_folder.h"
#include "core/png_writer.h"
#include "core/text.h"
#include "core/tum_dataset.h"
#include "sim/dataset/detector.h"
#include "sim/dataset/sensor.h"
#include "sim/dataset/world_builder.h"
#include "sim/people/actors.h"
#include "sim/render/make_renderer.h"

namespace doe::sim {

void RenderDatasetOptions::Check() const {
  if (output.empty()) throw InputError("render: no output folder given");
}

namespace {

std::string InstancesJson(const World& world) {
  nlohmann::json list = nlohmann::json::array();
  for (const Object& o : world.objects) {
    list.push_back({{"id", o.instance_id}, {"name", o.name}, {"class", o.class_name}, {"dynamic", o.dynamic}, {"movable", o.movable}});
  }
  return nlohmann::json{{"background_id", 0}, {"instances", list}}.dump(2) + "\n";
}

// The sensor settings as manifest.json records them.
nlohmann::json SensorJson(const SensorDesc& s) {
  nlohmann::json j = {{"profile", s.profile}, {"seed", s.seed}, {"clean", s.IsClean()}};
  j["depth"] = {{"model", DepthModelName(s.depth_model)}, {"lateral_jitter_px", s.lateral_jitter_px},
                {"disparity_sigma", s.disparity_sigma}};
  j["dropouts"] = nlohmann::json(nullptr);
  if (s.dropouts)
    j["dropouts"] = {{"range", {s.min_range, s.max_range}}, {"grazing_start_deg", s.grazing_start_deg},
                     {"grazing_deg", s.grazing_deg}, {"dark", s.dark_threshold}, {"edge_jump", s.edge_jump},
                     {"edge_radius", s.edge_radius}};
  j["color"] = {{"noise", s.color_noise},
                {"sigma_signal", {s.sigma_signal.x(), s.sigma_signal.y(), s.sigma_signal.z()}},
                {"sigma_constant", {s.sigma_constant.x(), s.sigma_constant.y(), s.sigma_constant.z()}},
                {"gain_drift", s.gain_drift}};
  j["motion_blur"] = {{"samples", s.blur_samples}, {"exposure", s.exposure}};
  j["rolling_shutter"] = {{"readout", s.readout}, {"band_rows", s.band_rows}};
  j["distortion"] = nlohmann::json(nullptr);
  if (s.distortion) {
    const Distortion& d = s.coefficients;
    j["distortion"] = {d.k1, d.k2, d.p1, d.p2, d.k3};
  }
  return j;
}

std::string ManifestJson(const SceneDescription& scene, const std::string& program_version, const World& world,
                         const DynamicShare& dynamic_share) {
  const nlohmann::json manifest = {
      {"program", "doe"},
      {"version", program_version},
      {"command", "render"},
      {"complete", true},
      {"scene", scene.name},
      {"scene_file", scene.file.filename().string()},
      {"seed", scene.seed},
      {"frames", scene.frames},
      {"fps", scene.fps},
      {"start_time", scene.output.start_time},
      {"width", scene.camera.width},
      {"height", scene.camera.height},
      {"backend", scene.render.backend},
      {"supersample", scene.render.supersample},
      {"shadows", scene.render.shadows},
      {"motion", MotionTypeName(scene.motion.type)},
      {"objects", world.objects.size()},
      {"triangles", world.triangle_count()},
      {"depth_scale", kTumDepthScale},
      {"sensor", SensorJson(scene.sensor)},
      {"dynamic_share", DynamicShareJson(dynamic_share)},
  };
  return manifest.dump(2) + "\n";
}

// 255 where the surface seen moved more than `threshold` metres since the previous frame.
// `mask`'s buffer is reused when it has the size and type already.
void MovingMask(const cv::Mat3f& displacement, float threshold, cv::Mat* mask) {
  mask->create(displacement.size(), CV_8UC1);
  const float squared = threshold * threshold;
  for (int y = 0; y < displacement.rows; ++y) {
    const cv::Vec3f* d = displacement.ptr<cv::Vec3f>(y);
    uint8_t* out = mask->ptr<uint8_t>(y);
    for (int x = 0; x < displacement.cols; ++x) out[x] = d[x].dot(d[x]) > squared ? 255 : 0;
  }
}

// Ground-truth boxes of the dynamic objects: the tight box and count of their visible pixels from the
// instance mask, the full box and the visible fraction from their unoccluded silhouette. `rendered`:
// the mask is the renderer's own image for this camera and pose (the silhouettes then skip its pixels).
std::vector<GroundTruthBox> DynamicBoxes(const World& world, const std::vector<std::unique_ptr<Actor>>& actors,
                                         Renderer& renderer, const PinholeCamera& camera, const Pose& world_from_camera,
                                         const cv::Mat_<uint16_t>& instance, bool rendered) {
  std::vector<GroundTruthBox> boxes;
  if (actors.empty()) return boxes;
  struct Extent {
    int count = 0, x0 = INT32_MAX, y0 = INT32_MAX, x1 = -1, y1 = -1;
  };
  std::vector<int> slot_of(65536, -1);
  std::vector<Extent> extents(actors.size());
  for (size_t a = 0; a < actors.size(); ++a) slot_of[world.objects[actors[a]->object()].instance_id] = static_cast<int>(a);
  for (int y = 0; y < instance.rows; ++y) {
    const uint16_t* row = instance[y];
    for (int x = 0; x < instance.cols; ++x) {
      const int slot = slot_of[row[x]];
      if (slot < 0) continue;
      Extent& e = extents[static_cast<size_t>(slot)];
      ++e.count, e.x0 = std::min(e.x0, x), e.y0 = std::min(e.y0, y), e.x1 = std::max(e.x1, x), e.y1 = std::max(e.y1, y);
    }
  }
  // Pixel (u, v) covers [u - 0.5, u + 0.5): a box of whole pixels starts half a pixel before its first.
  auto pixel_box = [](int x0, int y0, int x1, int y1) {
    return cv::Rect2d(x0 - 0.5, y0 - 0.5, x1 - x0 + 1, y1 - y0 + 1);
  };
  for (size_t a = 0; a < actors.size(); ++a) {
    const Object& object = world.objects[actors[a]->object()];
    const Silhouette silhouette =
        renderer.ObjectSilhouette(actors[a]->object(), camera, world_from_camera, rendered ? &instance : nullptr);
    const Extent& e = extents[a];
    if (silhouette.pixels == 0 && e.count == 0) continue;
    GroundTruthBox box;
    box.instance_id = object.instance_id;
    box.class_name = object.class_name;
    const cv::Rect& f = silhouette.full_box;
    if (silhouette.pixels > 0) box.full_box = pixel_box(f.x, f.y, f.x + f.width - 1, f.y + f.height - 1);
    if (e.count > 0) box.visible_box = pixel_box(e.x0, e.y0, e.x1, e.y1);
    box.visible_pixels = e.count;
    box.visible_fraction =
        silhouette.pixels > 0 ? std::min(1.0, static_cast<double>(e.count) / silhouette.pixels) : 0.0;
    boxes.push_back(box);
  }
  return boxes;
}

// What a render needs, built from the scene before anything is written (everything that can fail
// on bad input): the world with the actors that move it, the camera motion, the sensor and the renderer.
struct RenderSetup {
  explicit RenderSetup(const SceneDescription& scene)
      : world(BuildWorld(scene, &actors)),
        motion(BuildCameraMotion(scene)),
        capture(scene.sensor, scene.camera, scene.fps) {  // the output camera: capture.camera()
    RenderOptions render_options;
    render_options.supersample = scene.render.supersample;
    render_options.shadows = scene.render.shadows;
    render_options.normals = capture.NeedsNormals();  // the incidence angle of the depth models
    renderer = MakeRenderer(scene.render.backend, world, render_options);
  }

  // Everything that moves is staged for a time, then made current; frame 0's "previous" state is the
  // state one frame period earlier, so its moving mask is as meaningful as every other frame's. The
  // sensor asks for (previous, current) pairs: a previous state already current is not staged again.
  void Stage(double previous, double current) {
    if (actors.empty()) return;
    if (!std::isnan(previous) && !(state_time && *state_time == previous)) StageOne(previous);
    StageOne(current);
    state_time = current;
  }

  std::vector<std::unique_ptr<Actor>> actors;
  const World world;
  const std::unique_ptr<CameraMotion> motion;
  SensorCapture capture;
  std::unique_ptr<Renderer> renderer;

 private:
  void StageOne(double t) {
    for (const auto& actor : actors) actor->Stage(t, renderer.get());
    renderer->AdvanceFrame();
  }

  std::optional<double> state_time;  // the time of the renderer's current state, once staged
};

// What the frames add up to besides their images: the clean depth's list, the boxes and detections
// per frame, and the moving pixels of each frame's moving mask (counted by the task that encodes the
// mask, or when the frame is handed to the caller; complete once the ring has finished).
struct FrameRecords {
  std::vector<ShareCount> moving_pixels;
  std::vector<TumListEntry> depth_gt_list;
  nlohmann::json boxes_frames = nlohmann::json::array(), detection_frames = nlohmann::json::array();
};

// How each image kind is encoded: the measured encodings (core/png_writer.h), with the scene's
// `output.png_compression` applied.
struct PngEncodings {
  explicit PngEncodings(int zlib_level)
      : color(WithCompression(ColorPngEncoding(), zlib_level)),
        depth(WithCompression(DepthPngEncoding(), zlib_level)),
        label(WithCompression(LabelPngEncoding(), zlib_level)),
        mask(WithCompression(MaskPngEncoding(), zlib_level)) {}
  PngEncoding color, depth, label, mask;
};

// A frame's capture and, once derived, the 16-bit depth values and the moving mask its PNGs hold.
struct FrameSlot {
  SensorFrame frame;
  // PNG values and the moving mask; their buffers are reused from frame to frame.
  cv::Mat depth_values, depth_gt_values, moving;
  bool derived = false;
};

// A ring of frames in flight: frame k is rendered into slot k % kSlots while the PNGs of the previous
// frames are encoded as separate tasks on the same TBB pool.
class FrameRing {
 public:
  // write_depth_gt: false when the depth images are the clean depth (depth_gt.txt then lists depth/).
  FrameRing(const std::filesystem::path& folder, float moving_threshold, int png_compression, bool write_depth_gt)
      : folder_(folder), threshold_(moving_threshold), png_(png_compression), write_depth_gt_(write_depth_gt) {}
  // No task may outlive the buffers and folders it writes. Their errors are raised by Slot and
  // WaitAll; one still pending here (the ring is dropped because of another error) is not.
  ~FrameRing() {
    for (auto& e : encoders_) {
      try {
        e.wait();
      } catch (...) {
      }
    }
  }

  // Frame k's slot, once the frame that used it before is on disk (its buffers may be reused).
  FrameSlot& Slot(int k) {
    encoders_[k % kSlots].wait();
    FrameSlot& slot = slots_[k % kSlots];
    slot.derived = false;
    return slot;
  }

  // Computes the slot's depth values and moving mask now (for a caller that takes the frame), and
  // counts the mask's pixels into `moving`; Encode then writes them as they are.
  void Derive(FrameSlot& slot, ShareCount* moving) const {
    DepthToPngValues(slot.frame.depth, kTumDepthScale, &slot.depth_values);
    MovingMask(slot.frame.truth.displacement, threshold_, &slot.moving);
    *moving = {cv::countNonZero(slot.moving), static_cast<long>(slot.moving.total())};
    slot.derived = true;
  }

  // Encodes frame k's images as `name` in rgb/, depth/, depth_gt/ (unless the depth is clean), mask/
  // and moving/; counts the moving mask's pixels into `moving` (valid after WaitAll) unless derived.
  void Encode(int k, const std::string& name, ShareCount* moving) {
    const int index = k % kSlots;
    tbb::task_group& encoder = encoders_[index];
    FrameSlot* slot = &slots_[index];
    encoder.run([this, name, slot, moving] {
      if (!slot->derived) {
        MovingMask(slot->frame.truth.displacement, threshold_, &slot->moving);
        *moving = {cv::countNonZero(slot->moving), static_cast<long>(slot->moving.total())};
      }
      WritePng(folder_ / "moving" / name, slot->moving, png_.mask);
    });
    encoder.run([this, name, slot] { WritePng(folder_ / "rgb" / name, slot->frame.color, png_.color); });
    encoder.run([this, name, slot] {
      if (!slot->derived) DepthToPngValues(slot->frame.depth, kTumDepthScale, &slot->depth_values);
      WritePng(folder_ / "depth" / name, slot->depth_values, png_.depth);
    });
    if (write_depth_gt_)
      encoder.run([this, name, slot] {
        DepthToPngValues(slot->frame.truth.depth, kTumDepthScale, &slot->depth_gt_values);
        WritePng(folder_ / "depth_gt" / name, slot->depth_gt_values, png_.depth);
      });
    encoder.run([this, name, slot] { WritePng(folder_ / "mask" / name, slot->frame.truth.instance, png_.label); });
  }

  void WaitAll() {
    for (auto& e : encoders_) e.wait();
  }

 private:
  static constexpr int kSlots = 3;
  std::filesystem::path folder_;
  float threshold_;
  PngEncodings png_;
  bool write_depth_gt_;
  FrameSlot slots_[kSlots];
  tbb::task_group encoders_[kSlots];
};

// The files known before the first frame: instances, camera.yaml, scene.yaml, the lists and the
// ground truth (the camera motion's mid-exposure pose at each frame's time).
void WriteFilesBeforeFrames(const SceneDescription& scene, const RenderSetup& setup, TumDatasetWriter& writer,
                            const std::filesystem::path& folder) {
  WriteTextFileAtomic(folder / "instances.json", InstancesJson(setup.world));
  CameraSettings settings;
  settings.camera = setup.capture.camera();  // with the sensor's lens distortion, if any
  settings.fps = scene.fps;
  WriteCameraYaml(folder / "camera.yaml", settings);
  WriteTextFileAtomic(folder / "scene.yaml", scene.text);
  Trajectory groundtruth;
  for (int k = 0; k < scene.frames; ++k) {
    const double t = k / scene.fps;
    const double stamp = scene.output.start_time + t;
    groundtruth.Add(stamp, setup.motion->WorldFromCamera(t));
    writer.ListFrame(stamp);
  }
  writer.Finish(groundtruth, "doe render " + scene.name);
}

// The files complete only after the last frame: boxes, detections, the clean depth's list and
// manifest.json (with the moving pixels' share over the frames).
void WriteFilesAfterFrames(const SceneDescription& scene, const std::string& program_version, const RenderSetup& setup,
                           const FrameRecords& records, const std::filesystem::path& folder) {
  WriteTextFileAtomic(folder / "boxes.json", nlohmann::json{{"frames", records.boxes_frames}}.dump(1) + "\n");
  WriteTextFileAtomic(folder / "detections.json",
                      nlohmann::json{{"profile", scene.detector.profile}, {"seed", scene.detector.seed},
                                     {"frames", records.detection_frames}}
                              .dump(1) +
                          "\n");
  WriteTextFileAtomic(folder / "depth_gt.txt",
                      FormatTumList(records.depth_gt_list, "doe render " + scene.name + ": clean depth (ground truth)"));
  DynamicShareAccumulator share;
  for (const ShareCount& moving : records.moving_pixels) share.Add({moving, std::nullopt});
  WriteTextFileAtomic(folder / "manifest.json", ManifestJson(scene, program_version, setup.world, share.Summary()));
}

std::filesystem::path PrepareFolder(const std::filesystem::path& folder) {
  std::error_code ec;
  std::filesystem::create_directories(folder, ec);
  if (ec) throw InputError(folder.string() + ": cannot create folder: " + ec.message());
  return folder;
}

}  // namespace

struct DatasetRender::State {
  State(const SceneDescription& s, const std::filesystem::path& f, const std::string& version, bool write_images)
      : scene(s),
        folder(PrepareFolder(f)),
        program_version(version),
        images(write_images),
        start(std::chrono::steady_clock::now()),
        setup((CheckRendererBackend(s.render.backend), s)),
        writer(folder),
        ring(folder, static_cast<float>(s.ground_truth.moving_threshold), s.output.png_compression,
             !setup.capture.CleanDepth()),
        detector(Profile(s), s.detector.seed, cv::Size(s.camera.width, s.camera.height)) {
    setup_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    for (const char* sub : {"mask", "moving"}) PrepareFolder(folder / sub);
    if (!setup.capture.CleanDepth()) PrepareFolder(folder / "depth_gt");
    WriteFilesBeforeFrames(scene, setup, writer, folder);
    records.moving_pixels.resize(static_cast<size_t>(scene.frames));  // not resized again: encoders write into it
  }

  static DetectorProfile Profile(const SceneDescription& s) {
    DetectorProfile profile = DetectorProfile::FromName(s.detector.profile);
    profile.one_frame_latency = s.detector.latency;
    return profile;
  }

  const SceneDescription scene;
  const std::filesystem::path folder;
  const std::string program_version;
  const bool images;
  const std::chrono::steady_clock::time_point start;
  double setup_seconds = 0, render_seconds = 0;
  RenderSetup setup;
  TumDatasetWriter writer;
  FrameRecords records;
  FrameRing ring;  // after everything its tasks use (records): destroyed, i.e. waited for, before them
  SimulatedDetector detector;
  DatasetFrame current;
  int next = 0;
};

DatasetRender::DatasetRender(const SceneDescription& scene, const std::filesystem::path& folder,
                             const std::string& program_version, bool images)
    : state_(std::make_unique<State>(scene, folder, program_version, images)) {}

DatasetRender::~DatasetRender() = default;

int DatasetRender::frames() const { return state_->scene.frames; }
int DatasetRender::rendered() const { return state_->next; }
double DatasetRender::setup_seconds() const { return state_->setup_seconds; }

const DatasetFrame& DatasetRender::Next() {
  Advance(true);
  return state_->current;
}

void DatasetRender::RenderNext() { Advance(false); }

void DatasetRender::Advance(bool hand_over) {
  State& s = *state_;
  const SceneDescription& scene = s.scene;
  if (s.next >= scene.frames)
    throw InputError("render of " + scene.name + ": all " + std::to_string(scene.frames) + " frames are rendered");
  const int k = s.next;
  // Without images, one slot serves every frame: nothing is encoded from it.
  FrameSlot& slot = s.ring.Slot(s.images ? k : 0);
  SensorFrame& frame = slot.frame;
  const double t = k / scene.fps, t_previous = (k - 1) / scene.fps;
  const double stamp = scene.output.start_time + t;
  const Pose world_from_camera = s.setup.motion->WorldFromCamera(t);  // mid-exposure pose: the ground truth
  const SensorCapture::StageFn stage = [&](double previous, double current) { s.setup.Stage(previous, current); };
  const SensorCapture::PoseFn pose_at = [&](double time) { return s.setup.motion->WorldFromCamera(time); };
  const auto render_start = std::chrono::steady_clock::now();
  // Isolated: while the renderer's parallel loops wait for their last chunks, this thread takes no
  // PNG encoding from the queue (a 2.5 ms colour image taken then held the frame up while the other
  // thread had nothing left to do; render ratio 0.83 -> 0.84-0.86 on walking_xyz).
  tbb::this_task_arena::isolate([&] {
    s.setup.capture.Capture(*s.setup.renderer, static_cast<uint64_t>(k), t, t_previous, pose_at, stage, &frame);
  });
  s.render_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - render_start).count();
  const std::string name = TumDatasetWriter::FileName(stamp);
  s.records.depth_gt_list.push_back({stamp, (s.setup.capture.CleanDepth() ? "depth/" : "depth_gt/") + name});
  const std::vector<GroundTruthBox> truth = DynamicBoxes(s.setup.world, s.setup.actors, *s.setup.renderer,
                                                         s.setup.capture.camera(), world_from_camera,
                                                         frame.truth.instance, s.setup.capture.DirectRender());
  s.records.boxes_frames.push_back(BoxesToJson(FormatStamp(stamp), truth));
  s.records.detection_frames.push_back(DetectionsToJson(FormatStamp(stamp), s.detector.Detect(k, truth)));
  ShareCount* moving = &s.records.moving_pixels[static_cast<size_t>(k)];
  if (hand_over) s.ring.Derive(slot, moving);
  if (s.images) s.ring.Encode(k, name, moving);
  ++s.next;
  if (!hand_over) return;

  DatasetFrame& out = s.current;
  out.index = k;
  out.stamp = stamp;
  out.color = frame.color;
  out.depth = slot.depth_values;
  out.instance = frame.truth.instance;
  out.moving = slot.moving;
  // The detections as detections.json gives them back (its number format is the one that counts).
  const std::string text = nlohmann::json{{"frames", nlohmann::json::array({s.records.detection_frames.back()})}}.dump();
  const DetectionsByTimestamp parsed = ParseDetectionsJson(text, (s.folder / "detections.json").string());
  out.detections = parsed.empty() ? std::vector<Detection>{} : parsed.begin()->second;
}

RenderDatasetReport DatasetRender::Finish() {
  State& s = *state_;
  if (s.next != s.scene.frames)
    throw InputError("render of " + s.scene.name + ": " + std::to_string(s.next) + " of " +
                     std::to_string(s.scene.frames) + " frames rendered");
  s.ring.WaitAll();
  WriteFilesAfterFrames(s.scene, s.program_version, s.setup, s.records, s.folder);
  RenderDatasetReport report;
  report.frames = s.scene.frames;
  report.triangles = s.setup.world.triangle_count();
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - s.start).count();
  report.setup_seconds = s.setup_seconds;
  report.render_seconds = s.render_seconds;
  return report;
}

RenderDatasetReport RenderDataset(const SceneDescription& scene, const RenderDatasetOptions& options,
                                  const std::function<void(int)>& progress, const std::atomic<bool>* cancel) {
  options.Check();
  const auto start = std::chrono::steady_clock::now();
  std::error_code ec;
  const std::filesystem::path output = std::filesystem::absolute(options.output, ec);
  std::filesystem::create_directories(output.parent_path(), ec);
  OutputFolder folder(output, options.force);  // refuses an existing output before the slow set-up
  RenderDatasetReport report;
  {
    DatasetRender render(scene, folder.path(), options.program_version);
    for (int k = 0; k < scene.frames; ++k) {
      if (cancel && cancel->load()) throw InputError("interrupted: " + output.string() + " was not written");
      render.RenderNext();
      if (progress) progress(k + 1);
    }
    report = render.Finish();
  }
  folder.Commit();
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return report;
}

}  // namespace doe::sim
