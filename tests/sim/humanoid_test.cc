#include "sim/humanoid.h"

#include <gtest/gtest.h>

#include <map>

namespace doe::sim {
namespace {

TEST(Humanoid, Basic) {
  const SkinnedMesh m = MakeProceduralHumanoid({});
  ASSERT_NO_THROW(m.Check());
  std::printf("tris %zu verts %zu tex %dx%d\n", m.bind.triangle_count(), m.bind.vertex_count(), m.texture->width(),
              m.texture->height());
}

}  // namespace
}  // namespace doe::sim
