#include "src/core/fixed_step.hpp"

#include <algorithm>
#include <stdexcept>

#include <Eigen/Geometry>

#include "src/core/arc_march.hpp"

namespace mbemu::core {
namespace {

TriangleMesh mesh_of(const std::shared_ptr<const HeightField>& field) {
  if (!field) throw std::invalid_argument("FixedStepBvhTracer: null height field");
  return TriangleMesh::from_height_field(*field);
}

double checked_step(double step_m) {
  if (!(step_m > 0.0)) throw std::invalid_argument("FixedStepBvhTracer: step_m must be > 0");
  return step_m;
}

}  // namespace

FixedStepBvhTracer::FixedStepBvhTracer(TriangleMesh mesh, double step_m)
    : mesh_(std::move(mesh)), bvh_(mesh_), step_m_(checked_step(step_m)) {}

FixedStepBvhTracer::FixedStepBvhTracer(std::shared_ptr<const HeightField> field, double step_m)
    : field_(std::move(field)), mesh_(mesh_of(field_)), bvh_(mesh_),
      step_m_(checked_step(step_m)) {
  holes_ = HoleMap(*field_);
}

std::unique_ptr<TraceScratch> FixedStepBvhTracer::make_scratch() const {
  return std::make_unique<FixedStepScratch>();
}

Hit FixedStepBvhTracer::march(const Ray& ray, BundledScratch& scratch) const noexcept {
  auto& sc = static_cast<FixedStepScratch&>(scratch);
  sc.steps = 0;
  sc.bvh_queries = 0;
  Hit hit;  // out_of_grid, NaN fields
  // How far the projection may go (grid, holes), and the depth below which nothing is hit.
  MarchLimits limits;
  if (!begin_march(mesh_, field_.get(), holes_, ray, limits, hit)) return hit;
  const double z_bottom_m = mesh_.bounds_hi().z();
  const Aabb& scene = bvh_.bounds();
  const double d_limit_m = step_m_;

  RayPoint pa;
  RayPoint pb;
  if (!ray.at_path_length(0.0, pa)) return hit;
  Eigen::Vector3d wa = ray.position(pa);
  double s_m = 0.0;
  while (true) {
    ++sc.steps;
    // Next position along the arc; a ray that turns within the step ends where it turns.
    double sb_m = 0.0;
    bool turns = false;
    if (!next_chord_end(ray, s_m, step_m_, sb_m, pb, turns)) {
      hit.status = HitStatus::turned;
      return hit;
    }
    const Eigen::Vector3d wb = ray.position(pb);

    // D_limit rule: far from the scene's box, move on without any test.
    if (scene.distance_m(wa) <= d_limit_m) {
      ++sc.bvh_queries;
      const Eigen::Vector3d chord = wb - wa;
      // From slightly behind the start to slightly past the end: a surface exactly at a shared
      // end point is found by one of the two chords.
      constexpr double kOverlap = 1e-9;
      BvhHit bh;
      if (bvh_.intersect(wa - kOverlap * chord, chord, 1.0 + 2.0 * kOverlap, bh)) {
        bh.t = std::clamp(bh.t - kOverlap, 0.0, 1.0);
        const Eigen::Vector3d p = wa + bh.t * chord;
        const Eigen::Vector3d& v0 = mesh_.vertex(bh.triangle, 0);
        const Eigen::Vector3d normal =
            (mesh_.vertex(bh.triangle, 1) - v0).cross(mesh_.vertex(bh.triangle, 2) - v0);
        if (field_ && chord.dot(normal) < 0.0) {  // under the seabed through a hole
          hit.status = status_beneath_terrain(field_.get(), p.x(), p.y());
          return hit;
        }
        const double h_hit_m = pa.h_m + bh.t * (pb.h_m - pa.h_m);
        if (!limits.inside(h_hit_m)) {  // past the grid's edge or over a hole before this hit
          hit.status = limits.status_at(h_hit_m);
          return hit;
        }
        hit.status = HitStatus::hit;
        hit.p_ned = p;
        hit.t_oneway_s = pa.t_s + bh.t * (pb.t_s - pa.t_s);
        hit.path_m = s_m + bh.t * (sb_m - s_m);
        // Between the step's ends (the baseline's coarse answer): the direction interpolated
        // and renormalised.
        const double sin_t = pa.theta.sin + bh.t * (pb.theta.sin - pa.theta.sin);
        const double cos_t = pa.theta.cos + bh.t * (pb.theta.cos - pa.theta.cos);
        const double inv_norm = 1.0 / std::sqrt(sin_t * sin_t + cos_t * cos_t);
        hit.theta = {sin_t * inv_norm, cos_t * inv_norm};
        hit.normal_ned = normal.normalized();
        return hit;
      }
    }
    if (turns) {
      hit.status = HitStatus::turned;
      return hit;
    }
    if (!limits.inside(pb.h_m)) {
      hit.status = limits.status_at(pb.h_m);
      return hit;
    }
    if (pb.depth_m > z_bottom_m) {
      hit.status = status_beneath_terrain(field_.get(), wb.x(), wb.y());
      return hit;
    }
    s_m = sb_m;
    pa = pb;
    wa = wb;
  }
}

}  // namespace mbemu::core
