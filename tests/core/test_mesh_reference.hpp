#pragma once
// Tests only: a dense reference on the *triangulated* seabed, for terrains where the triangles
// and the bilinear surface differ (rough, seamount). The surface is evaluated by its own formula
// (two planes per cell, split along the (i,j)-(i+1,j+1) diagonal, as TriangleMesh documents),
// the ray by Ray::at_path_length (the engine's closed forms, tested on their own against the
// engine's independent reference), marched in 1 cm steps of arc from the depth of the shallowest
// node, the crossing found by bisection on the arc length. Status conventions as the engine's
// reference (tests/core/reference_tracer.hpp), holes included. Slow by design; thread safe.
// Sharing nothing with DASRM or the BVH caster (no KD-tree, no Moller-Trumbore, no BVH).

#include <algorithm>
#include <cmath>
#include <limits>

#include "src/core/height_field.hpp"
#include "src/core/hit.hpp"
#include "src/core/ray.hpp"
#include "src/core/svp_layers.hpp"
#include "src/core/tracer.hpp"

namespace mbemu::test {

/// Depth of the triangulated surface at (x, y); status hit, out_of_grid or hole.
inline double triangulated_depth(const core::HeightField& f, double x_m, double y_m,
                                 core::HitStatus& status) {
  const double u = (x_m - f.x0_m()) / f.cell_m();
  const double v = (y_m - f.y0_m()) / f.cell_m();
  const auto last_i = static_cast<double>(f.rows() - 1);
  const auto last_j = static_cast<double>(f.cols() - 1);
  if (!(u >= 0.0 && v >= 0.0 && u <= last_i && v <= last_j)) {
    status = core::HitStatus::out_of_grid;
    return 0.0;
  }
  const double fi = std::min(std::floor(u), last_i - 1.0);
  const double fj = std::min(std::floor(v), last_j - 1.0);
  const auto i = static_cast<std::size_t>(fi);
  const auto j = static_cast<std::size_t>(fj);
  const double z00 = f.node(i, j);
  const double z10 = f.node(i + 1, j);
  const double z01 = f.node(i, j + 1);
  const double z11 = f.node(i + 1, j + 1);
  if (std::isnan(z00) || std::isnan(z10) || std::isnan(z01) || std::isnan(z11)) {
    status = core::HitStatus::hole;
    return 0.0;
  }
  status = core::HitStatus::hit;
  const double a = u - fi;  // north fraction
  const double b = v - fj;  // east fraction
  return a >= b ? z00 + a * (z10 - z00) + b * (z11 - z10) : z00 + b * (z01 - z00) + a * (z11 - z01);
}

/// Reference hit on the triangulated surface (1 cm steps + bisection to 1e-9 m of arc).
inline core::Hit triangulated_reference(const core::HeightField& f, const core::SvpLayers& svp,
                                        const core::RayLaunch& launch, double step_m = 0.01) {
  core::Hit hit;
  core::Ray ray;
  if (!ray.init(svp, launch.p0_ned, launch.dir_ned)) return hit;
  double shallowest = std::numeric_limits<double>::infinity();
  for (float z : f.nodes())
    if (!std::isnan(z)) shallowest = std::min(shallowest, static_cast<double>(z));
  // Unknown seabed in a hole cell starts at the shallowest valid node (none valid: at once).
  const double hole_top = std::isinf(shallowest) ? -shallowest : shallowest;
  core::RayPoint pt;
  // The surface's status and depth under the current point pt; a hole cell above the hole top
  // is open water (no seabed there).
  auto status_at = [&](double& ground) {
    core::HitStatus st = core::HitStatus::hit;
    const Eigen::Vector3d p = ray.position(pt);
    ground = triangulated_depth(f, p.x(), p.y(), st);
    if (st == core::HitStatus::hole && p.z() < hole_top) {
      ground = std::numeric_limits<double>::infinity();
      return core::HitStatus::hit;
    }
    return st;
  };
  // Above the shallowest node no hit is possible: check only the projection's statuses there
  // (every 0.5 m of arc; cells are metres wide).
  double s = 0.0;
  double s_top = 0.0;
  if (shallowest > launch.p0_ned.z()) {
    if (!ray.at_depth(shallowest, pt)) {
      // The ray turns above every node: no hit is possible, but it may leave the grid (or
      // reach a hole at or below its top) before it turns. Walk its projection to the turn
      // (every 0.5 m of arc, at most the grid's diagonal twice over).
      const double bound_m =
          2.0 * f.cell_m() * static_cast<double>(f.rows() + f.cols()) + 1.0;
      for (double s_walk = 0.0; s_walk < bound_m && ray.at_path_length(s_walk, pt); s_walk += 0.5) {
        double g = 0.0;
        const core::HitStatus st = status_at(g);
        if (st != core::HitStatus::hit) {
          hit.status = st;
          return hit;
        }
      }
      hit.status = core::HitStatus::turned;
      return hit;
    }
    s_top = std::max(0.0, pt.path_m - 0.05);
  }
  for (; s < s_top; s += 0.5) {
    if (!ray.at_path_length(s, pt)) break;
    double g = 0.0;
    const core::HitStatus st = status_at(g);
    if (st != core::HitStatus::hit) {
      hit.status = st;
      return hit;
    }
  }
  s = s_top;
  double prev = s;
  for (int k = 0; k < 100'000'000; ++k) {
    if (!ray.at_path_length(s, pt)) {
      hit.status = core::HitStatus::turned;
      return hit;
    }
    double g = 0.0;
    const core::HitStatus st = status_at(g);
    double hi = s;
    if (st != core::HitStatus::hit) {
      // The step ends over a hole or off the grid: find where the projection got there; a
      // crossing just before that boundary (within this step) is still a hit.
      double ok = prev;
      double bad = s;
      while (bad - ok > 1e-9) {
        const double mid = 0.5 * (ok + bad);
        if (!ray.at_path_length(mid, pt)) break;
        double gm = 0.0;
        if (status_at(gm) == core::HitStatus::hit)
          ok = mid;
        else
          bad = mid;
      }
      double g_ok = 0.0;
      if (!ray.at_path_length(ok, pt) || status_at(g_ok) != core::HitStatus::hit ||
          pt.depth_m < g_ok) {
        hit.status = st;
        return hit;
      }
      hi = ok;  // the ray is already below the surface at the boundary: the crossing is before it
    }
    if (st != core::HitStatus::hit || pt.depth_m >= g) {
      double lo = prev;
      while (hi - lo > 1e-9) {
        const double mid = 0.5 * (lo + hi);
        if (!ray.at_path_length(mid, pt)) break;
        double gm = 0.0;
        const core::HitStatus sm = status_at(gm);
        if (sm == core::HitStatus::hit && pt.depth_m < gm)
          lo = mid;
        else
          hi = mid;
      }
      (void)ray.at_path_length(0.5 * (lo + hi), pt);
      hit.status = core::HitStatus::hit;
      hit.p_ned = ray.position(pt);
      hit.t_oneway_s = pt.t_s;
      hit.path_m = pt.path_m;
      hit.theta = pt.theta;
      return hit;
    }
    prev = s;
    s += step_m;
  }
  return hit;
}

}  // namespace mbemu::test
