#pragma once
// Layered constant-gradient water: the ray engine's model of a sound velocity profile.
// n points (depth, speed) give n-1 layers in which speed is linear in depth (gradient g_i);
// speed is constant above the first point and below the last. Depth in metres below the water
// surface (down); speed m/s; gradient 1/s. Immutable after construction: thread safe to share.

#include <cstddef>
#include <span>
#include <vector>

namespace mbemu::core {

class SvpLayers {
 public:
  SvpLayers() = default;
  /// Builds the layers from a profile. Depths strictly increasing, at least 2 points, speeds
  /// finite and positive: otherwise throws std::invalid_argument (construction, not the hot path;
  /// file loaders validate with file and line before this).
  SvpLayers(std::span<const double> depth_m, std::span<const double> speed_m_s);
  /// Isovelocity water.
  [[nodiscard]] static SvpLayers constant(double speed_m_s);

  /// Sound speed at a depth (m/s); clamps to the end values outside the profile.
  [[nodiscard]] double speed_at(double depth_m) const noexcept;
  /// Index k of the layer holding depth: depth_m()[k] <= depth < depth_m()[k+1]. Clamped: 0 above
  /// the first point, depth_m().size() - 2 at or below the last point (where the speed is
  /// constant, not that layer's gradient: use speed_at there).
  [[nodiscard]] std::size_t layer_of(double depth_m) const noexcept;

  [[nodiscard]] std::span<const double> depth_m() const noexcept { return depth_m_; }
  [[nodiscard]] std::span<const double> speed_m_s() const noexcept { return speed_m_s_; }
  /// Gradient of layer k between points k and k+1 (1/s); size depth_m().size() - 1.
  [[nodiscard]] std::span<const double> gradient_per_s() const noexcept { return gradient_per_s_; }
  /// Highest speed among points k and deeper (m/s): a ray with p max_speed_from(k) < 1 cannot
  /// turn below point k - 1. Size depth_m().size(); k must be below that.
  [[nodiscard]] double max_speed_from(std::size_t k) const noexcept { return max_speed_from_[k]; }

 private:
  std::vector<double> depth_m_;
  std::vector<double> speed_m_s_;
  std::vector<double> gradient_per_s_;
  std::vector<double> max_speed_from_;
};

}  // namespace mbemu::core
