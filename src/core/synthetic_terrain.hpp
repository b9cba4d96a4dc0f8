#pragma once
// Synthetic seabeds as height fields (depth in metres, positive down) for tests, benchmarks,
// the simulator and demos. Grid frame: x north, y east (m); node (i, j) at
// (x0 + i cell, y0 + j cell). Deterministic: the same arguments (and seed) give the same grid on
// every platform. Pure functions, thread safe.

#include <cstddef>
#include <cstdint>

#include "src/core/height_field.hpp"

namespace mbemu::core {

struct GridSpec {
  std::size_t rows_north = 201;  ///< nodes along x (>= 2)
  std::size_t cols_east = 201;   ///< nodes along y (>= 2)
  double cell_m = 10.0;          ///< node spacing (m, > 0)
  double x0_m = 0.0;             ///< north of node (0, 0)
  double y0_m = 0.0;             ///< east of node (0, 0)
  /// Centre of the grid (m).
  [[nodiscard]] double centre_x_m() const noexcept {
    return x0_m + 0.5 * cell_m * static_cast<double>(rows_north - 1);
  }
  [[nodiscard]] double centre_y_m() const noexcept {
    return y0_m + 0.5 * cell_m * static_cast<double>(cols_east - 1);
  }
};

/// Constant depth.
[[nodiscard]] HeightField flat_terrain(const GridSpec& grid, double depth_m);

/// A plane: depth = depth_m at the grid centre, + slope_north * dx + slope_east * dy
/// (slopes in m of depth per m; positive = deepening towards north / east).
[[nodiscard]] HeightField slope_terrain(const GridSpec& grid, double depth_m, double slope_north,
                                        double slope_east);

/// Random relief around mean_depth_m: fractal value noise (octaves from 64 cells down to 1
/// cell, amplitude halving per octave), scaled so that the deviation stays within
/// +/- relief_m. Deterministic for a seed.
[[nodiscard]] HeightField rough_terrain(const GridSpec& grid, double mean_depth_m, double relief_m,
                                        std::uint64_t seed);

/// A Gaussian seamount at the grid centre rising height_m above base_depth_m, e-folding radius
/// radius_m.
[[nodiscard]] HeightField seamount_terrain(const GridSpec& grid, double base_depth_m,
                                           double height_m, double radius_m);

/// A canyon wall along north: shallow_depth_m west of y = wall_east_m, deep_depth_m east of
/// it, the step taking wall_width_m horizontally (a tanh profile; a width below one cell gives
/// a wall as steep as the grid allows).
[[nodiscard]] HeightField canyon_wall_terrain(const GridSpec& grid, double shallow_depth_m,
                                              double deep_depth_m, double wall_east_m,
                                              double wall_width_m);

/// A flat bottom with a ridge one node wide along north (the node column nearest
/// y = ridge_east_m) rising ridge_height_m: the thinnest feature a height field can hold.
[[nodiscard]] HeightField thin_ridge_terrain(const GridSpec& grid, double base_depth_m,
                                             double ridge_height_m, double ridge_east_m);

}  // namespace mbemu::core
