#pragma once
// An independent dense reference for the intersection methods (tests only): the exact
// constant-gradient arc marched in small path steps (1 cm by default) through the layers,
// the bilinear terrain evaluated by its own code, the crossing found by bisection on the path
// length, the travel time integrated numerically (Simpson's rule on dt = ds / c per step).
// It shares no formula with src/core: only the input types (HeightField, SvpLayers, RayLaunch,
// Hit). Slow by design (about 10 ms per kilometre of path). Thread safe (pure function).
//
// Conventions (the same as the engine's, docs/engine.md):
// - the hit is the first point where depth >= terrain depth; a ray starting below the terrain
//   hits at its start;
// - the ray's horizontal projection outside the grid before a hit -> out_of_grid;
// - in a cell with a no-data corner, at or below the hole top (the shallowest valid node of the
//   grid: where unknown seabed may start), before a hit -> hole; above it the ray goes on;
// - p c >= 1 reached before a hit -> turned.

#include "src/core/height_field.hpp"
#include "src/core/hit.hpp"
#include "src/core/svp_layers.hpp"
#include "src/core/tracer.hpp"

namespace mbemu::test {

struct ReferenceOptions {
  double step_m = 0.01;          ///< path step (m)
  double bisection_tol_m = 1e-8; ///< final bracket on the path length (m)
  double max_path_m = 1.0e5;     ///< give up (out_of_grid) beyond this path length (m)
};

/// Traces one ray by dense marching; see the file comment for the conventions.
[[nodiscard]] core::Hit reference_trace(const core::HeightField& field, const core::SvpLayers& svp,
                                        const core::RayLaunch& launch,
                                        const ReferenceOptions& options = {});

/// Terrain depth by the reference's own bilinear interpolation. status receives hit (a valid
/// depth), out_of_grid or hole.
[[nodiscard]] double reference_depth(const core::HeightField& field, double x_m, double y_m,
                                     core::HitStatus& status);

}  // namespace mbemu::test
