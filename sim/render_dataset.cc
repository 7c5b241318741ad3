#include "sim/render_dataset.h"

#include <tbb/task_group.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <system_error>

#include <nlohmann/json.hpp>

#include <opencv2/imgcodecs.hpp>

#include "core/camera_yaml.h"
#include "core/error.h"
#include "core/image.h"
#include "core/text.h"
#include "core/tum_dataset.h"
#include "sim/embree_renderer.h"
#include "sim/world_builder.h"

namespace doe::sim {

void RenderDatasetOptions::Check() const {
  if (output.empty()) throw InputError("render: no output folder given");
}

namespace {

// Removes a folder tree on destruction unless released (the temporary dataset on any error).
class FolderGuard {
 public:
  explicit FolderGuard(std::filesystem::path path) : path_(std::move(path)) {}
  ~FolderGuard() {
    if (path_.empty()) return;
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  void Release() { path_.clear(); }

 private:
  std::filesystem::path path_;
};

std::string InstancesJson(const World& world) {
  nlohmann::json list = nlohmann::json::array();
  for (const Object& o : world.objects) {
    list.push_back({{"id", o.instance_id}, {"name", o.name}, {"class", o.class_name}, {"dynamic", o.dynamic}});
  }
  return nlohmann::json{{"background_id", 0}, {"instances", list}}.dump(2) + "\n";
}

std::string ManifestJson(const SceneDescription& scene, const RenderDatasetOptions& options, const World& world) {
  const nlohmann::json manifest = {
      {"program", "doe"},
      {"version", options.program_version},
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
      {"motion", scene.motion.type},
      {"objects", world.objects.size()},
      {"triangles", world.triangle_count()},
      {"depth_scale", kTumDepthScale},
  };
  return manifest.dump(2) + "\n";
}

}  // namespace

RenderDatasetReport RenderDataset(const SceneDescription& scene, const RenderDatasetOptions& options,
                                  const std::function<void(int)>& progress, const std::atomic<bool>* cancel) {
  options.Check();
  const auto start = std::chrono::steady_clock::now();
  std::error_code ec;
  const std::filesystem::path output = std::filesystem::absolute(options.output, ec);
  if (std::filesystem::exists(output, ec) && !options.force)
    throw InputError(output.string() + ": exists (use --force to replace it)");
  if (scene.render.backend != "embree")
    throw InputError("render: backend '" + scene.render.backend + "' is not available in this build (known: embree)");

  // Build everything that can fail on bad input before touching the disk.
  const World world = BuildWorld(scene);
  const std::unique_ptr<CameraMotion> motion = BuildCameraMotion(scene);
  RenderOptions render_options;
  render_options.supersample = scene.render.supersample;
  render_options.shadows = scene.render.shadows;
  const std::unique_ptr<Renderer> renderer = MakeEmbreeRenderer(world, render_options);

  const double setup_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::filesystem::create_directories(output.parent_path(), ec);
  const std::filesystem::path partial =
      output.parent_path() / ("." + output.filename().string() + ".partial-" + std::to_string(::getpid()));
  std::filesystem::remove_all(partial, ec);
  FolderGuard guard(partial);
  TumDatasetWriter writer(partial);
  std::filesystem::create_directories(partial / "mask", ec);
  if (ec) throw InputError((partial / "mask").string() + ": cannot create folder: " + ec.message());

  const std::vector<int> png_params = {cv::IMWRITE_PNG_COMPRESSION, scene.output.png_compression};
  Trajectory groundtruth;
  // A ring of frames in flight: frame k is rendered into slot k % kSlots while the PNGs of the
  // previous frames are encoded as separate tasks on the same TBB pool.
  constexpr int kSlots = 3;
  RenderedFrame frames[kSlots];
  tbb::task_group encoders[kSlots];
  auto wait_all = [&] {
    for (auto& e : encoders) e.wait();
  };
  double render_seconds = 0;
  try {
    for (int k = 0; k < scene.frames; ++k) {
      if (cancel && cancel->load()) throw InputError("interrupted: " + output.string() + " was not written");
      const int slot = k % kSlots;
      encoders[slot].wait();  // the slot's previous frame is on disk; its buffers may be reused
      const double t = k / scene.fps;
      const double stamp = scene.output.start_time + t;
      const Pose world_from_camera = motion->WorldFromCamera(t);
      RenderedFrame& frame = frames[slot];
      const auto render_start = std::chrono::steady_clock::now();
      renderer->Render(scene.camera, world_from_camera, &frame);
      render_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - render_start).count();
      groundtruth.Add(stamp, world_from_camera);
      writer.ListFrame(stamp);
      const std::string name = TumDatasetWriter::FileName(stamp);
      encoders[slot].run([&, name, slot] { WriteImage(partial / "rgb" / name, frames[slot].color, png_params); });
      encoders[slot].run([&, name, slot] {
        WriteDepthImage(partial / "depth" / name, frames[slot].depth, kTumDepthScale, png_params);
      });
      encoders[slot].run([&, name, slot] { WriteImage(partial / "mask" / name, frames[slot].instance, png_params); });
      if (progress) progress(k + 1);
    }
    wait_all();
  } catch (...) {
    wait_all();  // no task may outlive the buffers and folders it writes
    throw;
  }

  WriteTextFileAtomic(partial / "instances.json", InstancesJson(world));
  CameraSettings settings;
  settings.camera = scene.camera;
  settings.fps = scene.fps;
  WriteCameraYaml(partial / "camera.yaml", settings);
  WriteTextFileAtomic(partial / "scene.yaml", scene.text);
  writer.Finish(groundtruth, "doe render " + scene.name);
  WriteTextFileAtomic(partial / "manifest.json", ManifestJson(scene, options, world));

  if (std::filesystem::exists(output, ec)) std::filesystem::remove_all(output, ec);
  std::filesystem::rename(partial, output, ec);
  if (ec) throw InputError(output.string() + ": cannot move the finished dataset into place: " + ec.message());
  guard.Release();

  RenderDatasetReport report;
  report.frames = scene.frames;
  report.triangles = world.triangle_count();
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  report.setup_seconds = setup_seconds;
  report.render_seconds = render_seconds;
  return report;
}

}  // namespace doe::sim
