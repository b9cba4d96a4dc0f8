#pragma once
// Small helpers shared by the mesh-based marching tracers (DASRM, fixed-step BVH) on top of Ray.
// Pure functions: noexcept, no allocation, thread safe for distinct rays.

#include <algorithm>
#include <cmath>
#include <limits>

#include "src/core/hit.hpp"
#include "src/core/hole_map.hpp"
#include "src/core/ray.hpp"
#include "src/core/triangle_mesh.hpp"

namespace mbemu::core {

/// For a ray that reaches arc length s_ok but not s_bad (it turns in between): the largest arc
/// length it still reaches, by bisection to within 1 mm; s_ok where the interval is shorter.
[[nodiscard]] inline double last_reachable_path_m(const Ray& ray, double s_ok,
                                                  double s_bad) noexcept {
  RayPoint probe;
  for (int i = 0; i < 60 && s_bad - s_ok > 1e-3; ++i) {
    const double mid = 0.5 * (s_ok + s_bad);
    if (ray.at_path_length(mid, probe))
      s_ok = mid;
    else
      s_bad = mid;
  }
  return s_ok;
}

/// The end of the next chord along the arc from path s_m: the point pb at sb_m = s_m + step_m
/// or, where the ray turns within that step, at the last path it still reaches (turns = true).
/// False when it cannot advance at all: the trace ends as `turned`.
[[nodiscard]] inline bool next_chord_end(const Ray& ray, double s_m, double step_m, double& sb_m,
                                         RayPoint& pb, bool& turns) noexcept {
  sb_m = s_m + step_m;
  turns = false;
  if (ray.at_path_length(sb_m, pb)) return true;
  turns = true;
  sb_m = last_reachable_path_m(ray, s_m, sb_m);
  return sb_m > s_m && ray.at_path_length(sb_m, pb);
}

/// How far (horizontal distance from the ray's start, m) a ray's projection may go before it
/// leaves the scene (out_of_grid) or meets a no-data cell at or below the hole top (hole).
struct MarchLimits {
  double h_exit_m = -1.0;                                      ///< < 0: never over the scene
  double h_hole_m = std::numeric_limits<double>::infinity();   ///< first hole cell

  /// hit while h_m is before both limits (the hole cell starts at h_hole_m, the grid ends at
  /// h_exit_m), else the status of the first limit crossed.
  [[nodiscard]] HitStatus status_at(double h_m) const noexcept {
    if (h_m <= h_exit_m && h_m < h_hole_m) return HitStatus::hit;
    return h_hole_m <= h_exit_m ? HitStatus::hole : HitStatus::out_of_grid;
  }
  [[nodiscard]] bool inside(double h_m) const noexcept { return status_at(h_m) == HitStatus::hit; }
};

/// Limits of an initialised ray over a mesh; with a hole map (a terrain from a height field),
/// the grid's extent and the first hole cell the ray is in at or below the hole top, as the
/// engine's conventions say.
[[nodiscard]] inline MarchLimits march_limits(const TriangleMesh& mesh, const HoleMap* holes,
                                              const Ray& ray) noexcept {
  const Eigen::Vector3d& o = ray.origin_ned();
  MarchLimits m;
  if (holes == nullptr) {
    m.h_exit_m = horizontal_exit_m(mesh, o.x(), o.y(), ray.cos_azimuth(), ray.sin_azimuth());
    return m;
  }
  m.h_exit_m = holes->grid_exit_m(o.x(), o.y(), ray.cos_azimuth(), ray.sin_azimuth());
  if (m.h_exit_m < 0.0 || !holes->any()) return m;
  // A hole cell counts only where the ray is at or below the hole top. The ray's depth grows
  // with h up to its turning depth (beyond it the trace ends as turned), so that is h >= h_top.
  const double h_top = ray.h_at_depth(holes->hole_top_m());
  if (!(h_top <= m.h_exit_m)) return m;  // never that deep over the grid (or it turns first)
  const double c = ray.cos_azimuth();
  const double s = ray.sin_azimuth();
  const double h_rest = holes->first_hole_m(o.x() + h_top * c, o.y() + h_top * s, c, s,
                                            m.h_exit_m - h_top);
  m.h_hole_m = h_top + h_rest;
  return m;
}

/// The engine's convention for a ray that starts at or below the seabed: a hit at its start
/// (t = 0, path 0). True (and hit filled in) in that case.
[[nodiscard]] inline bool start_below_seabed(const HeightField& field, const Ray& ray,
                                             Hit& hit) noexcept {
  const Eigen::Vector3d& o = ray.origin_ned();
  const double z = triangulated_depth_m(field, o.x(), o.y());
  RayPoint start;
  if (!(o.z() >= z) || !ray.at_path_length(0.0, start)) return false;
  hit.status = HitStatus::hit;
  hit.p_ned = o;
  hit.t_oneway_s = 0.0;
  hit.path_m = 0.0;
  hit.theta = start.theta;
  return true;
}

/// The start shared by the marching baselines (DASRM, fixed step): the march limits of an
/// initialised ray. False when the trace is already decided: `hit` then holds the answer (no
/// launch, off the grid, in a hole at the start, or starting at or below the seabed).
[[nodiscard]] inline bool begin_march(const TriangleMesh& mesh, const HeightField* field,
                                      const HoleMap& holes, const Ray& ray, MarchLimits& limits,
                                      Hit& hit) noexcept {
  if (mesh.empty() || !ray.valid()) return false;
  limits = march_limits(mesh, field ? &holes : nullptr, ray);
  if (limits.h_exit_m < 0.0) return false;
  if (limits.status_at(0.0) != HitStatus::hit) {
    hit.status = limits.status_at(0.0);
    return false;
  }
  return !(field && start_below_seabed(*field, ray, hit));
}

/// Refines a chord hit on the exact arc: the chord from arc length s_a (point wa) to s_b (point
/// wb) meets a plane (point v0, normal `normal`, any length) at chord fraction f_chord. Regula
/// falsi (Illinois) on the signed distance to the plane, to 1e-7 m or 1e-7 m of arc, where the
/// chord's ends lie on opposite sides; else (the plane met in the chords' overlap) the point at
/// f_chord along the arc, or pb (the chord's end) if the ray does not reach it. out receives the
/// point on the arc.
inline void refine_on_arc(const Ray& ray, const Eigen::Vector3d& v0, const Eigen::Vector3d& normal,
                          double s_a, const Eigen::Vector3d& wa, double s_b,
                          const Eigen::Vector3d& wb, const RayPoint& pb, double f_chord,
                          RayPoint& out) noexcept {
  const double inv_norm = 1.0 / normal.norm();
  auto plane_m = [&](const Eigen::Vector3d& p) { return normal.dot(p - v0) * inv_norm; };
  double lo_s = s_a;
  double hi_s = s_b;
  double lo_d = plane_m(wa);
  double hi_d = plane_m(wb);
  double s_hit = s_a + f_chord * (s_b - s_a);
  if (lo_d * hi_d < 0.0) {
    int side = 0;
    for (int k = 0; k < 40; ++k) {
      s_hit = hi_s - hi_d * (hi_s - lo_s) / (hi_d - lo_d);
      if (!ray.at_path_length(s_hit, out)) break;
      const double d = plane_m(ray.position(out));
      if (std::abs(d) < 1e-7 || hi_s - lo_s < 1e-7) break;
      if ((d < 0.0) == (lo_d < 0.0)) {
        lo_s = s_hit;
        lo_d = d;
        if (side == -1) hi_d *= 0.5;
        side = -1;
      } else {
        hi_s = s_hit;
        hi_d = d;
        if (side == 1) lo_d *= 0.5;
        side = 1;
      }
    }
  }
  if (!ray.at_path_length(s_hit, out)) {
    s_hit = s_a + f_chord * (s_b - s_a);
    if (!ray.at_path_length(s_hit, out)) out = pb;
  }
}

}  // namespace mbemu::core
