#pragma once
// Sound velocity profiles for tests, benchmarks and demos, built from published analytic
// shapes (no measured data). Depth in metres below the surface (down), speed m/s.
// Pure functions, thread safe.

#include <cstddef>

#include "src/core/svp_layers.hpp"

namespace mbemu::core {

/// Deep water: the canonical Munk profile (sound channel axis at 1300 m, 1500 m/s there,
/// epsilon 0.00737) sampled at `points` depths from 0 to max_depth_m, spaced more densely near
/// the surface (quadratic spacing). About 50 points is what a survey cast gives.
[[nodiscard]] SvpLayers munk_svp(std::size_t points = 51, double max_depth_m = 5000.0);

/// A dense CTD-like cast: the Munk profile every step_m metres down to max_depth_m
/// (1 m x 1000 m gives 1001 points, 1000 layers).
[[nodiscard]] SvpLayers dense_munk_svp(double step_m = 1.0, double max_depth_m = 1000.0);

/// A strong summer thermocline: a warm mixed layer (1535 m/s, slightly increasing with
/// pressure) to 20 m, a drop of 45 m/s between 20 and 70 m, then the deep increase of about
/// 0.017 m/s per metre to max_depth_m. 40 points.
[[nodiscard]] SvpLayers thermocline_svp(double max_depth_m = 3000.0);

}  // namespace mbemu::core
