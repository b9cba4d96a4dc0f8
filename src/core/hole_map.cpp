#include "src/core/hole_map.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace mbemu::core {
namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
}  // namespace

double hole_top_depth_m(const HeightField& field) noexcept {
  double top = kInf;
  bool any = false;
  for (std::size_t i = 0; i < field.rows(); ++i) {
    for (std::size_t j = 0; j < field.cols(); ++j) {
      const double z = field.node(i, j);
      if (std::isnan(z)) continue;
      top = std::min(top, z);
      any = true;
    }
  }
  return any ? top : -kInf;
}

HoleMap::HoleMap(const HeightField& field)
    : rows_(field.rows()),
      cols_(field.cols()),
      x0_m_(field.x0_m()),
      y0_m_(field.y0_m()),
      cell_m_(field.cell_m()),
      hole_top_m_(hole_top_depth_m(field)) {
  if (rows_ < 2 || cols_ < 2) return;
  cell_hole_.assign((rows_ - 1) * (cols_ - 1), 0);
  for (std::size_t i = 0; i + 1 < rows_; ++i) {
    for (std::size_t j = 0; j + 1 < cols_; ++j) {
      const bool h = std::isnan(field.node(i, j)) || std::isnan(field.node(i + 1, j)) ||
                     std::isnan(field.node(i, j + 1)) || std::isnan(field.node(i + 1, j + 1));
      cell_hole_[i * (cols_ - 1) + j] = h ? 1 : 0;
      holes_ += h ? 1 : 0;
    }
  }
}

double HoleMap::grid_exit_m(double x_m, double y_m, double cos_az, double sin_az) const noexcept {
  if (rows_ < 2) return -1.0;
  const double u = (x_m - x0_m_) / cell_m_;
  const double v = (y_m - y0_m_) / cell_m_;
  const double last_u = static_cast<double>(rows_ - 1);
  const double last_v = static_cast<double>(cols_ - 1);
  if (!(u >= 0.0 && v >= 0.0 && u <= last_u && v <= last_v)) return -1.0;
  double exit_cells = kInf;
  if (cos_az > 0.0) exit_cells = std::min(exit_cells, (last_u - u) / cos_az);
  if (cos_az < 0.0) exit_cells = std::min(exit_cells, -u / cos_az);
  if (sin_az > 0.0) exit_cells = std::min(exit_cells, (last_v - v) / sin_az);
  if (sin_az < 0.0) exit_cells = std::min(exit_cells, -v / sin_az);
  return exit_cells * cell_m_;
}

double HoleMap::first_hole_m(double x_m, double y_m, double cos_az, double sin_az,
                             double h_max_m) const noexcept {
  if (holes_ == 0) return kInf;
  const double exit_m = grid_exit_m(x_m, y_m, cos_az, sin_az);
  if (exit_m < 0.0) return kInf;
  const double h_end_cells = std::min(exit_m, h_max_m) / cell_m_;
  // Walk the cells under the projection (Amanatides-Woo), in cell units.
  const double u = (x_m - x0_m_) / cell_m_;
  const double v = (y_m - y0_m_) / cell_m_;
  auto i = static_cast<long>(std::min(std::floor(u), static_cast<double>(rows_ - 2)));
  auto j = static_cast<long>(std::min(std::floor(v), static_cast<double>(cols_ - 2)));
  const long step_i = cos_az > 0.0 ? 1 : -1;
  const long step_j = sin_az > 0.0 ? 1 : -1;
  const double dt_i = cos_az != 0.0 ? 1.0 / std::abs(cos_az) : kInf;
  const double dt_j = sin_az != 0.0 ? 1.0 / std::abs(sin_az) : kInf;
  double next_i = cos_az > 0.0   ? (static_cast<double>(i + 1) - u) * dt_i
                  : cos_az < 0.0 ? (u - static_cast<double>(i)) * dt_i
                                 : kInf;
  double next_j = sin_az > 0.0   ? (static_cast<double>(j + 1) - v) * dt_j
                  : sin_az < 0.0 ? (v - static_cast<double>(j)) * dt_j
                                 : kInf;
  double h_cells = 0.0;
  const auto last_i = static_cast<long>(rows_ - 2);
  const auto last_j = static_cast<long>(cols_ - 2);
  while (true) {
    if (hole(static_cast<std::size_t>(i), static_cast<std::size_t>(j))) return h_cells * cell_m_;
    if (next_i < next_j) {
      h_cells = next_i;
      next_i += dt_i;
      i += step_i;
    } else {
      h_cells = next_j;
      next_j += dt_j;
      j += step_j;
    }
    if (h_cells > h_end_cells || i < 0 || j < 0 || i > last_i || j > last_j) return kInf;
  }
}

}  // namespace mbemu::core
