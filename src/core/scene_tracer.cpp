#include "src/core/scene_tracer.hpp"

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

Hit SceneTracer::trace(const RayLaunch& ray, const SvpLayers& svp,
                       TraceScratch& scratch) const noexcept {
  auto& sc = static_cast<SceneScratch&>(scratch);
  const Hit ground = terrain_->trace(ray, svp, *sc.terrain);
  sc.last_hit_object = false;
  if (objects_.mesh().empty()) return ground;
  const Hit object = objects_.trace(ray, svp, *sc.objects);
  // Nearest along the ray wins.
  if (object.ok() && (!ground.ok() || object.path_m < ground.path_m)) {
    sc.last_hit_object = true;
    return object;
  }
  return ground;
}

}  // namespace mbemu::core
