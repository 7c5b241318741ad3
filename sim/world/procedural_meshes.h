// Builders of simple textured meshes: quads, boxes, inward-facing rooms, cylinders (frusta),
// spheres and tubes between two points. Every mesh has unit per-vertex normals and per-vertex uvs,
// counter-clockwise triangles seen from the front (the side the normals point to).
//
// Texture mapping: on each flat face, u runs to the right and v downwards as the face is seen from
// the front (so images appear upright on walls and side faces; on a top face the image's top edge is
// the face's +y edge), measured in metres from the face's top-left corner and divided by
// MeshMapping::texture_size (the world size one texture repeat covers), plus MeshMapping::uv_offset.
// Large faces are tessellated into a regular grid of cells no longer than MeshMapping::max_edge.
#pragma once

#include <string>

#include <Eigen/Core>

#include "sim/world/mesh.h"

namespace doe::sim {

// How a builder maps the texture and tessellates.
struct MeshMapping {
  Eigen::Vector2f texture_size{1.0f, 1.0f};  // world size (m) one texture repeat covers along u and v (> 0)
  Eigen::Vector2f uv_offset{0.0f, 0.0f};     // added to every uv (selects a part of an atlas)
  float max_edge = 0.0f;                     // longest grid cell edge on flat faces (m); 0 = no tessellation
  // Throws InputError naming the bad field and its value.
  void Check() const;
};

// A mapping where one texture repeat covers `size` metres in both directions.
MeshMapping TiledMapping(float size, float max_edge = 0.0f);

// A rectangle spanned by `right` and `up` from its bottom-left corner `origin`, facing right x up.
// The point origin + s right + t up (s, t in [0, 1]) gets
// uv = (s |right| / texture_size.x, (1 - t) |up| / texture_size.y) + uv_offset.
// Throws InputError when right or up is zero or they are parallel.
TriangleMesh MakeQuad(const Eigen::Vector3f& origin, const Eigen::Vector3f& right, const Eigen::Vector3f& up,
                      const MeshMapping& mapping = {});

// Faces of an axis-aligned box, as bits.
enum BoxFace : unsigned {
  kBoxXMin = 1u,
  kBoxXMax = 2u,
  kBoxYMin = 4u,
  kBoxYMax = 8u,
  kBoxZMin = 16u,
  kBoxZMax = 32u,
  kBoxAllFaces = 63u,
};

// An axis-aligned box between `min` and `max` (each extent > 0, else InputError), outward facing;
// only the faces in `faces` (BoxFace bits). Each face has its own vertices (sharp edges).
TriangleMesh MakeBox(const Eigen::Vector3f& min, const Eigen::Vector3f& max, const MeshMapping& mapping = {},
                     unsigned faces = kBoxAllFaces);

// The inside of a room, each part facing into the room: north = the y = max wall, east = x = max.
struct RoomMeshes {
  TriangleMesh floor;       // z = min.z, normal +z
  TriangleMesh ceiling;     // z = max.z, normal -z
  TriangleMesh wall_north;  // y = max.y, normal -y
  TriangleMesh wall_south;  // y = min.y, normal +y
  TriangleMesh wall_east;   // x = max.x, normal -x
  TriangleMesh wall_west;   // x = min.x, normal +x
};

// A room between `min` and `max`; walls are mapped upright as seen from inside, their v = 0 at the
// ceiling. Each wall reaches `overlap` metres (>= 0) past the room's corners, floor and ceiling,
// hidden behind the neighbouring parts, so that no ray slips through a crack along an edge.
RoomMeshes MakeRoom(const Eigen::Vector3f& min, const Eigen::Vector3f& max, const MeshMapping& floor,
                    const MeshMapping& walls, const MeshMapping& ceiling, float overlap = 0.0f);

// A capped cylinder or frustum standing on z = 0 around the z axis.
struct CylinderShape {
  float radius_bottom = 0.5f;  // radius at z = 0 (m, >= 0; both radii 0 is an error)
  float radius_top = 0.5f;     // radius at z = height (m, >= 0)
  float height = 1.0f;         // (m, > 0)
  int segments = 24;           // around the axis (3..4096)
  bool cap_bottom = true;      // closes z = 0 (skipped when its radius is 0)
  bool cap_top = true;         // closes z = height (skipped when its radius is 0)
  // Throws InputError naming the bad field and its value.
  void Check() const;
};

// The side is smooth-shaded (normals perpendicular to the slanted side), the caps flat. Side uvs:
// u = arc length at the mean radius, v = distance down from the top; caps are mapped from above
// (top) or below (bottom). max_edge sets the rings along the height and across the caps.
TriangleMesh MakeCylinder(const CylinderShape& shape, const MeshMapping& mapping = {});

// A sphere around the origin: `segments` around z (>= 3), `rings` from pole to pole (>= 2).
// u = arc length along the equator, v = arc length from the north pole (divided by the texture size).
TriangleMesh MakeSphere(float radius, int segments, int rings, const MeshMapping& mapping = {});

// A capped cylinder of `radius` from point a to point b (a tube, a leg, a rod).
TriangleMesh MakeTube(const Eigen::Vector3f& a, const Eigen::Vector3f& b, float radius, int segments,
                      const MeshMapping& mapping = {});

// The mesh moved by a rotation about z (radians, counter-clockwise seen from above) and a translation.
TriangleMesh Placed(TriangleMesh mesh, float yaw, const Eigen::Vector3f& translation);

// Rotation about z by `angle` radians.
Eigen::Matrix3f RotationZ(float angle);

// Checks that a mesh is well formed: normals and uvs sized like positions, unit finite normals,
// triangle indices in range. Returns an empty string if so, else what is wrong (for DOE_CHECK and tests).
std::string MeshProblem(const TriangleMesh& mesh);

}  // namespace doe::sim
