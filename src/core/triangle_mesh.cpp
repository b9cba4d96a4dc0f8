#include "src/core/triangle_mesh.hpp"

#include "src/core/mesh_shapes.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

#include <Eigen/Geometry>

namespace mbemu::core {
namespace {

constexpr std::uint32_t kNoVertex = std::numeric_limits<std::uint32_t>::max();

/// Circumradius for a non-obtuse triangle, half the longest edge otherwise: the largest distance
/// from a point of the triangle to its nearest corner is bounded by this.
double triangle_cover_radius_m(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                               const Eigen::Vector3d& c) {
  const double ab2 = (b - a).squaredNorm();
  const double bc2 = (c - b).squaredNorm();
  const double ca2 = (a - c).squaredNorm();
  const double longest2 = std::max({ab2, bc2, ca2});
  const double half_longest = 0.5 * std::sqrt(longest2);
  if (2.0 * longest2 >= ab2 + bc2 + ca2) return half_longest;  // right or obtuse (or degenerate)
  const double twice_area = (b - a).cross(c - a).norm();
  if (!(twice_area > 0.0)) return half_longest;
  return std::sqrt(ab2 * bc2 * ca2) / (2.0 * twice_area);
}

double seabed_depth_or_throw(const HeightField& seabed, double x_m, double y_m, const char* what) {
  const double z = seabed.depth_at(x_m, y_m);
  if (!std::isfinite(z)) {
    throw std::invalid_argument(std::string(what) + ": point (" + std::to_string(x_m) + ", " +
                                std::to_string(y_m) +
                                ") is outside the seabed grid or in a no-data cell");
  }
  return z;
}

}  // namespace

TriangleMesh::TriangleMesh(std::vector<Eigen::Vector3d> vertices_ned,
                           std::vector<TriangleIndices> triangles)
    : vertices_(std::move(vertices_ned)), triangles_(std::move(triangles)) {
  if (vertices_.size() >= kNoVertex) throw std::invalid_argument("TriangleMesh: too many vertices");
  for (std::size_t i = 0; i < vertices_.size(); ++i) {
    if (!vertices_[i].allFinite())
      throw std::invalid_argument("TriangleMesh: vertex " + std::to_string(i) + " is not finite");
  }
  for (std::size_t t = 0; t < triangles_.size(); ++t) {
    for (std::uint32_t v : triangles_[t]) {
      if (v >= vertices_.size()) {
        throw std::invalid_argument("TriangleMesh: triangle " + std::to_string(t) +
                                    " uses vertex " + std::to_string(v) + " of " +
                                    std::to_string(vertices_.size()));
      }
    }
  }
  finish();
}

void TriangleMesh::finish() {
  // Bounds.
  lo_ = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  hi_ = Eigen::Vector3d::Constant(-std::numeric_limits<double>::infinity());
  for (const Eigen::Vector3d& p : vertices_) {
    lo_ = lo_.cwiseMin(p);
    hi_ = hi_.cwiseMax(p);
  }
  // Vertex -> triangle adjacency (compressed rows).
  vertex_offset_.assign(vertices_.size() + 1, 0);
  for (const TriangleIndices& tri : triangles_)
    for (std::uint32_t v : tri) ++vertex_offset_[v + 1];
  for (std::size_t i = 1; i < vertex_offset_.size(); ++i) vertex_offset_[i] += vertex_offset_[i - 1];
  vertex_triangles_.assign(vertex_offset_.back(), 0);
  std::vector<std::size_t> fill(vertex_offset_.begin(), vertex_offset_.end() - 1);
  for (std::size_t t = 0; t < triangles_.size(); ++t)
    for (std::uint32_t v : triangles_[t]) vertex_triangles_[fill[v]++] = static_cast<std::uint32_t>(t);
  // Edge statistics.
  longest_edge_m_ = 0.0;
  cover_radius_m_ = 0.0;
  for (const TriangleIndices& tri : triangles_) {
    const Eigen::Vector3d& a = vertices_[tri[0]];
    const Eigen::Vector3d& b = vertices_[tri[1]];
    const Eigen::Vector3d& c = vertices_[tri[2]];
    longest_edge_m_ = std::max({longest_edge_m_, (b - a).norm(), (c - b).norm(), (a - c).norm()});
    cover_radius_m_ = std::max(cover_radius_m_, triangle_cover_radius_m(a, b, c));
  }
}

TriangleMesh TriangleMesh::from_height_field(const HeightField& field) {
  const std::size_t rows = field.rows();
  const std::size_t cols = field.cols();
  std::vector<std::uint32_t> index(rows * cols, kNoVertex);
  std::vector<Eigen::Vector3d> vertices;
  std::vector<TriangleIndices> triangles;
  if (rows >= 2 && cols >= 2) triangles.reserve(2 * (rows - 1) * (cols - 1));
  auto vertex_of = [&](std::size_t i, std::size_t j) {
    std::uint32_t& slot = index[i * cols + j];
    if (slot == kNoVertex) {
      slot = static_cast<std::uint32_t>(vertices.size());
      vertices.emplace_back(field.x0_m() + static_cast<double>(i) * field.cell_m(),
                            field.y0_m() + static_cast<double>(j) * field.cell_m(),
                            static_cast<double>(field.node(i, j)));
    }
    return slot;
  };
  for (std::size_t i = 0; i + 1 < rows; ++i) {
    for (std::size_t j = 0; j + 1 < cols; ++j) {
      // A cell with any no-data corner is a hole: no triangles.
      if (!std::isfinite(field.node(i, j)) || !std::isfinite(field.node(i + 1, j)) ||
          !std::isfinite(field.node(i, j + 1)) || !std::isfinite(field.node(i + 1, j + 1)))
        continue;
      const std::uint32_t v00 = vertex_of(i, j);
      const std::uint32_t v10 = vertex_of(i + 1, j);
      const std::uint32_t v11 = vertex_of(i + 1, j + 1);
      const std::uint32_t v01 = vertex_of(i, j + 1);
      triangles.push_back({v00, v10, v11});
      triangles.push_back({v00, v11, v01});
    }
  }
  return TriangleMesh(std::move(vertices), std::move(triangles));
}

void TriangleMesh::append(const TriangleMesh& other) {
  if (vertices_.size() + other.vertices_.size() >= kNoVertex)
    throw std::invalid_argument("TriangleMesh::append: too many vertices");
  const auto base = static_cast<std::uint32_t>(vertices_.size());
  vertices_.insert(vertices_.end(), other.vertices_.begin(), other.vertices_.end());
  for (const TriangleIndices& tri : other.triangles_)
    triangles_.push_back({tri[0] + base, tri[1] + base, tri[2] + base});
  finish();
}

double triangulated_depth_m(const HeightField& field, double x_m, double y_m) noexcept {
  if (!field.contains(x_m, y_m)) return std::numeric_limits<double>::quiet_NaN();
  const double u = (x_m - field.x0_m()) / field.cell_m();
  const double v = (y_m - field.y0_m()) / field.cell_m();
  const auto i = std::min(static_cast<std::size_t>(u), field.rows() - 2);
  const auto j = std::min(static_cast<std::size_t>(v), field.cols() - 2);
  const double a = u - static_cast<double>(i);  // north fraction in the cell
  const double b = v - static_cast<double>(j);  // east fraction
  const double z00 = field.node(i, j);
  const double z10 = field.node(i + 1, j);
  const double z01 = field.node(i, j + 1);
  const double z11 = field.node(i + 1, j + 1);
  // The two triangles of the cell; NaN corners propagate (a hole).
  return a >= b ? z00 + a * (z10 - z00) + b * (z11 - z10) : z00 + b * (z01 - z00) + a * (z11 - z01);
}

HorizontalSpan horizontal_span_m(const TriangleMesh& mesh, double x_m, double y_m, double cos_az,
                                 double sin_az) noexcept {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  constexpr HorizontalSpan kMiss{kInf, -kInf};
  if (mesh.empty()) return kMiss;
  constexpr double kMargin_m = 1e-3;
  const double o[2] = {x_m, y_m};
  const double d[2] = {cos_az, sin_az};
  double t_enter = 0.0;
  double t_exit = kInf;
  for (int a = 0; a < 2; ++a) {
    const double lo = mesh.bounds_lo()[a] - kMargin_m;
    const double hi = mesh.bounds_hi()[a] + kMargin_m;
    if (std::abs(d[a]) < 1e-15) {
      if (o[a] < lo || o[a] > hi) return kMiss;  // parallel to this slab and outside it
      continue;
    }
    double t0 = (lo - o[a]) / d[a];
    double t1 = (hi - o[a]) / d[a];
    if (t0 > t1) std::swap(t0, t1);
    t_enter = std::max(t_enter, t0);
    t_exit = std::min(t_exit, t1);
  }
  return t_enter <= t_exit ? HorizontalSpan{t_enter, t_exit} : kMiss;
}

double horizontal_exit_m(const TriangleMesh& mesh, double x_m, double y_m, double cos_az,
                         double sin_az) noexcept {
  return horizontal_span_m(mesh, x_m, y_m, cos_az, sin_az).exit_m;
}

TriangleMesh make_box_wreck(const HeightField& seabed, const BoxWreckSpec& spec) {
  if (!(spec.length_m > 0.0) || !(spec.width_m > 0.0) || !(spec.height_m > 0.0))
    throw std::invalid_argument("make_box_wreck: length_m, width_m and height_m must be > 0");
  const double top_z_m =
      seabed_depth_or_throw(seabed, spec.x_m, spec.y_m, "make_box_wreck: centre") - spec.height_m;
  const double heading_rad = spec.heading_deg * std::numbers::pi / 180.0;
  const Eigen::Vector2d along(std::cos(heading_rad), std::sin(heading_rad));
  const Eigen::Vector2d across(-along.y(), along.x());
  const Eigen::Vector2d centre(spec.x_m, spec.y_m);

  // Bottom: below the deepest seabed over the footprint, sampled at half a cell.
  const double sample_m = 0.5 * seabed.cell_m();
  const int n_along = static_cast<int>(std::ceil(spec.length_m / sample_m));
  const int n_across = static_cast<int>(std::ceil(spec.width_m / sample_m));
  double deepest_m = top_z_m + spec.height_m;
  for (int a = 0; a <= n_along; ++a) {
    for (int b = 0; b <= n_across; ++b) {
      const Eigen::Vector2d p =
          centre + (spec.length_m * (static_cast<double>(a) / n_along - 0.5)) * along +
          (spec.width_m * (static_cast<double>(b) / n_across - 0.5)) * across;
      const double z = seabed.depth_at(p.x(), p.y());
      if (std::isfinite(z)) deepest_m = std::max(deepest_m, z);
    }
  }
  const double bottom_z_m = deepest_m + 0.5;
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  R.topLeftCorner<2, 2>() << along.x(), across.x(), along.y(), across.y();
  return transformed(box_mesh(spec.length_m, spec.width_m, bottom_z_m - top_z_m), R,
                     Eigen::Vector3d(spec.x_m, spec.y_m, bottom_z_m));
}

TriangleMesh make_pipeline(const HeightField& seabed, const PipelineSpec& spec) {
  if (!(spec.radius_m > 0.0) || spec.sides < 3 || !(spec.station_m > 0.0))
    throw std::invalid_argument("make_pipeline: radius_m and station_m must be > 0, sides >= 3");
  const Eigen::Vector2d p0(spec.x0_m, spec.y0_m);
  const Eigen::Vector2d p1(spec.x1_m, spec.y1_m);
  const double length_m = (p1 - p0).norm();
  if (!(length_m > 0.0)) throw std::invalid_argument("make_pipeline: start and end coincide");
  const Eigen::Vector2d along = (p1 - p0) / length_m;
  const int stations = static_cast<int>(std::ceil(length_m / spec.station_m)) + 1;
  std::vector<Eigen::Vector3d> axis;
  for (int s = 0; s < stations; ++s) {
    const Eigen::Vector2d p = p0 + (length_m * s / (stations - 1)) * along;
    const double z = seabed_depth_or_throw(seabed, p.x(), p.y(), "make_pipeline: station");
    axis.emplace_back(p.x(), p.y(), z - spec.radius_m);
  }
  return tube_mesh(axis, spec.radius_m, spec.sides);
}

}  // namespace mbemu::core
