#pragma once
// The result of tracing one ray to the seabed. Frame: local north-east-down (x north, y east,
// z depth below the water surface), metres. Plain value type.

#include <cstdint>
#include <limits>

#include <Eigen/Core>

#include "src/core/vertical_angle.hpp"

namespace mbemu::core {

enum class HitStatus : std::uint8_t {
  hit = 0,      ///< the ray reached the seabed: fields below are valid
  turned,       ///< total refraction: the ray turned upward before reaching the seabed
  out_of_grid,  ///< the ray left the terrain grid (or passed max range) without a hit
  hole,         ///< the ray reached a no-data cell before any valid seabed
};

struct Hit {
  HitStatus status = HitStatus::out_of_grid;
  Eigen::Vector3d p_ned = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  double t_oneway_s = std::numeric_limits<double>::quiet_NaN();  ///< one-way travel time (s)
  double path_m = std::numeric_limits<double>::quiet_NaN();      ///< arc length along the ray (m)
  VerticalAngle theta;  ///< ray angle from the vertical at arrival
  /// Which scene object the ray struck (SceneObject::id, scene_tracer.hpp); kTerrain for the
  /// seabed (and for every tracer that knows no objects).
  std::uint32_t object = kTerrain;
  /// The struck object's surface class (SceneObject::surface_class: opaque to the engine, the
  /// sonar's backscatter class); 0 for the seabed.
  std::uint16_t surface_class = 0;
  /// Unit normal (NED) of the triangle struck, either orientation; set by the mesh tracers
  /// (DASRM, BVH fixed step), NaN from HASRM.
  Eigen::Vector3d normal_ned = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  static constexpr std::uint32_t kTerrain = 0xffff'ffffU;
  [[nodiscard]] bool ok() const noexcept { return status == HitStatus::hit; }
};

}  // namespace mbemu::core
