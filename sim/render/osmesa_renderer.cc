// The OSMesa (llvmpipe) backend; see osmesa_renderer.h. Conventions shared with the Embree backend:
//  - Pixel centres are at integer image coordinates: pixel (u, v) covers window coordinates
//    [u, u + 1) x [v, v + 1) and the projection maps x/z to u = fx x/z + cx, i.e. window u + 0.5.
//    Window row v (counted from the bottom, as GL does) is image row v, so glReadPixels rows come
//    out in image order; the image is "upside down" for GL, which nothing here depends on (no culling).
//  - Depth is reversed (near / z in a 32-bit float depth buffer, infinite far plane, GL_GREATER), so
//    the depth test is precise at every distance; the metric z-depth itself is interpolated from the
//    vertices' camera z (exact for planar triangles) into a float target.
//  - Vertex positions and normals are kept in the world frame (transformed on the CPU, as Embree
//    does), so displacement is current minus previous world position, interpolated at the pixel.
#include "sim/render/osmesa_renderer.h"

#define GL_GLEXT_PROTOTYPES 1
#include <GL/gl.h>
#include <GL/glext.h>
#include <GL/osmesa.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "core/error.h"
#include "sim/render/dynamic_geometry.h"

namespace doe::sim {
namespace {

constexpr int kGlMajor = 4, kGlMinor = 5;
constexpr int kMaxLights = 32;
// Metres: the near clipping plane (Embree's rays start at the same plane, kNearZ in embree_renderer.cc).
// The silhouette search uses kSilhouetteNearZ (dynamic_geometry.h), the same value in double precision.
constexpr float kNear = 1e-3f;

// Attribute locations shared by both programs.
enum Attribute : GLuint { kPosition = 0, kNormal = 1, kUv = 2, kPrevious = 3 };
// Colour attachments of the main frame buffer, in draw-buffer order (= fragment output locations).
enum Target : int { kColor = 0, kDepth = 1, kInstance = 2, kMotion = 3, kNormalTarget = 4, kTargets = 5 };

const char* const kVertexShader = R"(#version 450 core
layout(location = 0) in vec3 position;           // world frame
layout(location = 1) in vec3 normal;             // world frame
layout(location = 2) in vec2 uv;
layout(location = 3) in vec3 previous_position;  // world frame, the previous state
uniform mat3 camera_from_world_r;
uniform vec3 camera_from_world_t;
uniform vec4 projection;  // clip x = p.x x + p.y z, clip y = p.z y + p.w z, clip w = z
out vec3 v_world;
out vec3 v_normal;
out vec2 v_uv;
out vec3 v_motion;
out float v_z;
void main() {
  vec3 c = camera_from_world_r * position + camera_from_world_t;
  v_world = position;
  v_normal = normal;
  v_uv = uv;
  v_motion = position - previous_position;
  v_z = c.z;
  gl_Position = vec4(projection.x * c.x + projection.y * c.z, projection.z * c.y + projection.w * c.z, )"
                                  R"(%NEAR%, c.z);
}
)";

const char* const kFragmentShader = R"(#version 450 core
in vec3 v_world;
in vec3 v_normal;
in vec2 v_uv;
in vec3 v_motion;
in float v_z;
uniform sampler2D albedo;
uniform float log2_size;      // log2(max(width, height)) of the texture's level 0
uniform bool has_normals;
uniform uint instance_id;
uniform vec3 eye;             // camera centre, world frame
uniform float fx;             // focal length of the output image (pixel footprint)
uniform mat3 camera_from_world_r;
uniform vec3 ambient;
uniform int light_count;
uniform vec4 light_vector[%MAX_LIGHTS%];  // w = 0: unit direction towards the light; w = 1: position
uniform vec3 light_color[%MAX_LIGHTS%];
layout(location = 0) out vec4 out_color;
layout(location = 1) out float out_depth;
layout(location = 2) out uint out_instance;
layout(location = 3) out vec4 out_motion;
layout(location = 4) out vec4 out_normal;
void main() {
  vec3 dir = v_world - eye;
  vec3 dpx = dFdx(v_world), dpy = dFdy(v_world);
  vec3 n = normalize(has_normals ? v_normal : cross(dpx, dpy));
  if (dot(n, dir) > 0.0) n = -n;
  // Embree's footprint rule: z / fx metres per pixel, over the incidence cosine, times the triangle's
  // uv units per metre. Within one triangle uv is an affine function of the world point, so the ratio
  // of the screen-derivative areas is exactly sqrt(uv area / world area) of the triangle.
  vec2 dux = dFdx(v_uv), duy = dFdy(v_uv);
  float world_area = length(cross(dpx, dpy));
  float uv_area = abs(dux.x * duy.y - dux.y * duy.x);
  float uv_per_metre = world_area > 0.0 ? sqrt(uv_area / world_area) : 0.0;
  float cosine = max(0.1, abs(dot(n, dir)) / length(dir));
  float footprint = v_z / fx / cosine * uv_per_metre;
  float lod = footprint > 0.0 ? log2(footprint) + log2_size : -1.0;
  vec3 rgb = textureLod(albedo, v_uv, lod).rgb;
  vec3 light = ambient;
  for (int i = 0; i < light_count; ++i) {
    vec3 to_light = light_vector[i].xyz;
    if (light_vector[i].w > 0.5) {
      to_light -= v_world;
      float distance = length(to_light);
      if (distance < 1e-6) continue;
      to_light /= distance;
    }
    float ndl = dot(n, to_light);
    if (ndl > 0.0) light += ndl * light_color[i];
  }
  out_color = vec4(clamp(rgb * light, 0.0, 1.0), 1.0);
  out_depth = v_z;
  out_instance = instance_id;
  out_motion = vec4(v_motion, 0.0);
  out_normal = vec4(camera_from_world_r * n, 0.0);
}
)";

// The silhouette program: the same vertex transform, a constant 1 into the instance target.
const char* const kSilhouetteFragmentShader = R"(#version 450 core
layout(location = 2) out uint out_covered;
void main() { out_covered = 1u; }
)";

std::string Replace(std::string text, const std::string& key, const std::string& value) {
  for (size_t at = text.find(key); at != std::string::npos; at = text.find(key, at + value.size()))
    text.replace(at, key.size(), value);
  return text;
}

GLuint CompileShader(GLenum type, const std::string& source) {
  const GLuint shader = glCreateShader(type);
  const char* text = source.c_str();
  glShaderSource(shader, 1, &text, nullptr);
  glCompileShader(shader);
  GLint ok = GL_FALSE;
  glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
  if (ok != GL_TRUE) {
    char log[4096] = {0};
    glGetShaderInfoLog(shader, sizeof(log), nullptr, log);
    DOE_CHECK(false, std::string("osmesa: shader compilation failed: ") + log);
  }
  return shader;
}

GLuint LinkProgram(const std::string& vertex, const std::string& fragment) {
  const GLuint vs = CompileShader(GL_VERTEX_SHADER, vertex), fs = CompileShader(GL_FRAGMENT_SHADER, fragment);
  const GLuint program = glCreateProgram();
  glAttachShader(program, vs);
  glAttachShader(program, fs);
  glLinkProgram(program);
  glDeleteShader(vs);
  glDeleteShader(fs);
  GLint ok = GL_FALSE;
  glGetProgramiv(program, GL_LINK_STATUS, &ok);
  if (ok != GL_TRUE) {
    char log[4096] = {0};
    glGetProgramInfoLog(program, sizeof(log), nullptr, log);
    DOE_CHECK(false, std::string("osmesa: shader link failed: ") + log);
  }
  return program;
}

void CheckGl(const char* where) {
  const GLenum error = glGetError();
  DOE_CHECK(error == GL_NO_ERROR, std::string("osmesa: OpenGL error ") + std::to_string(error) + " in " + where);
}

// One drawable: a surface of an object, in GPU buffers. Its vertices, pose and staging are the
// DynamicGeometry entry of the same index (CPU copies of the world positions for dynamic surfaces only).
struct DrawSurface {
  uint16_t instance_id = 0;
  bool has_normals = false;
  GLuint texture = 0;
  float log2_size = 0;
  bool moved = false;                      // previous and current positions differ on the GPU
  GLuint vao = 0, position_buffer = 0, normal_buffer = 0, uv_buffer = 0, previous_buffer = 0, index_buffer = 0;
  GLsizei index_count = 0;
};

// An off-screen frame buffer with the colour attachments it was made with and a float depth buffer.
struct FrameTargets {
  int width = 0, height = 0;
  GLuint fbo = 0, depth = 0;
  GLuint color[kTargets] = {0, 0, 0, 0, 0};
};

class OsmesaRenderer final : public StagingRenderer {
 public:
  OsmesaRenderer(const World& world, const RenderOptions& options) : StagingRenderer(world), options_(options) {
    options_.Check();
    if (world_.objects.empty()) throw InputError("render: the world has no objects");
    if (options_.shadows)
      throw InputError("render: the osmesa backend does not render shadows; set render.shadows to false or use "
                       "backend embree");
    if (world_.lights.size() > static_cast<size_t>(kMaxLights))
      throw InputError("render: the osmesa backend takes at most " + std::to_string(kMaxLights) + " lights, got " +
                       std::to_string(world_.lights.size()));
    for (const Object& o : world_.objects)
      for (const Surface& s : o.surfaces)
        if (!s.texture) throw InputError("render: object '" + o.name + "' has a surface without a texture");
    CreateContext();
    MakeCurrent();
    glDisable(GL_DITHER);
    glDisable(GL_CULL_FACE);
    // glClipControl (GL 4.5) is not among libOSMesa's exported symbols: it comes through the proc table.
    const auto clip_control = reinterpret_cast<PFNGLCLIPCONTROLPROC>(OSMesaGetProcAddress("glClipControl"));
    DOE_CHECK(clip_control != nullptr, "osmesa: glClipControl is missing");
    clip_control(GL_LOWER_LEFT, GL_ZERO_TO_ONE);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    const std::string vertex = Replace(kVertexShader, "%NEAR%", std::to_string(kNear));
    program_ = LinkProgram(vertex, Replace(kFragmentShader, "%MAX_LIGHTS%", std::to_string(kMaxLights)));
    silhouette_program_ = LinkProgram(vertex, kSilhouetteFragmentShader);
    LookUpUniforms();
    for (size_t i = 0; i < world_.objects.size(); ++i) {
      const Object& o = world_.objects[i];
      any_dynamic_ |= o.dynamic;
      for (size_t s = 0; s < o.surfaces.size(); ++s)
        if (!o.surfaces[s].mesh.triangles.empty()) AddSurface(i, s);
    }
    CheckGl("set-up");
  }

  ~OsmesaRenderer() override {
    if (!context_) return;
    MakeCurrent();
    for (DrawSurface& d : surfaces_) {
      const GLuint buffers[] = {d.position_buffer, d.normal_buffer, d.uv_buffer, d.previous_buffer, d.index_buffer};
      glDeleteBuffers(5, buffers);
      glDeleteVertexArrays(1, &d.vao);
    }
    for (const auto& [texture, name] : textures_) glDeleteTextures(1, &name);
    DeleteTargets(&main_);
    DeleteTargets(&super_);
    glDeleteProgram(program_);
    glDeleteProgram(silhouette_program_);
    OSMesaMakeCurrent(nullptr, nullptr, GL_UNSIGNED_BYTE, 0, 0);
    OSMesaDestroyContext(context_);
  }

  std::string name() const override { return "osmesa"; }

  void AdvanceFrame() override {
    MakeCurrent();
    for (size_t i = 0; i < surfaces_.size(); ++i) {
      StagedSurface& staged = staging_[i];
      if (!staged.dynamic) continue;
      DrawSurface& d = surfaces_[i];
      // The current state becomes the previous one (a GPU-side copy); unmoved surfaces already match.
      const GLsizeiptr bytes = static_cast<GLsizeiptr>(staged.world_positions.size() * sizeof(Eigen::Vector3f));
      if (d.moved || staged.staged) {
        glBindBuffer(GL_COPY_READ_BUFFER, d.position_buffer);
        glBindBuffer(GL_COPY_WRITE_BUFFER, d.previous_buffer);
        glCopyBufferSubData(GL_COPY_READ_BUFFER, GL_COPY_WRITE_BUFFER, 0, 0, bytes);
      }
      d.moved = staged.staged;
      if (!staged.staged) continue;
      staging_.UpdateWorldVertices(i);
      glBindBuffer(GL_ARRAY_BUFFER, d.position_buffer);
      glBufferSubData(GL_ARRAY_BUFFER, 0, bytes, staged.world_positions.data());
      if (d.has_normals) {
        glBindBuffer(GL_ARRAY_BUFFER, d.normal_buffer);
        glBufferSubData(GL_ARRAY_BUFFER, 0, bytes, staged.world_normals.data());
      }
    }
    glBindBuffer(GL_ARRAY_BUFFER, 0);
    CheckGl("AdvanceFrame");
  }

  Silhouette ObjectSilhouette(size_t object, const PinholeCamera& camera, const Pose& world_from_camera,
                              const cv::Mat_<uint16_t>* /*rendered_instance*/) override {
    DOE_CHECK(object < world_.objects.size(), "object index out of range");
    DOE_CHECK(world_.objects[object].dynamic, "silhouettes are kept for dynamic objects only");
    CheckCamera(camera);
    MakeCurrent();
    Silhouette out;
    const std::optional<cv::Rect> searched = staging_.SilhouetteRegion(object, camera, world_from_camera);
    if (!searched) return out;
    const cv::Rect region = *searched;
    EnsureTargets(&main_, camera.width, camera.height, true);
    glBindFramebuffer(GL_FRAMEBUFFER, main_.fbo);
    const GLenum buffers[] = {GL_NONE, GL_NONE, GL_COLOR_ATTACHMENT0 + kInstance};
    glDrawBuffers(3, buffers);
    glViewport(0, 0, camera.width, camera.height);
    glEnable(GL_SCISSOR_TEST);
    glScissor(region.x, region.y, region.width, region.height);
    const GLuint zero[4] = {0, 0, 0, 0};
    glClearBufferuiv(GL_COLOR, kInstance, zero);
    glDisable(GL_DEPTH_TEST);
    glUseProgram(silhouette_program_);
    SetCameraUniforms(silhouette_uniforms_, camera, world_from_camera);
    for (size_t i = 0; i < surfaces_.size(); ++i) {
      if (staging_[i].object != object) continue;
      const DrawSurface& d = surfaces_[i];
      glBindVertexArray(d.vao);
      glDrawElements(GL_TRIANGLES, d.index_count, GL_UNSIGNED_INT, nullptr);
    }
    glDisable(GL_SCISSOR_TEST);
    cv::Mat_<uint16_t> covered(region.height, region.width);
    glReadBuffer(GL_COLOR_ATTACHMENT0 + kInstance);
    glReadPixels(region.x, region.y, region.width, region.height, GL_RED_INTEGER, GL_UNSIGNED_SHORT, covered.data);
    CheckGl("ObjectSilhouette");
    int min_x = camera.width, min_y = camera.height, max_x = -1, max_y = -1;
    for (int y = 0; y < covered.rows; ++y) {
      const uint16_t* row = covered[y];
      for (int x = 0; x < covered.cols; ++x) {
        if (!row[x]) continue;
        ++out.pixels;
        min_x = std::min(min_x, x), min_y = std::min(min_y, y), max_x = std::max(max_x, x), max_y = std::max(max_y, y);
      }
    }
    if (out.pixels > 0) out.full_box = cv::Rect(region.x + min_x, region.y + min_y, max_x - min_x + 1, max_y - min_y + 1);
    return out;
  }

  void Render(const PinholeCamera& camera, const Pose& world_from_camera, RenderedFrame* out) override {
    CheckCamera(camera);
    MakeCurrent();
    const int w = camera.width, h = camera.height;
    out->color.create(h, w, CV_8UC3);
    out->depth.create(h, w);
    out->instance.create(h, w);
    out->displacement.create(h, w);
    if (options_.normals) out->normal.create(h, w);

    EnsureTargets(&main_, w, h, true);
    glBindFramebuffer(GL_FRAMEBUFFER, main_.fbo);
    GLenum buffers[kTargets];
    for (int i = 0; i < kTargets; ++i) buffers[i] = GL_COLOR_ATTACHMENT0 + static_cast<GLenum>(i);
    if (!any_dynamic_) buffers[kMotion] = GL_NONE;  // nothing moves: displacement is zero everywhere
    if (!options_.normals) buffers[kNormalTarget] = GL_NONE;
    glDrawBuffers(kTargets, buffers);
    DrawScene(camera, camera.fx, world_from_camera);

    Read(kColor, GL_BGR, GL_UNSIGNED_BYTE, out->color.data);
    Read(kDepth, GL_RED, GL_FLOAT, out->depth.data);
    Read(kInstance, GL_RED_INTEGER, GL_UNSIGNED_SHORT, out->instance.data);
    if (any_dynamic_) {
      Read(kMotion, GL_RGB, GL_FLOAT, out->displacement.data);
    } else {
      out->displacement.setTo(cv::Vec3f(0, 0, 0));
    }
    if (options_.normals) Read(kNormalTarget, GL_RGB, GL_FLOAT, out->normal.data);

    // Supersampling: colour from an s-times larger image whose pixel centres are the s x s sample
    // positions Embree uses ((i + 0.5) / s - 0.5 around each centre), averaged per pixel. The texture
    // footprint stays that of the output pixel, as in Embree.
    const int s = options_.supersample;
    if (s > 1) {
      const PinholeCamera big = camera.Resized(w * s, h * s);
      EnsureTargets(&super_, big.width, big.height, false);
      glBindFramebuffer(GL_FRAMEBUFFER, super_.fbo);
      const GLenum colour_only = GL_COLOR_ATTACHMENT0;
      glDrawBuffers(1, &colour_only);
      DrawScene(big, camera.fx, world_from_camera);
      cv::Mat samples(big.height, big.width, CV_8UC3);
      glReadBuffer(GL_COLOR_ATTACHMENT0);
      glReadPixels(0, 0, big.width, big.height, GL_BGR, GL_UNSIGNED_BYTE, samples.data);
      const int n = s * s;
      std::vector<int> sum(static_cast<size_t>(w) * 3);
      for (int y = 0; y < h; ++y) {
        std::fill(sum.begin(), sum.end(), 0);
        for (int sy = 0; sy < s; ++sy) {
          const uint8_t* row = samples.ptr<uint8_t>(y * s + sy);
          for (int x = 0; x < w * s; ++x)
            for (int c = 0; c < 3; ++c) sum[static_cast<size_t>(x / s) * 3 + c] += row[3 * x + c];
        }
        uint8_t* dst = out->color.ptr<uint8_t>(y);
        for (size_t i = 0; i < sum.size(); ++i) dst[i] = static_cast<uint8_t>((sum[i] + n / 2) / n);
      }
    }
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    CheckGl("Render");
  }

 private:
  struct Uniforms {
    GLint camera_from_world_r = -1, camera_from_world_t = -1, projection = -1;
    GLint albedo = -1, log2_size = -1, has_normals = -1, instance_id = -1, eye = -1, fx = -1, ambient = -1;
    GLint light_count = -1, light_vector = -1, light_color = -1;
  };

  void CreateContext() {
    // llvmpipe sizes its rasteriser pool from LP_NUM_THREADS when the (process-wide) screen is made.
    const size_t threads = options_.threads > 0 ? static_cast<size_t>(options_.threads)
                                                : tbb::global_control::active_value(
                                                      tbb::global_control::max_allowed_parallelism);
    setenv("LP_NUM_THREADS", std::to_string(std::max<size_t>(1, threads)).c_str(), /*overwrite=*/0);
    const int attributes[] = {OSMESA_FORMAT, OSMESA_RGBA, OSMESA_DEPTH_BITS, 0, OSMESA_STENCIL_BITS, 0,
                              OSMESA_ACCUM_BITS, 0, OSMESA_PROFILE, OSMESA_CORE_PROFILE,
                              OSMESA_CONTEXT_MAJOR_VERSION, kGlMajor, OSMESA_CONTEXT_MINOR_VERSION, kGlMinor, 0};
    context_ = OSMesaCreateContextAttribs(attributes, nullptr);
    if (!context_)
      throw InputError("render: the osmesa backend could not create an OpenGL " + std::to_string(kGlMajor) + "." +
                       std::to_string(kGlMinor) +
                       " core profile context (OSMesaCreateContextAttribs failed; Mesa's llvmpipe driver is needed, "
                       "not softpipe or swrast); use backend embree");
  }

  void MakeCurrent() {
    if (OSMesaGetCurrentContext() == context_) return;
    // Rendering goes to frame buffer objects; the context's own buffer is a 1 x 1 placeholder.
    const GLboolean ok = OSMesaMakeCurrent(context_, placeholder_, GL_UNSIGNED_BYTE, 1, 1);
    DOE_CHECK(ok == GL_TRUE, "OSMesaMakeCurrent failed");
  }

  void LookUpUniforms() {
    auto look_up = [](GLuint program, Uniforms* u) {
      u->camera_from_world_r = glGetUniformLocation(program, "camera_from_world_r");
      u->camera_from_world_t = glGetUniformLocation(program, "camera_from_world_t");
      u->projection = glGetUniformLocation(program, "projection");
      u->albedo = glGetUniformLocation(program, "albedo");
      u->log2_size = glGetUniformLocation(program, "log2_size");
      u->has_normals = glGetUniformLocation(program, "has_normals");
      u->instance_id = glGetUniformLocation(program, "instance_id");
      u->eye = glGetUniformLocation(program, "eye");
      u->fx = glGetUniformLocation(program, "fx");
      u->ambient = glGetUniformLocation(program, "ambient");
      u->light_count = glGetUniformLocation(program, "light_count");
      u->light_vector = glGetUniformLocation(program, "light_vector");
      u->light_color = glGetUniformLocation(program, "light_color");
    };
    look_up(program_, &uniforms_);
    look_up(silhouette_program_, &silhouette_uniforms_);
    glUseProgram(program_);
    glUniform1i(uniforms_.albedo, 0);
    glUniform3f(uniforms_.ambient, world_.ambient.x(), world_.ambient.y(), world_.ambient.z());
    std::vector<float> vectors, colours;
    for (const Light& l : world_.lights) {
      const Eigen::Vector3f v = l.type == Light::Type::kDirectional ? Eigen::Vector3f(-l.direction.cast<float>().normalized())
                                                                    : Eigen::Vector3f(l.position.cast<float>());
      vectors.insert(vectors.end(), {v.x(), v.y(), v.z(), l.type == Light::Type::kPoint ? 1.0f : 0.0f});
      colours.insert(colours.end(), {l.color.x(), l.color.y(), l.color.z()});
    }
    const GLsizei n = static_cast<GLsizei>(world_.lights.size());
    glUniform1i(uniforms_.light_count, n);
    if (n > 0) {
      glUniform4fv(uniforms_.light_vector, n, vectors.data());
      glUniform3fv(uniforms_.light_color, n, colours.data());
    }
  }

  GLuint TextureName(const std::shared_ptr<const Texture>& texture) {
    const auto found = textures_.find(texture.get());
    if (found != textures_.end()) return found->second;
    GLuint name = 0;
    glGenTextures(1, &name);
    glBindTexture(GL_TEXTURE_2D, name);
    // The texture's own pyramid (the same box filter Embree samples), as 8-bit RGBA: level 0 is the
    // 8-bit source exactly; the coarser levels round to the nearest 1/255.
    std::vector<uint8_t> rgba;
    for (int i = 0; i < texture->levels(); ++i) {
      const Texture::LevelView level = texture->level(i);
      const size_t n = static_cast<size_t>(level.width) * static_cast<size_t>(level.height);
      rgba.resize(4 * n);
      for (size_t k = 0; k < n; ++k) {
        for (int c = 0; c < 3; ++c) {
          const float v = std::clamp(level.texels[k][c], 0.0f, 1.0f);
          rgba[4 * k + static_cast<size_t>(c)] = static_cast<uint8_t>(std::lround(v * 255.0f));
        }
        rgba[4 * k + 3] = 255;
      }
      glTexImage2D(GL_TEXTURE_2D, i, GL_RGBA8, level.width, level.height, 0, GL_RGBA, GL_UNSIGNED_BYTE, rgba.data());
    }
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_BASE_LEVEL, 0);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAX_LEVEL, texture->levels() - 1);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_REPEAT);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_REPEAT);
    textures_.emplace(texture.get(), name);
    return name;
  }

  void AddSurface(size_t object, size_t surface) {
    const Object& o = world_.objects[object];
    const Surface& s = o.surfaces[surface];
    StagedSurface& staged = staging_[staging_.Add(object, surface)];
    DrawSurface d;
    d.instance_id = o.instance_id;
    d.has_normals = s.mesh.normals.size() == s.mesh.positions.size();
    d.texture = TextureName(s.texture);
    d.log2_size = std::log2(static_cast<float>(std::max(s.texture->width(), s.texture->height())));
    const int vertex_count = static_cast<int>(s.mesh.positions.size());
    std::vector<uint32_t> indices(3 * s.mesh.triangles.size());
    for (size_t t = 0; t < s.mesh.triangles.size(); ++t)
      for (int k = 0; k < 3; ++k) {
        const int index = s.mesh.triangles[t][k];
        DOE_CHECK(index >= 0 && index < vertex_count, "triangle index out of range in " + o.name);
        indices[3 * t + static_cast<size_t>(k)] = static_cast<uint32_t>(index);
      }
    d.index_count = static_cast<GLsizei>(indices.size());

    const GLenum usage = staged.dynamic ? GL_DYNAMIC_DRAW : GL_STATIC_DRAW;
    const GLsizeiptr bytes = static_cast<GLsizeiptr>(staged.world_positions.size() * sizeof(Eigen::Vector3f));
    glGenVertexArrays(1, &d.vao);
    glBindVertexArray(d.vao);
    auto attribute = [](GLuint location, GLuint buffer, GLint components) {
      glBindBuffer(GL_ARRAY_BUFFER, buffer);
      glVertexAttribPointer(location, components, GL_FLOAT, GL_FALSE, 0, nullptr);
      glEnableVertexAttribArray(location);
    };
    glGenBuffers(1, &d.position_buffer);
    glBindBuffer(GL_ARRAY_BUFFER, d.position_buffer);
    glBufferData(GL_ARRAY_BUFFER, bytes, staged.world_positions.data(), usage);
    attribute(kPosition, d.position_buffer, 3);
    if (staged.dynamic) {
      glGenBuffers(1, &d.previous_buffer);
      glBindBuffer(GL_ARRAY_BUFFER, d.previous_buffer);
      glBufferData(GL_ARRAY_BUFFER, bytes, staged.world_positions.data(), usage);
      attribute(kPrevious, d.previous_buffer, 3);
    } else {
      attribute(kPrevious, d.position_buffer, 3);  // static: previous = current, displacement exactly 0
    }
    if (d.has_normals) {
      glGenBuffers(1, &d.normal_buffer);
      glBindBuffer(GL_ARRAY_BUFFER, d.normal_buffer);
      glBufferData(GL_ARRAY_BUFFER, bytes, staged.world_normals.data(), usage);
      attribute(kNormal, d.normal_buffer, 3);
    }
    if (s.mesh.uvs.size() == s.mesh.positions.size()) {
      glGenBuffers(1, &d.uv_buffer);
      glBindBuffer(GL_ARRAY_BUFFER, d.uv_buffer);
      glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(s.mesh.uvs.size() * sizeof(Eigen::Vector2f)),
                   s.mesh.uvs.data(), GL_STATIC_DRAW);
      attribute(kUv, d.uv_buffer, 2);
    }  // else: the attribute's generic value, (0, 0), as Embree samples uv 0 without uvs
    glGenBuffers(1, &d.index_buffer);
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, d.index_buffer);
    glBufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(indices.size() * sizeof(uint32_t)), indices.data(),
                 GL_STATIC_DRAW);
    glBindVertexArray(0);
    glBindBuffer(GL_ARRAY_BUFFER, 0);
    if (!staged.dynamic) {  // static surfaces need no CPU copy (their bounds stay, for culling)
      staged.world_positions = {};
      staged.world_normals = {};
    }
    surfaces_.push_back(std::move(d));
  }

  void CheckCamera(const PinholeCamera& camera) const {
    camera.Check();
    if (!camera.distortion.IsZero())
      throw InputError("render: the osmesa backend renders pinhole cameras only (the camera has lens distortion); "
                       "use backend embree");
  }

  // Projection constants for the vertex shader: clip x = a x + b z, clip y = c y + d z, clip w = z.
  static Eigen::Vector4f Projection(const PinholeCamera& camera) {
    const double w = camera.width, h = camera.height;
    return Eigen::Vector4d(2.0 * camera.fx / w, 2.0 * (camera.cx + 0.5) / w - 1.0, 2.0 * camera.fy / h,
                           2.0 * (camera.cy + 0.5) / h - 1.0)
        .cast<float>();
  }

  void SetCameraUniforms(const Uniforms& u, const PinholeCamera& camera, const Pose& world_from_camera) const {
    const Pose camera_from_world = world_from_camera.inverse();
    const Eigen::Matrix3f r = camera_from_world.linear().cast<float>();
    const Eigen::Vector3f t = camera_from_world.translation().cast<float>();
    glUniformMatrix3fv(u.camera_from_world_r, 1, GL_FALSE, r.data());  // Eigen is column-major, as GL
    glUniform3f(u.camera_from_world_t, t.x(), t.y(), t.z());
    const Eigen::Vector4f p = Projection(camera);
    glUniform4f(u.projection, p.x(), p.y(), p.z(), p.w());
  }

  // True if the box lies wholly outside one plane of the view frustum (near plane or an image side).
  static bool OutsideFrustum(const Eigen::AlignedBox3f& box, const Eigen::Matrix3f& r, const Eigen::Vector3f& t,
                             const Eigen::Vector4f& p) {
    if (box.isEmpty()) return true;
    int out[5] = {0, 0, 0, 0, 0};
    for (int k = 0; k < 8; ++k) {
      const Eigen::Vector3f c = r * box.corner(static_cast<Eigen::AlignedBox3f::CornerType>(k)) + t;
      const float x = p.x() * c.x() + p.y() * c.z(), y = p.z() * c.y() + p.w() * c.z(), w = c.z();
      out[0] += w < kNear, out[1] += x < -w, out[2] += x > w, out[3] += y < -w, out[4] += y > w;
    }
    return std::any_of(std::begin(out), std::end(out), [](int n) { return n == 8; });
  }

  // Clears the bound frame buffer's targets and draws every surface in view.
  void DrawScene(const PinholeCamera& camera, double footprint_fx, const Pose& world_from_camera) {
    glViewport(0, 0, camera.width, camera.height);
    const float background[4] = {world_.background.x(), world_.background.y(), world_.background.z(), 1.0f};
    const float zero[4] = {0, 0, 0, 0};
    const GLuint zero_u[4] = {0, 0, 0, 0};
    glClearBufferfv(GL_COLOR, kColor, background);
    glClearBufferfv(GL_COLOR, kDepth, zero);
    glClearBufferuiv(GL_COLOR, kInstance, zero_u);
    glClearBufferfv(GL_COLOR, kMotion, zero);
    glClearBufferfv(GL_COLOR, kNormalTarget, zero);
    const float far_depth = 0.0f;  // reversed depth: 0 is infinitely far
    glClearBufferfv(GL_DEPTH, 0, &far_depth);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_GREATER);
    glUseProgram(program_);
    SetCameraUniforms(uniforms_, camera, world_from_camera);
    const Eigen::Vector3f eye = world_from_camera.translation().cast<float>();
    glUniform3f(uniforms_.eye, eye.x(), eye.y(), eye.z());
    glUniform1f(uniforms_.fx, static_cast<float>(footprint_fx));
    const Pose camera_from_world = world_from_camera.inverse();
    const Eigen::Matrix3f r = camera_from_world.linear().cast<float>();
    const Eigen::Vector3f t = camera_from_world.translation().cast<float>();
    const Eigen::Vector4f p = Projection(camera);
    // The surfaces in view, nearest first: the early depth test then skips most hidden fragments.
    draw_order_.clear();
    for (size_t i = 0; i < surfaces_.size(); ++i) {
      const Eigen::AlignedBox3f& box = staging_[i].bounds;
      if (OutsideFrustum(box, r, t, p)) continue;
      draw_order_.push_back({box.squaredExteriorDistance(eye), i});
    }
    std::sort(draw_order_.begin(), draw_order_.end());
    glActiveTexture(GL_TEXTURE0);
    for (const auto& [distance, index] : draw_order_) {
      const DrawSurface& d = surfaces_[index];
      glBindTexture(GL_TEXTURE_2D, d.texture);
      glUniform1f(uniforms_.log2_size, d.log2_size);
      glUniform1i(uniforms_.has_normals, d.has_normals ? 1 : 0);
      glUniform1ui(uniforms_.instance_id, d.instance_id);
      glBindVertexArray(d.vao);
      glDrawElements(GL_TRIANGLES, d.index_count, GL_UNSIGNED_INT, nullptr);
    }
    glBindVertexArray(0);
  }

  void Read(int target, GLenum format, GLenum type, void* data) const {
    glReadBuffer(GL_COLOR_ATTACHMENT0 + static_cast<GLenum>(target));
    glReadPixels(0, 0, main_.width, main_.height, format, type, data);
  }

  // (Re)creates a frame buffer of the given size: all targets (full) or colour only, plus depth.
  void EnsureTargets(FrameTargets* f, int width, int height, bool full) {
    if (f->fbo && f->width == width && f->height == height) return;
    DeleteTargets(f);
    f->width = width;
    f->height = height;
    glGenFramebuffers(1, &f->fbo);
    glBindFramebuffer(GL_FRAMEBUFFER, f->fbo);
    const GLenum formats[kTargets] = {GL_RGBA8, GL_R32F, GL_R16UI, GL_RGBA32F, GL_RGBA32F};
    for (int i = 0; i < (full ? kTargets : 1); ++i) {
      glGenRenderbuffers(1, &f->color[i]);
      glBindRenderbuffer(GL_RENDERBUFFER, f->color[i]);
      glRenderbufferStorage(GL_RENDERBUFFER, formats[i], width, height);
      glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0 + static_cast<GLenum>(i), GL_RENDERBUFFER,
                                f->color[i]);
    }
    glGenRenderbuffers(1, &f->depth);
    glBindRenderbuffer(GL_RENDERBUFFER, f->depth);
    glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT32F, width, height);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, f->depth);
    const GLenum status = glCheckFramebufferStatus(GL_FRAMEBUFFER);
    DOE_CHECK(status == GL_FRAMEBUFFER_COMPLETE, "osmesa: incomplete frame buffer " + std::to_string(status));
  }

  static void DeleteTargets(FrameTargets* f) {
    if (!f->fbo) return;
    glDeleteFramebuffers(1, &f->fbo);
    for (GLuint& c : f->color)
      if (c) glDeleteRenderbuffers(1, &c), c = 0;
    glDeleteRenderbuffers(1, &f->depth);
    *f = FrameTargets{};
  }

  RenderOptions options_;
  OSMesaContext context_ = nullptr;
  unsigned char placeholder_[4] = {0, 0, 0, 0};
  GLuint program_ = 0, silhouette_program_ = 0;
  Uniforms uniforms_, silhouette_uniforms_;
  std::map<const Texture*, GLuint> textures_;
  std::vector<DrawSurface> surfaces_;
  bool any_dynamic_ = false;
  FrameTargets main_, super_;
  std::vector<std::pair<float, size_t>> draw_order_;  // (squared distance to the eye, surface), per frame
};

}  // namespace

std::unique_ptr<Renderer> MakeOsmesaRenderer(const World& world, const RenderOptions& options) {
  return std::make_unique<OsmesaRenderer>(world, options);
}

}  // namespace doe::sim
