// The Embree 3 ray-casting backend: one primary ray per pixel (s x s for colour with supersampling),
// traced in 4x4 packets (rtcIntersect16) over 16x16-pixel tiles in parallel with TBB. Colour is the
// albedo texture (trilinear mip-mapped, footprint from distance and incidence) under Lambert shading
// with ambient, directional and point lights, optionally with hard shadows. Objects flagged dynamic
// sit in a scene flagged DYNAMIC and are refit, not rebuilt, when they move.
#pragma once

#include <memory>

#include "sim/render/renderer.h"

namespace doe::sim {

// Throws InputError if the world is empty or has a surface without a texture.
std::unique_ptr<Renderer> MakeEmbreeRenderer(const World& world, const RenderOptions& options = {});

}  // namespace doe::sim
