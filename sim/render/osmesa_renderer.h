// The OSMesa backend: the same World, camera and shading as the Embree backend, rasterised by Mesa's
// llvmpipe through an off-screen OpenGL 4.5 core context. Every surface lives in GPU buffers (world
// frame, uploaded once; dynamic surfaces are updated per frame with glBufferSubData). One pass writes
// colour (Lambert + ambient + lights, trilinear mip-mapped albedo with Embree's footprint rule),
// metric z-depth (float target), instance ids (integer target), world-space displacement from the
// previous vertex positions (float target) and, optionally, camera-frame normals.
// Limitations: no shadows (InputError if asked) and no lens distortion (InputError at Render).
// Thread count: llvmpipe reads LP_NUM_THREADS once per process, when the first context is made; it is
// set from RenderOptions::threads (or TBB's allowed parallelism) unless the environment has it.
#pragma once

#include <memory>

#include "sim/render/renderer.h"

namespace doe::sim {

// Throws InputError if the world is empty, has a surface without a texture, more lights than the
// shader takes, if options ask for shadows, or if no OpenGL 4.5 core context can be created.
std::unique_ptr<Renderer> MakeOsmesaRenderer(const World& world, const RenderOptions& options = {});

}  // namespace doe::sim
