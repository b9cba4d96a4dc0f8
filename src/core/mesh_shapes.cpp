#include "src/core/mesh_shapes.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <map>
#include <numbers>
#include <stdexcept>
#include <utility>
#include <vector>

#include <Eigen/LU>

namespace mbemu::core {

TriangleMesh box_mesh(double length_m, double width_m, double height_m) {
  if (!(length_m > 0.0) || !(width_m > 0.0) || !(height_m > 0.0))
    throw std::invalid_argument("box_mesh: length_m, width_m and height_m must be > 0");
  std::vector<Eigen::Vector3d> v;
  for (double z : {-height_m, 0.0}) {
    for (const auto& [sa, sb] : {std::pair{-0.5, -0.5}, {0.5, -0.5}, {0.5, 0.5}, {-0.5, 0.5}})
      v.emplace_back(sa * length_m, sb * width_m, z);
  }
  // 0..3 top ring, 4..7 bottom ring (same order). z is down: the top's outward normal is -z.
  std::vector<TriangleIndices> t = {
      {0, 2, 1}, {0, 3, 2},                                            // top
      {4, 5, 6}, {4, 6, 7},                                            // bottom
      {0, 1, 5}, {0, 5, 4}, {1, 2, 6}, {1, 6, 5},                      // sides
      {2, 3, 7}, {2, 7, 6}, {3, 0, 4}, {3, 4, 7}};
  return TriangleMesh(std::move(v), std::move(t));
}

TriangleMesh sphere_mesh(double radius_m, int subdivisions) {
  if (!(radius_m > 0.0) || subdivisions < 0 || subdivisions > 6)
    throw std::invalid_argument("sphere_mesh: radius_m must be > 0 and subdivisions in 0..6");
  // Icosahedron.
  const double g = (1.0 + std::sqrt(5.0)) / 2.0;
  std::vector<Eigen::Vector3d> v = {{-1, g, 0}, {1, g, 0}, {-1, -g, 0}, {1, -g, 0},
                                    {0, -1, g}, {0, 1, g}, {0, -1, -g}, {0, 1, -g},
                                    {g, 0, -1}, {g, 0, 1}, {-g, 0, -1}, {-g, 0, 1}};
  std::vector<TriangleIndices> t = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                    {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                    {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                    {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (auto& p : v) p.normalize();
  // Subdivision: each triangle into four, midpoints shared between neighbours.
  for (int s = 0; s < subdivisions; ++s) {
    std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> mid;
    auto midpoint = [&](std::uint32_t a, std::uint32_t b) {
      const auto key = std::minmax(a, b);
      const auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      const auto i = static_cast<std::uint32_t>(v.size());
      v.push_back((v[a] + v[b]).normalized());
      mid.emplace(key, i);
      return i;
    };
    std::vector<TriangleIndices> next;
    next.reserve(4 * t.size());
    for (const TriangleIndices& tri : t) {
      const std::uint32_t ab = midpoint(tri[0], tri[1]);
      const std::uint32_t bc = midpoint(tri[1], tri[2]);
      const std::uint32_t ca = midpoint(tri[2], tri[0]);
      next.push_back({tri[0], ab, ca});
      next.push_back({tri[1], bc, ab});
      next.push_back({tri[2], ca, bc});
      next.push_back({ab, bc, ca});
    }
    t = std::move(next);
  }
  for (auto& p : v) p *= radius_m;
  return TriangleMesh(std::move(v), std::move(t));
}

TriangleMesh tube_mesh(std::span<const Eigen::Vector3d> axis_ned, double radius_m, int sides) {
  if (!(radius_m > 0.0) || sides < 3 || axis_ned.size() < 2)
    throw std::invalid_argument("tube_mesh: radius_m must be > 0, sides >= 3, >= 2 axis points");
  const std::size_t n = axis_ned.size();
  std::vector<Eigen::Vector2d> seg(n - 1);
  for (std::size_t i = 0; i + 1 < n; ++i) {
    const Eigen::Vector2d d = (axis_ned[i + 1] - axis_ned[i]).head<2>();
    if (!(d.norm() > 0.0)) throw std::invalid_argument("tube_mesh: coincident axis points");
    seg[i] = d.normalized();
  }
  const Eigen::Vector3d up(0.0, 0.0, -1.0);  // NED: up is -z
  const auto k_sides = static_cast<std::uint32_t>(sides);
  std::vector<Eigen::Vector3d> v;
  v.reserve(n * k_sides + 2);
  for (std::size_t i = 0; i < n; ++i) {
    Eigen::Vector2d along = i == 0 ? seg[0] : i + 1 == n ? seg[n - 2] : seg[i - 1] + seg[i];
    if (!(along.norm() > 1e-9)) along = seg[i - 1];  // a reversal: keep the incoming direction
    along.normalize();
    const Eigen::Vector3d across(-along.y(), along.x(), 0.0);
    for (std::uint32_t k = 0; k < k_sides; ++k) {
      const double phi = 2.0 * std::numbers::pi * k / k_sides;
      v.push_back(axis_ned[i] + radius_m * (std::cos(phi) * up + std::sin(phi) * across));
    }
  }
  std::vector<TriangleIndices> t;
  t.reserve(2 * (n - 1) * k_sides + 2 * k_sides);
  const auto n_stations = static_cast<std::uint32_t>(n);
  for (std::uint32_t s = 0; s + 1 < n_stations; ++s) {
    for (std::uint32_t k = 0; k < k_sides; ++k) {
      const std::uint32_t a = s * k_sides + k;
      const std::uint32_t b = s * k_sides + (k + 1) % k_sides;
      t.push_back({a, b, b + k_sides});
      t.push_back({a, b + k_sides, a + k_sides});
    }
  }
  // End caps: a fan around each end's axis point.
  for (std::uint32_t end = 0; end < 2; ++end) {
    const std::uint32_t ring = end == 0 ? 0 : (n_stations - 1) * k_sides;
    const auto centre = static_cast<std::uint32_t>(v.size());
    v.push_back(end == 0 ? axis_ned.front() : axis_ned.back());
    for (std::uint32_t k = 0; k < k_sides; ++k) {
      if (end == 0) t.push_back({centre, ring + (k + 1) % k_sides, ring + k});
      else t.push_back({centre, ring + k, ring + (k + 1) % k_sides});
    }
  }
  return TriangleMesh(std::move(v), std::move(t));
}

TriangleMesh transformed(const TriangleMesh& mesh, const Eigen::Matrix3d& R,
                         const Eigen::Vector3d& t) {
  std::vector<Eigen::Vector3d> v(mesh.vertices().begin(), mesh.vertices().end());
  for (auto& p : v) p = R * p + t;
  std::vector<TriangleIndices> tri(mesh.triangles().begin(), mesh.triangles().end());
  if (R.determinant() < 0.0)  // a reflection turns the winding inside out: turn it back
    for (auto& f : tri) std::swap(f[1], f[2]);
  return TriangleMesh(std::move(v), std::move(tri));
}

std::size_t open_edge_count(const TriangleMesh& mesh) {
  std::vector<std::pair<std::uint32_t, std::uint32_t>> edges;
  edges.reserve(3 * mesh.triangle_count());
  for (const TriangleIndices& f : mesh.triangles())
    for (int k = 0; k < 3; ++k) edges.push_back(std::minmax(f[k], f[(k + 1) % 3]));
  std::sort(edges.begin(), edges.end());
  std::size_t open = 0;
  for (std::size_t i = 0; i < edges.size();) {
    std::size_t j = i;
    while (j < edges.size() && edges[j] == edges[i]) ++j;
    if (j - i != 2) ++open;
    i = j;
  }
  return open;
}

}  // namespace mbemu::core
