#pragma once
// The beam fan of one swath and the rays spread over each beam's cone.
// Beam angles are nominal pointing angles re the vertical in the across-track plane (radians,
// starboard positive), port to starboard. Ray offsets are angles re the beam axis (radians):
// along-track (forward +) and across-track (starboard +), spread over the -3 dB ellipse of the
// beam; ray 0 is always the beam axis (the "centre ray", for phase detection). Plain value types,
// thread safe to share.

#include <cstddef>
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
  double share = 1.0;       ///< the fraction of the beam's cone (solid angle) the ray stands for
};

/// The rays of a beam of `rays` (n) rays over the ellipse of half-widths (half_along_rad,
/// half_across_rad), the -3 dB cone. n = 1: the axis alone (share 1). n >= 2: ray 0 is the axis
/// with share 0 (traced for phase detection, it stands for none of the cone), then the fan: n
/// rays of share 1/n on concentric rings (fan_rings), each ring a band of equal-area cells, its
/// rays equally spaced at the radius of the band's mean r^2. For every n the fan's mean
/// direction is the axis and its mean squared normalised radius the cone's 1/2; for n >= 3 (rings
/// of 3 or more) its second moment is the cone's: 1/4 of the squared half-width along and across,
/// no cross term. Weights: a Gaussian two-way pattern, -6 dB at the -3 dB one-way edge.
[[nodiscard]] std::vector<RayOffset> ray_offsets(int rays, double half_along_rad,
                                                 double half_across_rad);

/// How many of n >= 1 fan rays each ring holds, innermost first: n < 6: one ring of n; else
/// n / 3 rings of 3, the outermost n mod 3 of them with 4. The counts sum to n.
[[nodiscard]] std::vector<std::size_t> fan_rings(std::size_t n);

}  // namespace mbemu::sim
