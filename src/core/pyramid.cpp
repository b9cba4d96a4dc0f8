#include "src/core/pyramid.hpp"

#include <algorithm>
#include <cmath>

namespace mbemu::core {

float MinPyramid::cell_min(std::size_t i, std::size_t j) const noexcept {
  const float a = field_->node(i, j);
  const float b = field_->node(i + 1, j);
  const float c = field_->node(i, j + 1);
  const float d = field_->node(i + 1, j + 1);
  if (std::isnan(a) || std::isnan(b) || std::isnan(c) || std::isnan(d)) return hole_top_m_;
  return std::min(std::min(a, b), std::min(c, d));
}

bool MinPyramid::is_hole(std::size_t i, std::size_t j) const noexcept {
  return std::isnan(field_->node(i, j)) || std::isnan(field_->node(i + 1, j)) ||
         std::isnan(field_->node(i, j + 1)) || std::isnan(field_->node(i + 1, j + 1));
}

namespace {
/// A double depth as a float no deeper than it (the bound must stay on the shallow side).
float float_not_deeper(double z_m) noexcept {
  auto f = static_cast<float>(z_m);
  if (static_cast<double>(f) > z_m) f = std::nextafter(f, -std::numeric_limits<float>::infinity());
  return f;
}
}  // namespace

MinPyramid::MinPyramid(const HeightField& field)
    : field_(&field), hole_top_m_(float_not_deeper(hole_top_depth_m(field))) {
  rows_.push_back(field.rows() - 1);
  cols_.push_back(field.cols() - 1);
  offset_.push_back(0);
  std::size_t total = 0;
  while (rows_.back() > 1 || cols_.back() > 1) {
    offset_.push_back(total);
    rows_.push_back((rows_.back() + 1) / 2);
    cols_.push_back((cols_.back() + 1) / 2);
    total += rows_.back() * cols_.back();
  }
  values_.assign(total, 0.0F);
  for (std::size_t level = 1; level < rows_.size(); ++level) {
    const std::size_t child_rows = rows_[level - 1];
    const std::size_t child_cols = cols_[level - 1];
    for (std::size_t i = 0; i < rows_[level]; ++i) {
      for (std::size_t j = 0; j < cols_[level]; ++j) {
        float m = std::numeric_limits<float>::infinity();
        for (std::size_t ci = 2 * i; ci < std::min(2 * i + 2, child_rows); ++ci) {
          for (std::size_t cj = 2 * j; cj < std::min(2 * j + 2, child_cols); ++cj) {
            m = std::min(m, bound(level - 1, ci, cj));
          }
        }
        values_[offset_[level] + i * cols_[level] + j] = m;
      }
    }
  }
}

}  // namespace mbemu::core
