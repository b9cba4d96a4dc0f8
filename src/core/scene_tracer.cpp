#include "src/core/scene_tracer.hpp"

#include <algorithm>
#include <stdexcept>

#include "src/core/hasrm.hpp"

namespace mbemu::core {
namespace {

std::shared_ptr<const Tracer> checked(std::shared_ptr<const Tracer> terrain) {
  if (!terrain) throw std::invalid_argument("SceneTracer: null terrain tracer");
  return terrain;
}

DasrmOptions object_options() {
  DasrmOptions o;
  o.start_at_top = true;  // objects are small and deep: skip the water column above them
  return o;
}

}  // namespace

SceneTracer::SceneTracer(std::shared_ptr<const Tracer> terrain, TriangleMesh objects)
    : terrain_(checked(std::move(terrain))), objects_(std::move(objects), object_options()) {}

SceneTracer::SceneTracer(std::shared_ptr<const HeightField> field, TriangleMesh objects)
    : SceneTracer(std::make_shared<const HasrmTracer>(std::move(field)), std::move(objects)) {}

std::unique_ptr<TraceScratch> SceneTracer::make_scratch() const {
  auto s = std::make_unique<SceneScratch>();
  s->terrain = terrain_->make_scratch();
  s->objects = objects_.make_scratch();
  return s;
}

Hit SceneTracer::nearer(const Hit& ground, const Hit& object, bool& from_object) noexcept {
  from_object = object.ok() && (!ground.ok() || object.path_m < ground.path_m);
  return from_object ? object : ground;
}

Hit SceneTracer::trace(const RayLaunch& ray, const SvpLayers& svp,
                       TraceScratch& scratch) const noexcept {
  auto& sc = static_cast<SceneScratch&>(scratch);
  const Hit ground = terrain_->trace(ray, svp, *sc.terrain);
  sc.last_hit_object = false;
  if (objects_.mesh().empty()) return ground;
  return nearer(ground, objects_.trace(ray, svp, *sc.objects), sc.last_hit_object);
}

void SceneTracer::trace_many(std::span<const RayLaunch> rays, const SvpLayers& svp,
                             std::span<Hit> hits, TraceScratch& scratch) const noexcept {
  auto& sc = static_cast<SceneScratch&>(scratch);
  const std::size_t n = std::min(rays.size(), hits.size());
  terrain_->trace_many(rays.first(n), svp, hits.first(n), *sc.terrain);
  sc.last_hit_object = false;
  if (objects_.mesh().empty() || n == 0) return;
  try {
    if (sc.object_hits.size() < n) sc.object_hits.resize(n);
  } catch (...) {  // out of memory: ray by ray, no buffer needed
    for (std::size_t k = 0; k < n; ++k)
      hits[k] = nearer(hits[k], objects_.trace(rays[k], svp, *sc.objects), sc.last_hit_object);
    return;
  }
  const std::span<Hit> object_hits(sc.object_hits.data(), n);
  objects_.trace_many(rays.first(n), svp, object_hits, *sc.objects);
  for (std::size_t k = 0; k < n; ++k) hits[k] = nearer(hits[k], object_hits[k], sc.last_hit_object);
}

}  // namespace mbemu::core
