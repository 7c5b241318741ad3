#include "sim/world/procedural_meshes.h"

#include <cmath>
#include <string>

#include <Eigen/Geometry>

#include "core/error.h"
#include "core/text.h"

namespace doe::sim {
namespace {

constexpr double kTwoPi = 6.283185307179586;
constexpr long kMaxCells = 4'000'000;

// Grid cells along an edge of `length` metres.
int Cells(float length, float max_edge) {
  if (max_edge <= 0.0f) return 1;
  const double n = std::ceil(length / max_edge - 1e-4);
  if (n > kMaxCells)
    throw InputError("max_edge = " + FormatNumber(max_edge) + " splits a " + FormatNumber(length) +
                     " m edge into too many cells");
  return std::max(1, static_cast<int>(n));
}

void CheckCellCount(long cells) {
  if (cells > kMaxCells)
    throw InputError("tessellation would make " + std::to_string(cells) + " cells (at most " +
                     std::to_string(kMaxCells) + "): use a larger max_edge");
}

int AddVertex(TriangleMesh& mesh, const Eigen::Vector3f& p, const Eigen::Vector3f& n,
              const Eigen::Vector2f& uv) {
  mesh.positions.push_back(p);
  mesh.normals.push_back(n);
  mesh.uvs.push_back(uv);
  return static_cast<int>(mesh.positions.size() - 1);
}

}  // namespace

void MeshMapping::Check() const {
  if (!(texture_size.x() > 0.0f && texture_size.y() > 0.0f && texture_size.allFinite()))
    throw InputError("texture_size = (" + FormatNumber(texture_size.x()) + ", " + FormatNumber(texture_size.y()) +
                     "): both must be > 0");
  if (!uv_offset.allFinite())
    throw InputError("uv_offset = (" + FormatNumber(uv_offset.x()) + ", " + FormatNumber(uv_offset.y()) + "): must be finite");
  if (!(max_edge >= 0.0f && std::isfinite(max_edge)))
    throw InputError("max_edge = " + FormatNumber(max_edge) + ": must be >= 0 (0 = no tessellation)");
}

MeshMapping TiledMapping(float size, float max_edge) {
  MeshMapping m;
  m.texture_size = Eigen::Vector2f(size, size);
  m.max_edge = max_edge;
  return m;
}

TriangleMesh MakeQuad(const Eigen::Vector3f& origin, const Eigen::Vector3f& right, const Eigen::Vector3f& up,
                      const MeshMapping& mapping) {
  mapping.Check();
  const Eigen::Vector3f cross = right.cross(up);
  const float width = right.norm(), height = up.norm();
  if (!(width > 0.0f && height > 0.0f) || !(cross.norm() > 1e-6f * width * height) || !origin.allFinite())
    throw InputError("quad edges must be finite, non-zero and not parallel");
  const Eigen::Vector3f normal = cross.normalized();
  const int nu = Cells(width, mapping.max_edge), nv = Cells(height, mapping.max_edge);
  CheckCellCount(static_cast<long>(nu) * nv);
  TriangleMesh mesh;
  mesh.positions.reserve(static_cast<size_t>((nu + 1) * (nv + 1)));
  mesh.normals.reserve(mesh.positions.capacity());
  mesh.uvs.reserve(mesh.positions.capacity());
  for (int j = 0; j <= nv; ++j)
    for (int i = 0; i <= nu; ++i) {
      const float s = static_cast<float>(i) / nu, t = static_cast<float>(j) / nv;
      const Eigen::Vector2f uv(s * width / mapping.texture_size.x(),
                               (1.0f - t) * height / mapping.texture_size.y());
      AddVertex(mesh, origin + s * right + t * up, normal, uv + mapping.uv_offset);
    }
  mesh.triangles.reserve(static_cast<size_t>(2 * nu * nv));
  for (int j = 0; j < nv; ++j)
    for (int i = 0; i < nu; ++i) {
      const int a = j * (nu + 1) + i, b = a + 1, c = b + nu + 1, d = a + nu + 1;
      mesh.triangles.emplace_back(a, b, c);
      mesh.triangles.emplace_back(a, c, d);
    }
  return mesh;
}

TriangleMesh MakeBox(const Eigen::Vector3f& min, const Eigen::Vector3f& max, const MeshMapping& mapping,
                     unsigned faces) {
  const Eigen::Vector3f size = max - min;
  if (!(size.minCoeff() > 0.0f) || !size.allFinite())
    throw InputError("box extents (" + FormatNumber(size.x()) + ", " + FormatNumber(size.y()) + ", " + FormatNumber(size.z()) +
                     ") must all be > 0");
  const Eigen::Vector3f x(size.x(), 0, 0), y(0, size.y(), 0), z(0, 0, size.z());
  TriangleMesh mesh;
  if (faces & kBoxXMin) mesh.Append(MakeQuad({min.x(), max.y(), min.z()}, -y, z, mapping));
  if (faces & kBoxXMax) mesh.Append(MakeQuad({max.x(), min.y(), min.z()}, y, z, mapping));
  if (faces & kBoxYMin) mesh.Append(MakeQuad({min.x(), min.y(), min.z()}, x, z, mapping));
  if (faces & kBoxYMax) mesh.Append(MakeQuad({max.x(), max.y(), min.z()}, -x, z, mapping));
  if (faces & kBoxZMin) mesh.Append(MakeQuad({min.x(), max.y(), min.z()}, x, -y, mapping));
  if (faces & kBoxZMax) mesh.Append(MakeQuad({min.x(), min.y(), max.z()}, x, y, mapping));
  return mesh;
}

RoomMeshes MakeRoom(const Eigen::Vector3f& min, const Eigen::Vector3f& max, const MeshMapping& floor,
                    const MeshMapping& walls, const MeshMapping& ceiling, float overlap) {
  const Eigen::Vector3f size = max - min;
  if (!(size.minCoeff() > 0.0f) || !size.allFinite())
    throw InputError("room extents (" + FormatNumber(size.x()) + ", " + FormatNumber(size.y()) + ", " + FormatNumber(size.z()) +
                     ") must all be > 0");
  if (!(overlap >= 0.0f && overlap < 0.5f * size.minCoeff()))
    throw InputError("room overlap = " + FormatNumber(overlap) + ": must be >= 0 and small against the room");
  const Eigen::Vector3f x(size.x(), 0, 0), y(0, size.y(), 0), z(0, 0, size.z());
  const float e = overlap;
  const Eigen::Vector3f ex(e, 0, 0), ey(0, e, 0), ez(0, 0, e);
  RoomMeshes room;
  room.floor = MakeQuad(min, x, y, floor);
  room.ceiling = MakeQuad({min.x(), max.y(), max.z()}, x, -y, ceiling);
  const Eigen::Vector3f up = z + 2 * ez;
  room.wall_north = MakeQuad(Eigen::Vector3f(min.x(), max.y(), min.z()) - ex - ez, x + 2 * ex, up, walls);
  room.wall_south = MakeQuad(Eigen::Vector3f(max.x(), min.y(), min.z()) + ex - ez, -x - 2 * ex, up, walls);
  room.wall_east = MakeQuad(Eigen::Vector3f(max.x(), max.y(), min.z()) + ey - ez, -y - 2 * ey, up, walls);
  room.wall_west = MakeQuad(min - ey - ez, y + 2 * ey, up, walls);
  return room;
}

void CylinderShape::Check() const {
  if (!(radius_bottom >= 0.0f && radius_top >= 0.0f && std::isfinite(radius_bottom) &&
        std::isfinite(radius_top)) ||
      radius_bottom + radius_top <= 0.0f)
    throw InputError("cylinder radii (" + FormatNumber(radius_bottom) + ", " + FormatNumber(radius_top) +
                     ") must be >= 0 and not both 0");
  if (!(height > 0.0f && std::isfinite(height)))
    throw InputError("cylinder height = " + FormatNumber(height) + ": must be > 0");
  if (segments < 3 || segments > 4096)
    throw InputError("cylinder segments = " + std::to_string(segments) + ": must be in 3..4096");
}

TriangleMesh MakeCylinder(const CylinderShape& shape, const MeshMapping& mapping) {
  shape.Check();
  mapping.Check();
  const int n = shape.segments;
  const float rb = shape.radius_bottom, rt = shape.radius_top, h = shape.height;
  const float slant = std::hypot(h, rt - rb);
  const int m = Cells(slant, mapping.max_edge);
  CheckCellCount(static_cast<long>(n) * m);
  const float circumference = static_cast<float>(kTwoPi) * 0.5f * (rb + rt);
  std::vector<float> cosines(static_cast<size_t>(n) + 1), sines(static_cast<size_t>(n) + 1);
  for (int k = 0; k <= n; ++k) {
    const double theta = kTwoPi * (k % n) / n;
    cosines[static_cast<size_t>(k)] = static_cast<float>(std::cos(theta));
    sines[static_cast<size_t>(k)] = static_cast<float>(std::sin(theta));
  }
  TriangleMesh mesh;
  for (int j = 0; j <= m; ++j) {
    const float t = static_cast<float>(j) / m;
    const float r = rb + (rt - rb) * t;
    for (int k = 0; k <= n; ++k) {
      const float c = cosines[static_cast<size_t>(k)], s = sines[static_cast<size_t>(k)];
      const Eigen::Vector3f normal = Eigen::Vector3f(c, s, (rb - rt) / h).normalized();
      const Eigen::Vector2f uv(static_cast<float>(k) / n * circumference / mapping.texture_size.x(),
                               (1.0f - t) * slant / mapping.texture_size.y());
      AddVertex(mesh, {r * c, r * s, h * t}, normal, uv + mapping.uv_offset);
    }
  }
  for (int j = 0; j < m; ++j)
    for (int k = 0; k < n; ++k) {
      const int a = j * (n + 1) + k, b = a + 1, c = b + n + 1, d = a + n + 1;
      if (!(j == 0 && rb == 0.0f)) mesh.triangles.emplace_back(a, b, c);
      if (!(j == m - 1 && rt == 0.0f)) mesh.triangles.emplace_back(a, c, d);
    }
  // Caps: concentric rings around a centre vertex.
  auto cap = [&](float r, float z, bool top) {
    if (r <= 0.0f) return;
    const int rings = Cells(r, mapping.max_edge);
    CheckCellCount(static_cast<long>(rings) * n);
    const Eigen::Vector3f normal(0, 0, top ? 1.0f : -1.0f);
    auto uv_of = [&](float x, float y) -> Eigen::Vector2f {
      return Eigen::Vector2f((x + r) / mapping.texture_size.x(),
                             (top ? r - y : y + r) / mapping.texture_size.y()) +
             mapping.uv_offset;
    };
    const int centre = AddVertex(mesh, {0, 0, z}, normal, uv_of(0, 0));
    const int first = static_cast<int>(mesh.positions.size());
    for (int i = 1; i <= rings; ++i)
      for (int k = 0; k < n; ++k) {
        const float ri = r * static_cast<float>(i) / rings;
        const float x = ri * cosines[static_cast<size_t>(k)], y = ri * sines[static_cast<size_t>(k)];
        AddVertex(mesh, {x, y, z}, normal, uv_of(x, y));
      }
    auto at = [&](int i, int k) { return first + (i - 1) * n + (k % n); };
    for (int k = 0; k < n; ++k) {
      if (top)
        mesh.triangles.emplace_back(centre, at(1, k), at(1, k + 1));
      else
        mesh.triangles.emplace_back(centre, at(1, k + 1), at(1, k));
      for (int i = 1; i < rings; ++i) {
        const int a = at(i, k), b = at(i, k + 1), c = at(i + 1, k + 1), d = at(i + 1, k);
        if (top) {
          mesh.triangles.emplace_back(a, d, c);
          mesh.triangles.emplace_back(a, c, b);
        } else {
          mesh.triangles.emplace_back(a, c, d);
          mesh.triangles.emplace_back(a, b, c);
        }
      }
    }
  };
  if (shape.cap_bottom) cap(rb, 0.0f, false);
  if (shape.cap_top) cap(rt, h, true);
  return mesh;
}

TriangleMesh MakeSphere(float radius, int segments, int rings, const MeshMapping& mapping) {
  mapping.Check();
  if (!(radius > 0.0f && std::isfinite(radius)))
    throw InputError("sphere radius = " + FormatNumber(radius) + ": must be > 0");
  if (segments < 3 || segments > 4096 || rings < 2 || rings > 4096)
    throw InputError("sphere segments = " + std::to_string(segments) + ", rings = " + std::to_string(rings) +
                     ": need segments in 3..4096 and rings in 2..4096");
  TriangleMesh mesh;
  for (int j = 0; j <= rings; ++j) {
    const double phi = 0.5 * kTwoPi * j / rings;
    for (int k = 0; k <= segments; ++k) {
      const double theta = kTwoPi * (k % segments) / segments;
      const Eigen::Vector3f n(static_cast<float>(std::sin(phi) * std::cos(theta)),
                              static_cast<float>(std::sin(phi) * std::sin(theta)),
                              static_cast<float>(std::cos(phi)));
      const Eigen::Vector2f uv(static_cast<float>(kTwoPi * k / segments) * radius / mapping.texture_size.x(),
                               static_cast<float>(phi) * radius / mapping.texture_size.y());
      AddVertex(mesh, radius * n, n.normalized(), uv + mapping.uv_offset);
    }
  }
  for (int j = 0; j < rings; ++j)
    for (int k = 0; k < segments; ++k) {
      // a, b on the lower ring (j + 1), c, d above them (j): counter-clockwise seen from outside.
      const int d = j * (segments + 1) + k, c = d + 1, a = d + segments + 1, b = a + 1;
      if (j != rings - 1) mesh.triangles.emplace_back(a, b, c);
      if (j != 0) mesh.triangles.emplace_back(a, c, d);
    }
  return mesh;
}

TriangleMesh MakeTube(const Eigen::Vector3f& a, const Eigen::Vector3f& b, float radius, int segments,
                      const MeshMapping& mapping) {
  const Eigen::Vector3f axis = b - a;
  if (!(axis.norm() > 0.0f) || !axis.allFinite()) throw InputError("tube end points must differ");
  CylinderShape shape;
  shape.radius_bottom = shape.radius_top = radius;
  shape.height = axis.norm();
  shape.segments = segments;
  TriangleMesh mesh = MakeCylinder(shape, mapping);
  const Eigen::Matrix3f rotation =
      Eigen::Quaternionf::FromTwoVectors(Eigen::Vector3f::UnitZ(), axis.normalized()).toRotationMatrix();
  mesh.Transform(rotation, a);
  return mesh;
}

Eigen::Matrix3f RotationZ(float angle) {
  return Eigen::AngleAxisf(angle, Eigen::Vector3f::UnitZ()).toRotationMatrix();
}

TriangleMesh Placed(TriangleMesh mesh, float yaw, const Eigen::Vector3f& translation) {
  mesh.Transform(RotationZ(yaw), translation);
  return mesh;
}

std::string MeshProblem(const TriangleMesh& mesh) {
  const size_t n = mesh.positions.size();
  if (mesh.normals.size() != n)
    return "normals: " + std::to_string(mesh.normals.size()) + " for " + std::to_string(n) + " positions";
  if (mesh.uvs.size() != n)
    return "uvs: " + std::to_string(mesh.uvs.size()) + " for " + std::to_string(n) + " positions";
  for (size_t i = 0; i < n; ++i) {
    if (!mesh.positions[i].allFinite() || !mesh.uvs[i].allFinite())
      return "vertex " + std::to_string(i) + " is not finite";
    if (!(std::abs(mesh.normals[i].norm() - 1.0f) < 1e-4f))
      return "normal " + std::to_string(i) + " is not unit";
  }
  for (size_t t = 0; t < mesh.triangles.size(); ++t)
    for (int k = 0; k < 3; ++k)
      if (mesh.triangles[t][k] < 0 || static_cast<size_t>(mesh.triangles[t][k]) >= n)
        return "triangle " + std::to_string(t) + " has index " + std::to_string(mesh.triangles[t][k]) +
               " out of range";
  return "";
}

}  // namespace doe::sim
