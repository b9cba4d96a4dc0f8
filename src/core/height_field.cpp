#include "src/core/height_field.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

namespace mbemu::core {

HeightField::HeightField(std::size_t rows_north, std::size_t cols_east, double x0_m, double y0_m,
                         double cell_m, std::vector<float> depth_m)
    : rows_(rows_north),
      cols_(cols_east),
      x0_m_(x0_m),
      y0_m_(y0_m),
      cell_m_(cell_m),
      depth_m_(std::move(depth_m)) {
  if (rows_ < 2 || cols_ < 2) {
    throw std::invalid_argument("HeightField: need at least 2 x 2 nodes, got " +
                                std::to_string(rows_) + " x " + std::to_string(cols_));
  }
  if (depth_m_.size() != rows_ * cols_) {
    throw std::invalid_argument("HeightField: " + std::to_string(rows_) + " x " +
                                std::to_string(cols_) + " grid but " +
                                std::to_string(depth_m_.size()) + " depths");
  }
  if (!std::isfinite(cell_m_) || !(cell_m_ > 0.0)) {
    throw std::invalid_argument("HeightField: cell size must be finite and positive");
  }
  if (!std::isfinite(x0_m_) || !std::isfinite(y0_m_)) {
    throw std::invalid_argument("HeightField: origin must be finite");
  }
  for (float& d : depth_m_) {
    if (std::isinf(d)) d = std::numeric_limits<float>::quiet_NaN();  // no-data, like NaN
  }
}

bool HeightField::contains(double x_m, double y_m) const noexcept {
  const double u = (x_m - x0_m_) / cell_m_;
  const double v = (y_m - y0_m_) / cell_m_;
  return u >= 0.0 && v >= 0.0 && u <= static_cast<double>(rows_ - 1) &&
         v <= static_cast<double>(cols_ - 1);
}

double HeightField::depth_at(double x_m, double y_m) const noexcept {
  if (rows_ < 2 || !contains(x_m, y_m)) return std::numeric_limits<double>::quiet_NaN();
  const double u = (x_m - x0_m_) / cell_m_;
  const double v = (y_m - y0_m_) / cell_m_;
  // Cell (i, j) spans nodes i..i+1, j..j+1; the far edge belongs to the last cell.
  const auto i = std::min(static_cast<std::size_t>(u), rows_ - 2);
  const auto j = std::min(static_cast<std::size_t>(v), cols_ - 2);
  const double fu = u - static_cast<double>(i);
  const double fv = v - static_cast<double>(j);
  const double z00 = node(i, j);
  const double z01 = node(i, j + 1);
  const double z10 = node(i + 1, j);
  const double z11 = node(i + 1, j + 1);
  // NaN corners propagate: a cell touching a no-data node is a hole.
  return (z00 * (1.0 - fv) + z01 * fv) * (1.0 - fu) + (z10 * (1.0 - fv) + z11 * fv) * fu;
}

}  // namespace mbemu::core
