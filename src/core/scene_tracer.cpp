#include "src/core/scene_tracer.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "src/core/hasrm.hpp"

namespace mbemu::core {
namespace {

std::shared_ptr<const Tracer> checked(std::shared_ptr<const Tracer> terrain) {
  if (!terrain) throw std::invalid_argument("SceneTracer: null terrain tracer");
  return terrain;
}

std::vector<SceneObject> checked(std::vector<SceneObject> objects) {
  for (const SceneObject& o : objects)
    if (!o.tracer) throw std::invalid_argument("SceneTracer: null object tracer");
  return objects;
}

std::vector<SceneObject> one_object(TriangleMesh mesh) {
  std::vector<SceneObject> v;
  if (!mesh.empty()) v.push_back({make_object_tracer(std::move(mesh)), 0, 0});
  return v;
}

/// `object` replaces `best` when it is a hit nearer along the ray; it is then tagged.
bool take_nearer(Hit& best, const Hit& object, const SceneObject& o) noexcept {
  if (!object.ok() || (best.ok() && !(object.path_m < best.path_m))) return false;
  best = object;
  best.object = o.id;
  best.surface_class = o.surface_class;
  return true;
}

}  // namespace

std::shared_ptr<const ObjectTracer> make_object_tracer(TriangleMesh mesh) {
  if (mesh.empty()) throw std::invalid_argument("make_object_tracer: empty mesh");
  return std::make_shared<const ObjectTracer>(std::move(mesh), kObjectStep_m);
}

SceneTracer::SceneTracer(std::shared_ptr<const Tracer> terrain, std::vector<SceneObject> objects)
    : terrain_(checked(std::move(terrain))), objects_(checked(std::move(objects))) {}

SceneTracer::SceneTracer(std::shared_ptr<const Tracer> terrain, TriangleMesh objects)
    : SceneTracer(std::move(terrain), one_object(std::move(objects))) {}

SceneTracer::SceneTracer(std::shared_ptr<const HeightField> field, TriangleMesh objects)
    : SceneTracer(std::make_shared<const HasrmTracer>(std::move(field)), std::move(objects)) {}

std::unique_ptr<TraceScratch> SceneTracer::make_scratch() const {
  auto s = std::make_unique<SceneScratch>();
  s->terrain = terrain_->make_scratch();
  for (const SceneObject& o : objects_) s->objects.push_back(o.tracer->make_scratch());
  return s;
}

bool SceneTracer::may_hit(const RayLaunch& ray, const Hit& best, const TriangleMesh& mesh) noexcept {
  if (mesh.empty()) return false;
  constexpr double kMargin_m = 1e-3;
  const Eigen::Vector3d& lo = mesh.bounds_lo();
  const Eigen::Vector3d& hi = mesh.bounds_hi();
  if (best.ok()) {
    // Check depth: a ray stops at its best hit; shallower than the object's top, it never got there.
    if (best.p_ned.z() < lo.z()) return false;
    // Check the box of the horizontal track from the origin to the best hit (no division).
    const double x0 = ray.p0_ned.x(), x1 = best.p_ned.x();
    const double y0 = ray.p0_ned.y(), y1 = best.p_ned.y();
    if (std::max(x0, x1) < lo.x() - kMargin_m || std::min(x0, x1) > hi.x() + kMargin_m ||
        std::max(y0, y1) < lo.y() - kMargin_m || std::min(y0, y1) > hi.y() + kMargin_m)
      return false;
  }
  // Check the horizontal projection against the object's north-east bounds, up to the best hit.
  const double h_dir = std::sqrt(ray.dir_ned.x() * ray.dir_ned.x() + ray.dir_ned.y() * ray.dir_ned.y());
  const double cos_az = h_dir > 1e-12 ? ray.dir_ned.x() / h_dir : 0.0;
  const double sin_az = h_dir > 1e-12 ? ray.dir_ned.y() / h_dir : 0.0;
  const HorizontalSpan span =
      horizontal_span_m(mesh, ray.p0_ned.x(), ray.p0_ned.y(), cos_az, sin_az);
  if (span.exit_m < span.enter_m) return false;
  if (!best.ok()) return true;
  const double dx = best.p_ned.x() - ray.p0_ned.x(), dy = best.p_ned.y() - ray.p0_ned.y();
  return span.enter_m <= std::sqrt(dx * dx + dy * dy) + kMargin_m;
}

Hit SceneTracer::trace(const RayLaunch& ray, const SvpLayers& svp,
                       TraceScratch& scratch) const noexcept {
  auto& sc = static_cast<SceneScratch&>(scratch);
  Hit best = terrain_->trace(ray, svp, *sc.terrain);
  sc.last_hit_object = false;
  sc.object_rays = 0;
  for (std::size_t i = 0; i < objects_.size(); ++i) {
    const SceneObject& o = objects_[i];
    if (!may_hit(ray, best, o.tracer->mesh())) continue;
    ++sc.object_rays;
    if (take_nearer(best, o.tracer->trace(ray, svp, *sc.objects[i]), o)) sc.last_hit_object = true;
  }
  return best;
}

void SceneTracer::trace_many(std::span<const RayLaunch> rays, const SvpLayers& svp,
                             std::span<Hit> hits, TraceScratch& scratch) const noexcept {
  auto& sc = static_cast<SceneScratch&>(scratch);
  const std::size_t n = std::min(rays.size(), hits.size());
  terrain_->trace_many(rays.first(n), svp, hits.first(n), *sc.terrain);
  sc.last_hit_object = false;
  sc.object_rays = 0;
  if (objects_.empty() || n == 0) return;
  bool buffered = true;
  try {
    if (sc.rays.size() < n) {
      sc.rays.resize(n);
      sc.index.resize(n);
      sc.object_hits.resize(n);
    }
  } catch (...) {  // out of memory: ray by ray, no buffer needed
    buffered = false;
  }
  for (std::size_t i = 0; i < objects_.size(); ++i) {
    const SceneObject& o = objects_[i];
    const TriangleMesh& mesh = o.tracer->mesh();
    if (!buffered) {
      for (std::size_t k = 0; k < n; ++k) {
        if (!may_hit(rays[k], hits[k], mesh)) continue;
        ++sc.object_rays;
        if (take_nearer(hits[k], o.tracer->trace(rays[k], svp, *sc.objects[i]), o))
          sc.last_hit_object = true;
      }
      continue;
    }
    // Gather the rays not culled, trace them together, keep the nearer hits.
    std::size_t m = 0;
    for (std::size_t k = 0; k < n; ++k) {
      if (!may_hit(rays[k], hits[k], mesh)) continue;
      sc.rays[m] = rays[k];
      sc.index[m] = static_cast<std::uint32_t>(k);
      ++m;
    }
    if (m == 0) continue;
    sc.object_rays += m;
    const std::span<Hit> object_hits(sc.object_hits.data(), m);
    o.tracer->trace_many(std::span<const RayLaunch>(sc.rays.data(), m), svp, object_hits,
                         *sc.objects[i]);
    for (std::size_t j = 0; j < m; ++j)
      if (take_nearer(hits[sc.index[j]], object_hits[j], o)) sc.last_hit_object = true;
  }
}

}  // namespace mbemu::core
