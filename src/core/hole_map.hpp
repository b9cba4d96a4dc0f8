#pragma once
// Where a ray's horizontal projection first enters a no-data cell of a height field, and where
// it leaves the grid: the mesh-based tracers (DASRM, fixed-step BVH) report hole and out_of_grid
// with the engine's conventions (docs/engine.md: a ray in a cell with a no-data corner, at or
// below the hole top, before a hit gives hole; outside the grid before a hit, out_of_grid).
// The hole top is the shallowest valid node of the whole grid: unknown seabed is assumed to
// start no deeper than that, so a ray above it over a hole cannot be passing through seabed.
// Immutable after construction: thread safe; queries are noexcept and allocation-free.

#include <cstdint>
#include <limits>
#include <vector>

#include "src/core/height_field.hpp"

namespace mbemu::core {

/// The shallowest valid (non-NaN) node depth of a field (m, down); -infinity when it has none.
/// The conservative start of unknown seabed in a hole cell (docs/engine.md, "hole").
[[nodiscard]] double hole_top_depth_m(const HeightField& field) noexcept;

class HoleMap {
 public:
  HoleMap() = default;
  explicit HoleMap(const HeightField& field);

  /// True when the field has at least one hole cell.
  [[nodiscard]] bool any() const noexcept { return holes_ > 0; }
  /// Depth (m, down) from which a hole cell counts as unknown seabed: hole_top_depth_m(field).
  [[nodiscard]] double hole_top_m() const noexcept { return hole_top_m_; }
  /// Horizontal distance (m) from (x_m, y_m) along the azimuth (cos_az, sin_az) at which the
  /// projection leaves the grid's extent; negative when (x_m, y_m) is outside it.
  [[nodiscard]] double grid_exit_m(double x_m, double y_m, double cos_az,
                                   double sin_az) const noexcept;
  /// Horizontal distance (m) at which the projection first enters a hole cell (0 when it
  /// starts in one), looking no farther than h_max_m; +infinity when there is none.
  [[nodiscard]] double first_hole_m(double x_m, double y_m, double cos_az, double sin_az,
                                    double h_max_m) const noexcept;

 private:
  [[nodiscard]] bool hole(std::size_t i, std::size_t j) const noexcept {
    return cell_hole_[i * (cols_ - 1) + j] != 0;
  }
  std::size_t rows_ = 0;
  std::size_t cols_ = 0;
  double x0_m_ = 0.0;
  double y0_m_ = 0.0;
  double cell_m_ = 1.0;
  std::vector<std::uint8_t> cell_hole_;  // (rows - 1) x (cols - 1)
  std::size_t holes_ = 0;
  double hole_top_m_ = -std::numeric_limits<double>::infinity();
};

}  // namespace mbemu::core
