#pragma once
// The beam fan of one swath and the rays spread over each beam's cone.
// Beam angles are nominal pointing angles re the vertical in the across-track plane (radians,
// starboard positive), port to starboard. Ray offsets are angles re the beam axis (radians):
// along-track (forward +) and across-track (starboard +), spread over the -3 dB ellipse of the
// beam; ray 0 is always the beam axis (the "centre ray"). Plain value types, thread safe to share.

#include <vector>

#include "src/sim/preset.hpp"

namespace mbemu::sim {

/// Nominal beam angles (rad) of a swath of `beams` beams over +-half_swath_rad.
[[nodiscard]] std::vector<double> beam_angles_rad(int beams, double half_swath_rad,
                                                  BeamSpacing spacing);

struct RayOffset {
  double along_rad = 0.0;   ///< offset re the beam axis, forward +
  double across_rad = 0.0;  ///< offset re the beam axis, starboard + (at broadside; the sonar
                            ///< widens it by 1 / cos(steering angle))
  double weight = 1.0;      ///< two-way beam-pattern power weight (1 on the axis)
};

/// `rays` offsets over an ellipse of half-widths (half_along_rad, half_across_rad): the axis,
/// then mirrored pairs from a sunflower (Vogel) spiral that covers the ellipse uniformly; the
/// centroid is the axis for any count.
/// Weights: a Gaussian two-way pattern, -6 dB at the -3 dB one-way edge.
[[nodiscard]] std::vector<RayOffset> ray_offsets(int rays, double half_along_rad,
                                                 double half_across_rad);

}  // namespace mbemu::sim
