#include "sim/render/embree_renderer.h"

#include <embree3/rtcore.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "core/error.h"
#include "sim/render/channel_byte.h"
#include "sim/render/dynamic_geometry.h"

namespace doe::sim {

void RenderOptions::Check() const {
  if (supersample < 1 || supersample > 8)
    throw InputError("render: supersample must be in [1, 8], got " + std::to_string(supersample));
  if (threads < 0 || threads > 1024) throw InputError("render: threads must be in [0, 1024], got " + std::to_string(threads));
}

namespace {

constexpr int kTile = 16;


void OnEmbreeError(void*, RTCError code, const char* message) {
  DOE_CHECK(code == RTC_ERROR_NONE, std::string("Embree error: ") + (message ? message : "unknown"));
}

// One Embree geometry: a surface of an object, with what shading needs per triangle. Its vertices, pose
// and staging are the DynamicGeometry entry of the same index.
struct Geometry {
  uint16_t instance_id = 0;
  std::shared_ptr<const Texture> texture;
  std::vector<Eigen::Vector3f> previous_world_positions;  // dynamic geometry only: the state before
  std::vector<float> uv_per_metre;             // per triangle: sqrt(uv area / world area)
  RTCGeometry handle = nullptr;
};

class EmbreeRenderer final : public StagingRenderer {
 public:
  EmbreeRenderer(const World& world, const RenderOptions& options) : StagingRenderer(world), options_(options) {
    options_.Check();
    if (world_.objects.empty()) throw InputError("render: the world has no objects");
    const std::string config = options_.threads > 0 ? "threads=" + std::to_string(options_.threads) : "";
    device_ = rtcNewDevice(config.c_str());
    DOE_CHECK(device_ != nullptr, "rtcNewDevice failed");
    // The destructor does not run when the constructor throws (a bad world): release what was made.
    try {
      Build();
    } catch (...) {
      Release();
      throw;
    }
  }

  ~EmbreeRenderer() override { Release(); }

 private:
  void Build() {
    rtcSetDeviceErrorFunction(device_, OnEmbreeError, nullptr);
    scene_ = rtcNewScene(device_);
    bool any_dynamic = false;
    for (const Object& o : world_.objects) any_dynamic |= o.dynamic;
    rtcSetSceneFlags(scene_, any_dynamic ? (RTC_SCENE_FLAG_DYNAMIC | RTC_SCENE_FLAG_ROBUST) : RTC_SCENE_FLAG_NONE);
    rtcSetSceneBuildQuality(scene_, any_dynamic ? RTC_BUILD_QUALITY_LOW : RTC_BUILD_QUALITY_HIGH);

    for (size_t i = 0; i < world_.objects.size(); ++i) {
      const Object& o = world_.objects[i];
      for (const Surface& s : o.surfaces) {
        if (!s.texture) throw InputError("render: object '" + o.name + "' has a surface without a texture");
        if (s.mesh.triangles.empty()) continue;
        AddGeometry(i, o, s);
      }
    }
    rtcCommitScene(scene_);
    // Each dynamic object also sits alone in a scene of its own, for its unoccluded silhouette.
    object_scenes_.assign(world_.objects.size(), nullptr);
    for (size_t i = 0; i < geometries_.size(); ++i) {
      if (!staging_[i].dynamic) continue;
      RTCScene& alone = object_scenes_[staging_[i].object];
      if (!alone) {
        alone = rtcNewScene(device_);
        rtcSetSceneFlags(alone, RTC_SCENE_FLAG_DYNAMIC | RTC_SCENE_FLAG_ROBUST);
        rtcSetSceneBuildQuality(alone, RTC_BUILD_QUALITY_LOW);
      }
      rtcAttachGeometry(alone, geometries_[i].handle);
    }
    for (RTCScene alone : object_scenes_)
      if (alone) rtcCommitScene(alone);
  }

  void Release() {
    for (RTCScene alone : object_scenes_)
      if (alone) rtcReleaseScene(alone);
    object_scenes_.clear();
    if (scene_) rtcReleaseScene(scene_);
    scene_ = nullptr;
    if (device_) rtcReleaseDevice(device_);
    device_ = nullptr;
  }

 public:
  std::string name() const override { return "embree"; }

  void AdvanceFrame() override {
    bool changed = false;
    for (size_t i = 0; i < geometries_.size(); ++i) {
      if (!staging_[i].dynamic) continue;
      Geometry& g = geometries_[i];
      g.previous_world_positions = staging_[i].world_positions;
      if (!staging_[i].staged) continue;
      staging_.UpdateWorldVertices(i);
      UploadVertices(i);
      rtcUpdateGeometryBuffer(g.handle, RTC_BUFFER_TYPE_VERTEX, 0);
      rtcCommitGeometry(g.handle);
      changed = true;
    }
    if (!changed) return;
    rtcCommitScene(scene_);
    for (RTCScene alone : object_scenes_)
      if (alone) rtcCommitScene(alone);
  }

  Silhouette ObjectSilhouette(size_t object, const PinholeCamera& camera, const Pose& world_from_camera,
                              const cv::Mat_<uint16_t>* rendered_instance) override {
    DOE_CHECK(object < world_.objects.size(), "object index out of range");
    DOE_CHECK(object_scenes_[object] != nullptr, "silhouettes are kept for dynamic objects only");
    camera.Check();
    PrepareRays(camera);
    Silhouette out;
    const std::optional<cv::Rect> searched = staging_.SilhouetteRegion(object, camera, world_from_camera);
    if (!searched) return out;
    const cv::Rect region = *searched;
    // Bands of 4 rows (one packet high) in parallel: the silhouettes of a frame's people were a serial
    // 1.5 ms of each `doe render` frame. Counts add and extents take min and max, so the result does
    // not depend on how the bands are split.
    struct Extent {
      long pixels = 0;
      int min_x = INT32_MAX, min_y = INT32_MAX, max_x = -1, max_y = -1;
      void Add(int x, int y) {
        ++pixels;
        min_x = std::min(min_x, x), min_y = std::min(min_y, y), max_x = std::max(max_x, x), max_y = std::max(max_y, y);
      }
    };
    const auto join = [](Extent a, const Extent& b) {
      a.pixels += b.pixels;
      a.min_x = std::min(a.min_x, b.min_x), a.min_y = std::min(a.min_y, b.min_y);
      a.max_x = std::max(a.max_x, b.max_x), a.max_y = std::max(a.max_y, b.max_y);
      return a;
    };
    const RTCScene scene = object_scenes_[object];
    // A pixel whose ray hit the object in the whole scene hits it alone: the same ray (centre_rays_,
    // Trace16) against the same triangles. Those pixels, most of a visible person, need no ray here.
    const cv::Mat_<uint16_t>* shown = rendered_instance;
    DOE_CHECK(shown == nullptr || (shown->cols == camera.width && shown->rows == camera.height),
              "ObjectSilhouette: the rendered instance image has another size than the camera");
    const uint16_t id = world_.objects[object].instance_id;
    const int bands = (region.height + 3) / 4;
    const Extent seen = tbb::parallel_reduce(
        tbb::blocked_range<int>(0, bands), Extent{},
        [&](const tbb::blocked_range<int>& range, Extent e) {
          alignas(64) int valid[16];
          Eigen::Vector2f dirs[16];
          Hit hits[16];
          for (int band = range.begin(); band != range.end(); ++band) {
            const int by = region.y + 4 * band;
            for (int bx = region.x; bx < region.x + region.width; bx += 4) {
              bool any = false;
              for (int k = 0; k < 16; ++k) {
                const int x = bx + k % 4, y = by + k / 4;
                const bool inside = x < region.x + region.width && y < region.y + region.height;
                const bool known = inside && shown && (*shown)(y, x) == id;
                if (known) e.Add(x, y);
                valid[k] = inside && !known ? -1 : 0;
                any = any || valid[k];
                dirs[k] = valid[k] ? centre_rays_[static_cast<size_t>(y) * camera.width + x] : Eigen::Vector2f::Zero();
              }
              if (!any) continue;
              Trace16(scene, world_from_camera, dirs, valid, hits);
              for (int k = 0; k < 16; ++k)
                if (hits[k].valid) e.Add(bx + k % 4, by + k / 4);
            }
          }
          return e;
        },
        join);
    out.pixels = static_cast<int>(seen.pixels);
    if (out.pixels > 0)
      out.full_box = cv::Rect(seen.min_x, seen.min_y, seen.max_x - seen.min_x + 1, seen.max_y - seen.min_y + 1);
    return out;
  }

  void Render(const PinholeCamera& camera, const Pose& world_from_camera, RenderedFrame* out) override {
    camera.Check();
    PrepareRays(camera);
    out->color.create(camera.height, camera.width, CV_8UC3);
    out->depth.create(camera.height, camera.width);
    out->instance.create(camera.height, camera.width);
    out->displacement.create(camera.height, camera.width);
    if (options_.normals) out->normal.create(camera.height, camera.width);
    RenderRange(camera, world_from_camera, 0, camera.height, out);
  }

  void RenderRows(const PinholeCamera& camera, const Pose& world_from_camera, int row_begin, int row_end,
                  RenderedFrame* out) override {
    camera.Check();
    DOE_CHECK(0 <= row_begin && row_begin <= row_end && row_end <= camera.height, "RenderRows: bad row range");
    DOE_CHECK(out->color.rows == camera.height && out->color.cols == camera.width &&
                  out->depth.size() == out->color.size() && out->instance.size() == out->color.size() &&
                  out->displacement.size() == out->color.size() &&
                  (!options_.normals || out->normal.size() == out->color.size()),
              "RenderRows: the frame's buffers must have the camera's size");
    PrepareRays(camera);
    RenderRange(camera, world_from_camera, row_begin, row_end, out);
  }

  // Tiles of kTile columns by up to kTile rows covering rows [row_begin, row_end), in parallel.
  void RenderRange(const PinholeCamera& camera, const Pose& world_from_camera, int row_begin, int row_end,
                   RenderedFrame* out) {
    const int tiles_x = (camera.width + kTile - 1) / kTile, tiles_y = (row_end - row_begin + kTile - 1) / kTile;
    tbb::parallel_for(tbb::blocked_range<int>(0, tiles_x * tiles_y), [&](const tbb::blocked_range<int>& range) {
      for (int tile = range.begin(); tile != range.end(); ++tile) {
        const int x0 = (tile % tiles_x) * kTile, y0 = row_begin + (tile / tiles_x) * kTile;
        RenderTile(camera, world_from_camera, x0, y0, std::min(x0 + kTile, camera.width),
                   std::min(y0 + kTile, row_end), out);
      }
    });
  }

 private:
  void AddGeometry(size_t object_index, const Object& o, const Surface& s) {
    const size_t index = staging_.Add(object_index, static_cast<size_t>(&s - o.surfaces.data()));
    Geometry g;
    g.instance_id = o.instance_id;
    g.texture = s.texture;
    g.handle = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_TRIANGLE);
    rtcSetGeometryBuildQuality(g.handle, o.dynamic ? RTC_BUILD_QUALITY_REFIT : RTC_BUILD_QUALITY_HIGH);
    rtcSetNewGeometryBuffer(g.handle, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float),
                            s.mesh.positions.size());
    auto* indices = static_cast<uint32_t*>(rtcSetNewGeometryBuffer(
        g.handle, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(uint32_t), s.mesh.triangles.size()));
    const int vertex_count = static_cast<int>(s.mesh.positions.size());
    for (size_t t = 0; t < s.mesh.triangles.size(); ++t) {
      const Eigen::Vector3i& tri = s.mesh.triangles[t];
      for (int k = 0; k < 3; ++k) {
        DOE_CHECK(tri[k] >= 0 && tri[k] < vertex_count, "triangle index out of range in " + o.name);
        indices[3 * t + static_cast<size_t>(k)] = static_cast<uint32_t>(tri[k]);
      }
    }
    g.uv_per_metre.resize(s.mesh.triangles.size(), 0.0f);
    if (s.mesh.uvs.size() == s.mesh.positions.size()) {
      for (size_t t = 0; t < s.mesh.triangles.size(); ++t) {
        const Eigen::Vector3i& tri = s.mesh.triangles[t];
        const Eigen::Vector3f e1 = s.mesh.positions[tri[1]] - s.mesh.positions[tri[0]];
        const Eigen::Vector3f e2 = s.mesh.positions[tri[2]] - s.mesh.positions[tri[0]];
        const Eigen::Vector2f f1 = s.mesh.uvs[tri[1]] - s.mesh.uvs[tri[0]];
        const Eigen::Vector2f f2 = s.mesh.uvs[tri[2]] - s.mesh.uvs[tri[0]];
        const float world_area = e1.cross(e2).norm();
        const float uv_area = std::abs(f1.x() * f2.y() - f1.y() * f2.x());
        g.uv_per_metre[t] = world_area > 0 ? std::sqrt(uv_area / world_area) : 0.0f;
      }
    }
    geometries_.push_back(std::move(g));
    UploadVertices(index);
    StagedSurface& staged = staging_[index];
    if (staged.dynamic) geometries_[index].previous_world_positions = staged.world_positions;
    else staged.world_positions = {};  // static geometry needs no CPU copy of its positions
    rtcCommitGeometry(geometries_[index].handle);
    const unsigned id = rtcAttachGeometry(scene_, geometries_[index].handle);
    DOE_CHECK(id == index, "Embree geometry ids are expected in attach order");
    rtcReleaseGeometry(geometries_[index].handle);  // the scene keeps its reference
  }

  // Copies geometry i's current world-space positions (DynamicGeometry) into its Embree vertex buffer.
  void UploadVertices(size_t i) {
    const std::vector<Eigen::Vector3f>& positions = staging_[i].world_positions;
    auto* vertices = static_cast<float*>(rtcGetGeometryBufferData(geometries_[i].handle, RTC_BUFFER_TYPE_VERTEX, 0));
    for (size_t v = 0; v < positions.size(); ++v)
      vertices[3 * v] = positions[v].x(), vertices[3 * v + 1] = positions[v].y(), vertices[3 * v + 2] = positions[v].z();
  }

  static bool SameCamera(const PinholeCamera& a, const PinholeCamera& b) {
    return a.width == b.width && a.height == b.height && a.fx == b.fx && a.fy == b.fy && a.cx == b.cx &&
           a.cy == b.cy && a.distortion.k1 == b.distortion.k1 && a.distortion.k2 == b.distortion.k2 &&
           a.distortion.p1 == b.distortion.p1 && a.distortion.p2 == b.distortion.p2 &&
           a.distortion.k3 == b.distortion.k3;
  }

  // Camera-frame ray directions (x, y, 1) through each pixel centre, cached for the last two cameras
  // (a sensor with a lens renders through a pinhole and takes silhouettes through the lens).
  void PrepareRays(const PinholeCamera& camera) {
    if (!centre_rays_.empty() && SameCamera(camera, ray_camera_)) return;
    if (!spare_rays_.empty() && SameCamera(camera, spare_camera_)) {
      std::swap(ray_camera_, spare_camera_);
      centre_rays_.swap(spare_rays_);
      return;
    }
    spare_camera_ = ray_camera_;
    spare_rays_.swap(centre_rays_);
    ray_camera_ = camera;
    centre_rays_.resize(static_cast<size_t>(camera.width) * camera.height);
    for (int y = 0; y < camera.height; ++y)
      for (int x = 0; x < camera.width; ++x) centre_rays_[static_cast<size_t>(y) * camera.width + x] = RayAt(camera, x, y);
  }

  static Eigen::Vector2f RayAt(const PinholeCamera& camera, double x, double y) {
    Eigen::Vector2d n((x - camera.cx) / camera.fx, (y - camera.cy) / camera.fy);
    if (!camera.distortion.IsZero()) n = camera.distortion.Remove(n);
    return n.cast<float>();
  }

  struct Hit {
    bool valid = false;
    float t = 0;
    unsigned geometry = 0, primitive = 0;
    float u = 0, v = 0;
    Eigen::Vector3f ng;
  };

  // The near plane, as the OSMesa backend's (osmesa_renderer.cc) and the silhouettes' (kSilhouetteNearZ):
  // surfaces nearer than 1 mm to the camera are not seen. With rays from the centre and no near
  // plane, a camera inside an object saw it at depth 0 (written as "no depth") with its instance id,
  // where OSMesa saw the object's far side (found by RenderProperty.EmbreeAndOsmesaAgree).
  static constexpr float kNearZ = 1e-3f;

  // Traces up to 16 rays (camera-frame directions (x, y, 1)) from the camera centre.
  void Trace16(RTCScene scene, const Pose& world_from_camera, const Eigen::Vector2f* dirs, const int* valid,
               Hit* hits) const {
    RTCRayHit16 rh;
    const Eigen::Matrix3f r = world_from_camera.linear().cast<float>();
    const Eigen::Vector3f o = world_from_camera.translation().cast<float>();
    for (int k = 0; k < 16; ++k) {
      const Eigen::Vector3f d = r * Eigen::Vector3f(dirs[k].x(), dirs[k].y(), 1.0f);
      rh.ray.org_x[k] = o.x(), rh.ray.org_y[k] = o.y(), rh.ray.org_z[k] = o.z();
      rh.ray.dir_x[k] = d.x(), rh.ray.dir_y[k] = d.y(), rh.ray.dir_z[k] = d.z();
      rh.ray.tnear[k] = kNearZ;  // t is the z-depth: directions have z = 1
      rh.ray.tfar[k] = std::numeric_limits<float>::infinity();
      rh.ray.time[k] = 0.0f;
      rh.ray.mask[k] = 0xFFFFFFFFu;  // Debian's Embree has ray masks on: mask 0 would hit nothing
      rh.ray.id[k] = static_cast<unsigned>(k);
      rh.ray.flags[k] = 0;
      rh.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
      rh.hit.instID[0][k] = RTC_INVALID_GEOMETRY_ID;
    }
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    rtcIntersect16(valid, scene, &context, &rh);
    for (int k = 0; k < 16; ++k) {
      hits[k].valid = valid[k] != 0 && rh.hit.geomID[k] != RTC_INVALID_GEOMETRY_ID;
      if (!hits[k].valid) continue;
      hits[k].t = rh.ray.tfar[k];
      hits[k].geometry = rh.hit.geomID[k];
      hits[k].primitive = rh.hit.primID[k];
      hits[k].u = rh.hit.u[k], hits[k].v = rh.hit.v[k];
      hits[k].ng = Eigen::Vector3f(rh.hit.Ng_x[k], rh.hit.Ng_y[k], rh.hit.Ng_z[k]);
    }
  }

  // World-space unit normal facing the ray, and the lit colour (rgb in [0, 1]) of a hit.
  Eigen::Vector3f Shade(const Hit& hit, const Eigen::Vector3f& origin, const Eigen::Vector3f& dir, float fx,
                        Eigen::Vector3f* normal_out) const {
    const Geometry& g = geometries_[hit.geometry];
    const StagedSurface& staged = staging_[hit.geometry];
    const TriangleMesh& mesh = *staged.mesh;
    const Eigen::Vector3i& tri = mesh.triangles[hit.primitive];
    const float w0 = 1.0f - hit.u - hit.v;
    Eigen::Vector3f n;
    const std::vector<Eigen::Vector3f>& normals = staged.world_normals;
    if (normals.size() == mesh.positions.size()) {
      n = w0 * normals[tri[0]] + hit.u * normals[tri[1]] + hit.v * normals[tri[2]];
    } else {
      n = hit.ng;
    }
    n.normalize();
    if (n.dot(dir) > 0) n = -n;
    *normal_out = n;

    Eigen::Vector2f uv = Eigen::Vector2f::Zero();
    if (mesh.uvs.size() == mesh.positions.size())
      uv = w0 * mesh.uvs[tri[0]] + hit.u * mesh.uvs[tri[1]] + hit.v * mesh.uvs[tri[2]];
    const float dir_norm = dir.norm();
    const float cosine = std::max(0.1f, std::abs(n.dot(dir)) / dir_norm);
    // One pixel spans about z / fx metres at depth z (t is z because dir has unit camera z).
    const float footprint = hit.t / fx / cosine * g.uv_per_metre[hit.primitive];
    const Eigen::Vector3f albedo = g.texture->Sample(uv, footprint);

    Eigen::Vector3f light = world_.ambient;
    if (!world_.lights.empty()) {
      const Eigen::Vector3f p = origin + hit.t * dir;
      for (const Light& l : world_.lights) {
        Eigen::Vector3f to_light;
        float distance = std::numeric_limits<float>::infinity();
        if (l.type == Light::Type::kDirectional) {
          to_light = -l.direction.cast<float>().normalized();
        } else {
          to_light = l.position.cast<float>() - p;
          distance = to_light.norm();
          if (distance < 1e-6f) continue;
          to_light /= distance;
        }
        const float ndl = n.dot(to_light);
        if (ndl <= 0) continue;
        if (options_.shadows && l.cast_shadows && Occluded(p + 1e-3f * n, to_light, distance)) continue;
        light += ndl * l.color;
      }
    }
    return albedo.cwiseProduct(light).cwiseMin(1.0f).cwiseMax(0.0f);
  }

  // World motion of the hit point since the previous state: the vertex displacements interpolated.
  Eigen::Vector3f Displacement(const Hit& hit) const {
    const StagedSurface& staged = staging_[hit.geometry];
    if (!staged.dynamic) return Eigen::Vector3f::Zero();
    const std::vector<Eigen::Vector3f>& previous = geometries_[hit.geometry].previous_world_positions;
    const Eigen::Vector3i& tri = staged.mesh->triangles[hit.primitive];
    const float w0 = 1.0f - hit.u - hit.v;
    const float w[3] = {w0, hit.u, hit.v};
    Eigen::Vector3f d = Eigen::Vector3f::Zero();
    for (int k = 0; k < 3; ++k)
      d += w[k] * (staged.world_positions[tri[k]] - previous[tri[k]]);
    return d;
  }

  bool Occluded(const Eigen::Vector3f& from, const Eigen::Vector3f& dir, float distance) const {
    RTCRay ray;
    ray.org_x = from.x(), ray.org_y = from.y(), ray.org_z = from.z();
    ray.dir_x = dir.x(), ray.dir_y = dir.y(), ray.dir_z = dir.z();
    ray.tnear = 0.0f;
    ray.tfar = std::isfinite(distance) ? distance - 1e-3f : std::numeric_limits<float>::infinity();
    ray.time = 0.0f;
    ray.mask = 0xFFFFFFFFu;
    ray.id = 0;
    ray.flags = 0;
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    rtcOccluded1(scene_, &context, &ray);
    return ray.tfar < 0.0f;  // Embree sets tfar to -inf on a hit
  }

  void RenderTile(const PinholeCamera& camera, const Pose& world_from_camera, int x0, int y0, int x1, int y1,
                  RenderedFrame* out) const {
    const Eigen::Vector3f origin = world_from_camera.translation().cast<float>();
    const Eigen::Matrix3f r = world_from_camera.linear().cast<float>();
    const Eigen::Matrix3f camera_from_world = r.transpose();
    const float fx = static_cast<float>(camera.fx);
    const int s = options_.supersample;
    const Eigen::Vector3f background = world_.background;
    alignas(64) int valid[16];
    Eigen::Vector2f dirs[16];
    Hit hits[16];
    for (int by = y0; by < y1; by += 4) {
      for (int bx = x0; bx < x1; bx += 4) {
        for (int k = 0; k < 16; ++k) {
          const int x = bx + k % 4, y = by + k / 4;
          valid[k] = (x < x1 && y < y1) ? -1 : 0;
          dirs[k] = valid[k] ? centre_rays_[static_cast<size_t>(y) * camera.width + x] : Eigen::Vector2f::Zero();
        }
        Trace16(scene_, world_from_camera, dirs, valid, hits);
        Eigen::Vector3f colour[16];
        for (int k = 0; k < 16; ++k) {
          if (!valid[k]) continue;
          const int x = bx + k % 4, y = by + k / 4;
          Eigen::Vector3f n = Eigen::Vector3f::Zero();
          colour[k] = background;
          if (hits[k].valid) {
            const Eigen::Vector3f dir = r * Eigen::Vector3f(dirs[k].x(), dirs[k].y(), 1.0f);
            colour[k] = Shade(hits[k], origin, dir, fx, &n);
          }
          out->depth(y, x) = hits[k].valid ? hits[k].t : 0.0f;
          out->instance(y, x) = hits[k].valid ? geometries_[hits[k].geometry].instance_id : 0;
          const Eigen::Vector3f d = hits[k].valid ? Displacement(hits[k]) : Eigen::Vector3f::Zero();
          out->displacement(y, x) = cv::Vec3f(d.x(), d.y(), d.z());
          if (options_.normals) {
            const Eigen::Vector3f nc = camera_from_world * n;
            out->normal(y, x) = cv::Vec3f(nc.x(), nc.y(), nc.z());
          }
        }
        if (s > 1) SuperSample(camera, world_from_camera, bx, by, valid, colour);
        for (int k = 0; k < 16; ++k) {
          if (!valid[k]) continue;
          const int x = bx + k % 4, y = by + k / 4;
          auto* px = out->color.ptr<uint8_t>(y) + 3 * x;
          px[0] = ChannelByte(colour[k].z() * 255.0f);
          px[1] = ChannelByte(colour[k].y() * 255.0f);
          px[2] = ChannelByte(colour[k].x() * 255.0f);
        }
      }
    }
  }

  // Replaces each pixel's colour with the mean of s x s samples spread over the pixel.
  void SuperSample(const PinholeCamera& camera, const Pose& world_from_camera, int bx, int by, const int* valid,
                   Eigen::Vector3f* colour) const {
    const int s = options_.supersample;
    const Eigen::Vector3f origin = world_from_camera.translation().cast<float>();
    const Eigen::Matrix3f r = world_from_camera.linear().cast<float>();
    Eigen::Vector3f sum[16];
    for (auto& v : sum) v.setZero();
    Eigen::Vector2f dirs[16];
    Hit hits[16];
    for (int sy = 0; sy < s; ++sy) {
      for (int sx = 0; sx < s; ++sx) {
        const double ox = (sx + 0.5) / s - 0.5, oy = (sy + 0.5) / s - 0.5;
        for (int k = 0; k < 16; ++k)
          dirs[k] = valid[k] ? RayAt(camera, bx + k % 4 + ox, by + k / 4 + oy) : Eigen::Vector2f::Zero();
        Trace16(scene_, world_from_camera, dirs, valid, hits);
        for (int k = 0; k < 16; ++k) {
          if (!valid[k]) continue;
          Eigen::Vector3f n;
          const Eigen::Vector3f dir = r * Eigen::Vector3f(dirs[k].x(), dirs[k].y(), 1.0f);
          sum[k] += hits[k].valid ? Shade(hits[k], origin, dir, static_cast<float>(camera.fx), &n) : world_.background;
        }
      }
    }
    for (int k = 0; k < 16; ++k)
      if (valid[k]) colour[k] = sum[k] / static_cast<float>(s * s);
  }

  RenderOptions options_;
  RTCDevice device_ = nullptr;
  RTCScene scene_ = nullptr;
  std::vector<Geometry> geometries_;
  std::vector<RTCScene> object_scenes_;  // per object: its geometry alone (dynamic objects only)
  PinholeCamera ray_camera_, spare_camera_;
  std::vector<Eigen::Vector2f> centre_rays_, spare_rays_;
};

}  // namespace

std::unique_ptr<Renderer> MakeEmbreeRenderer(const World& world, const RenderOptions& options) {
  return std::make_unique<EmbreeRenderer>(world, options);
}

}  // namespace doe::sim
