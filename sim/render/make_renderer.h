// Chooses a renderer backend by name ("embree", "osmesa"): the one place that knows which backends
// exist and which of them this build has (OSMesa is left out when it was not found at configure time).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "sim/render/renderer.h"

namespace doe::sim {

// Every backend a scene may name, whether or not this build has it.
std::vector<std::string> KnownRendererBackends();
// The backends compiled into this build.
std::vector<std::string> AvailableRendererBackends();
// Throws InputError naming the known or available backends if `backend` cannot be made here.
void CheckRendererBackend(const std::string& backend);
// The named backend's renderer (InputError as CheckRendererBackend, or from the backend itself).
std::unique_ptr<Renderer> MakeRenderer(const std::string& backend, const World& world,
                                       const RenderOptions& options = {});

}  // namespace doe::sim
