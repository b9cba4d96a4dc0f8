#include "src/core/synthetic_terrain.hpp"

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

namespace mbemu::core {

namespace {

/// Fills a grid from a function of the node's (x, y).
template <class F>
HeightField make_field(const GridSpec& g, F&& depth_of) {
  std::vector<float> depth(g.rows_north * g.cols_east);
  for (std::size_t i = 0; i < g.rows_north; ++i) {
    for (std::size_t j = 0; j < g.cols_east; ++j) {
      const double x = g.x0_m + g.cell_m * static_cast<double>(i);
      const double y = g.y0_m + g.cell_m * static_cast<double>(j);
      depth[i * g.cols_east + j] = static_cast<float>(depth_of(x, y));
    }
  }
  return HeightField(g.rows_north, g.cols_east, g.x0_m, g.y0_m, g.cell_m, std::move(depth));
}

/// SplitMix64: a portable, deterministic hash of the lattice point.
std::uint64_t mix(std::uint64_t z) {
  z += 0x9E3779B97F4A7C15ULL;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

/// Uniform in [-1, 1] at an integer lattice point of one octave.
double lattice(std::uint64_t seed, unsigned octave, std::int64_t a, std::int64_t b) {
  std::uint64_t h = mix(seed ^ (static_cast<std::uint64_t>(octave) << 56));
  h = mix(h ^ static_cast<std::uint64_t>(a));
  h = mix(h ^ static_cast<std::uint64_t>(b));
  return static_cast<double>(h >> 11) * (2.0 / 9007199254740992.0) - 1.0;
}

double smooth(double t) { return t * t * (3.0 - 2.0 * t); }

}  // namespace

HeightField flat_terrain(const GridSpec& grid, double depth_m) {
  return make_field(grid, [&](double, double) { return depth_m; });
}

HeightField slope_terrain(const GridSpec& grid, double depth_m, double slope_north,
                          double slope_east) {
  const double xc = grid.centre_x_m();
  const double yc = grid.centre_y_m();
  return make_field(grid, [&](double x, double y) {
    return depth_m + slope_north * (x - xc) + slope_east * (y - yc);
  });
}

HeightField rough_terrain(const GridSpec& grid, double mean_depth_m, double relief_m,
                          std::uint64_t seed) {
  // Octave k has lattice spacing 64 / 2^k cells and amplitude 2^-k; the sum lies in
  // [-total, total].
  constexpr unsigned kOctaves = 7;
  double total = 0.0;
  for (unsigned k = 0; k < kOctaves; ++k) total += std::ldexp(1.0, -static_cast<int>(k));
  const double scale = relief_m / total;
  std::vector<float> depth(grid.rows_north * grid.cols_east);
  for (std::size_t i = 0; i < grid.rows_north; ++i) {
    for (std::size_t j = 0; j < grid.cols_east; ++j) {
      double sum = 0.0;
      for (unsigned k = 0; k < kOctaves; ++k) {
        const double spacing = std::ldexp(64.0, -static_cast<int>(k));
        const double a = static_cast<double>(i) / spacing;
        const double b = static_cast<double>(j) / spacing;
        const double fa = std::floor(a);
        const double fb = std::floor(b);
        const auto ia = static_cast<std::int64_t>(fa);
        const auto ib = static_cast<std::int64_t>(fb);
        const double ta = smooth(a - fa);
        const double tb = smooth(b - fb);
        const double v00 = lattice(seed, k, ia, ib);
        const double v10 = lattice(seed, k, ia + 1, ib);
        const double v01 = lattice(seed, k, ia, ib + 1);
        const double v11 = lattice(seed, k, ia + 1, ib + 1);
        const double v = (v00 * (1 - tb) + v01 * tb) * (1 - ta) + (v10 * (1 - tb) + v11 * tb) * ta;
        sum += v * std::ldexp(1.0, -static_cast<int>(k));
      }
      depth[i * grid.cols_east + j] = static_cast<float>(mean_depth_m + scale * sum);
    }
  }
  return HeightField(grid.rows_north, grid.cols_east, grid.x0_m, grid.y0_m, grid.cell_m,
                     std::move(depth));
}

HeightField seamount_terrain(const GridSpec& grid, double base_depth_m, double height_m,
                             double radius_m) {
  const double xc = grid.centre_x_m();
  const double yc = grid.centre_y_m();
  return make_field(grid, [&](double x, double y) {
    const double r2 = ((x - xc) * (x - xc) + (y - yc) * (y - yc)) / (radius_m * radius_m);
    return base_depth_m - height_m * std::exp(-r2);
  });
}

HeightField canyon_wall_terrain(const GridSpec& grid, double shallow_depth_m, double deep_depth_m,
                                double wall_east_m, double wall_width_m) {
  const double width = std::max(wall_width_m, 1e-6);
  return make_field(grid, [&](double, double y) {
    const double s = 0.5 * (1.0 + std::tanh(2.0 * (y - wall_east_m) / width));
    return shallow_depth_m + (deep_depth_m - shallow_depth_m) * s;
  });
}

HeightField thin_ridge_terrain(const GridSpec& grid, double base_depth_m, double ridge_height_m,
                               double ridge_east_m) {
  const double col = std::round((ridge_east_m - grid.y0_m) / grid.cell_m);
  return make_field(grid, [&](double, double y) {
    const double j = std::round((y - grid.y0_m) / grid.cell_m);
    return j == col ? base_depth_m - ridge_height_m : base_depth_m;
  });
}

}  // namespace mbemu::core
