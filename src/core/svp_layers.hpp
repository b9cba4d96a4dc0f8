#pragma once
// Layered constant-gradient water: the ray engine's model of a sound velocity profile.
// n points (depth, speed) give n-1 layers in which speed is linear in depth (gradient g_i);
// speed is constant above the first point and below the last. Depth in metres below the water
// surface (down); speed m/s; gradient 1/s. Immutable after construction: thread safe to share.

#include <algorithm>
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
  /// Number of profile points at or above depth_m (std::upper_bound's index), in constant time:
  /// a table of bins over the profile's depth range, then a step or two. depth_m not NaN.
  [[nodiscard]] std::size_t points_above(double depth_m) const noexcept {
    if (!(depth_m >= depth_m_.front())) return 0;
    if (depth_m >= depth_m_.back()) return depth_m_.size();
    const auto bin = std::min(static_cast<std::size_t>((depth_m - depth_m_.front()) * bins_per_m_),
                              bin_first_.size() - 1);
    std::size_t k = bin_first_[bin];
    while (depth_m_[k] <= depth_m) ++k;  // ends: depth_m < depth_m_.back()
    return k;
  }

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
  // points_above: a depth's bin is (depth - depth_m_[0]) * bins_per_m_, truncated (and capped);
  // bin_first_[b] counts the points whose bin is below b, all shallower than any depth in bin b.
  double bins_per_m_ = 0.0;
  std::vector<std::size_t> bin_first_;
};

}  // namespace mbemu::core
