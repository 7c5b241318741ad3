#include "sim/render/make_renderer.h"

#include <algorithm>

#include "core/error.h"
#include "sim/render/embree_renderer.h"
#ifdef DOE_HAVE_OSMESA
#include "sim/render/osmesa_renderer.h"
#endif

namespace doe::sim {
namespace {

std::string Joined(const std::vector<std::string>& names) {
  std::string out;
  for (const std::string& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

bool Contains(const std::vector<std::string>& names, const std::string& name) {
  return std::find(names.begin(), names.end(), name) != names.end();
}

}  // namespace

std::vector<std::string> KnownRendererBackends() { return {"embree", "osmesa"}; }

std::vector<std::string> AvailableRendererBackends() {
#ifdef DOE_HAVE_OSMESA
  return {"embree", "osmesa"};
#else
  return {"embree"};
#endif
}

void CheckRendererBackend(const std::string& backend) {
  if (!Contains(KnownRendererBackends(), backend))
    throw InputError("render: unknown backend '" + backend + "' (known: " + Joined(KnownRendererBackends()) + ")");
  if (!Contains(AvailableRendererBackends(), backend))
    throw InputError("render: backend '" + backend + "' is not available in this build (available: " +
                     Joined(AvailableRendererBackends()) + ")");
}

std::unique_ptr<Renderer> MakeRenderer(const std::string& backend, const World& world, const RenderOptions& options) {
  CheckRendererBackend(backend);
#ifdef DOE_HAVE_OSMESA
  if (backend == "osmesa") return MakeOsmesaRenderer(world, options);
#endif
  return MakeEmbreeRenderer(world, options);
}

}  // namespace doe::sim
