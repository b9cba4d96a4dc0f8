#include "src/core/dasrm.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <Eigen/Geometry>

#include "src/core/arc_march.hpp"
#include "src/core/moller_trumbore.hpp"

namespace mbemu::core {
namespace {

constexpr double kMaxNearChord_m = 10.0;
constexpr double kChordOverlap = 1e-9;  // fraction of a chord

TriangleMesh mesh_of(const std::shared_ptr<const HeightField>& field) {
  if (!field) throw std::invalid_argument("DasrmTracer: null height field");
  return TriangleMesh::from_height_field(*field);
}

}  // namespace

DasrmTracer::DasrmTracer(TriangleMesh mesh, DasrmOptions options)
    : mesh_(std::move(mesh)), kd_(mesh_.vertices()), options_(options) {
  init();
}

DasrmTracer::DasrmTracer(std::shared_ptr<const HeightField> field, DasrmOptions options)
    : field_(std::move(field)),
      mesh_(mesh_of(field_)),
      kd_(mesh_.vertices()),
      options_(options) {
  holes_ = HoleMap(*field_);
  init();
}

void DasrmTracer::init() {
  d_limit_m_ = mesh_.longest_edge_m();
  cover_m_ = mesh_.cover_radius_m();
  chord_m_ = options_.near_chord_m > 0.0 ? options_.near_chord_m
                                         : std::min(0.5 * d_limit_m_, kMaxNearChord_m);
  if (!(chord_m_ > 0.0)) chord_m_ = kMaxNearChord_m;  // a mesh of points only (no edges)
  // A lower bound of the true nearest distance from the approximate one (with a margin for the
  // float factor nanoflann uses).
  kd_shrink_ = options_.kd_eps > 0.0 ? (1.0 - 1e-6) / std::sqrt(1.0 + options_.kd_eps) : 1.0;
}

std::unique_ptr<TraceScratch> DasrmTracer::make_scratch() const {
  auto s = std::make_unique<DasrmScratch>();
  s->vertices.reserve(64);
  s->triangles.reserve(256);
  return s;
}

Hit DasrmTracer::march(const Ray& ray, BundledScratch& scratch) const noexcept {
  auto& sc = static_cast<DasrmScratch&>(scratch);
  sc.iterations = 0;
  sc.triangle_tests = 0;
  Hit hit;  // out_of_grid, NaN fields
  // How far the projection may go (grid, holes), and the depth below which nothing is hit.
  MarchLimits limits;
  if (!begin_march(mesh_, field_.get(), holes_, ray, limits, hit)) return hit;
  const double z_bottom_m = mesh_.bounds_hi().z();

  double s_m = 0.0;
  // Objects: start 1 m above the shallowest vertex (never on a surface itself).
  const double top_z_m = mesh_.bounds_lo().z() - 1.0;
  if (options_.start_at_top && top_z_m > ray.origin_ned().z()) {
    RayPoint top;
    if (!ray.at_depth(top_z_m, top)) {
      hit.status = HitStatus::turned;
      return hit;
    }
    s_m = top.path_m;
  }

  RayPoint pa;
  RayPoint pb;
  for (int iter = 0; iter < options_.max_iterations; ++iter) {
    sc.iterations = iter + 1;
    if (!ray.at_path_length(s_m, pa)) {
      hit.status = HitStatus::turned;
      return hit;
    }
    if (!limits.inside(pa.h_m)) {
      hit.status = limits.status_at(pa.h_m);
      return hit;
    }
    const Eigen::Vector3d wa = ray.position(pa);
    if (pa.depth_m > z_bottom_m) {
      hit.status = status_beneath_terrain(field_.get(), wa.x(), wa.y());
      return hit;
    }

    // Far phase: the ball of radius D_near - r_cover around wa holds no surface. D_near comes
    // from an approximate search that is proved never to overstate it by more than its factor
    // (far from the seabed an exact search visits thousands of vertices at similar distances).
    const KdTree3::Nearest nearest = kd_.nearest(wa, options_.kd_eps);
    const double d_near_m = nearest.distance_m * kd_shrink_;
    if (d_near_m > d_limit_m_) {
      s_m += d_near_m - cover_m_;
      continue;
    }

    // Near phase: one chord, tested against every triangle that could meet it.
    double sb_m = 0.0;
    bool turns = false;
    if (!next_chord_end(ray, s_m, chord_m_, sb_m, pb, turns)) {
      hit.status = HitStatus::turned;
      return hit;
    }
    const Eigen::Vector3d wb = ray.position(pb);
    const Eigen::Vector3d chord = wb - wa;
    kd_.within(0.5 * (wa + wb), 0.5 * chord.norm() + cover_m_, sc.vertices);
    sc.triangles.clear();
    for (std::uint32_t v : sc.vertices) {
      const auto ring = mesh_.triangles_of_vertex(v);
      sc.triangles.insert(sc.triangles.end(), ring.begin(), ring.end());
    }
    std::sort(sc.triangles.begin(), sc.triangles.end());
    sc.triangles.erase(std::unique(sc.triangles.begin(), sc.triangles.end()), sc.triangles.end());

    // The chord is tested from slightly behind its start to slightly past its end, so that a
    // surface exactly at a shared end point is found by one of the two chords.
    const Eigen::Vector3d origin = wa - kChordOverlap * chord;
    double best_f = 2.0;
    std::uint32_t best_tri = 0;
    for (std::uint32_t t : sc.triangles) {
      TriangleHit th;
      ++sc.triangle_tests;
      if (moller_trumbore(origin, chord, mesh_.vertex(t, 0), mesh_.vertex(t, 1),
                          mesh_.vertex(t, 2), std::min(best_f, 1.0 + 2.0 * kChordOverlap), th) &&
          th.t < best_f) {
        best_f = th.t;
        best_tri = t;
      }
    }
    best_f = std::clamp(best_f - kChordOverlap, 0.0, best_f);

    if (best_f <= 1.0) {
      const Eigen::Vector3d& v0 = mesh_.vertex(best_tri, 0);
      const Eigen::Vector3d normal =
          (mesh_.vertex(best_tri, 1) - v0).cross(mesh_.vertex(best_tri, 2) - v0);
      // A terrain triangle met from below: the ray got under the seabed through a hole.
      if (field_ && chord.dot(normal) < 0.0) {
        const Eigen::Vector3d p = wa + best_f * chord;
        hit.status = status_beneath_terrain(field_.get(), p.x(), p.y());
        return hit;
      }
      // Refine on the arc: regula falsi (Illinois) on the signed distance to the plane.
      RayPoint ph;
      refine_on_arc(ray, v0, normal, s_m, wa, sb_m, wb, pb, best_f, ph);
      if (!limits.inside(ph.h_m)) {  // past the grid's edge or over a hole before this hit
        hit.status = limits.status_at(ph.h_m);
        return hit;
      }
      hit.status = HitStatus::hit;
      hit.p_ned = ray.position(ph);
      hit.t_oneway_s = ph.t_s;
      hit.path_m = ph.path_m;
      hit.theta = ph.theta;
      hit.normal_ned = normal.normalized();
      return hit;
    }
    if (turns) {
      hit.status = HitStatus::turned;
      return hit;
    }
    s_m = sb_m;
  }
  return hit;  // out_of_grid: iteration bound reached
}

}  // namespace mbemu::core
