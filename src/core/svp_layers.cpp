#include "src/core/svp_layers.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace mbemu::core {

SvpLayers::SvpLayers(std::span<const double> depth_m, std::span<const double> speed_m_s) {
  if (depth_m.size() != speed_m_s.size()) {
    throw std::invalid_argument("SvpLayers: " + std::to_string(depth_m.size()) + " depths but " +
                                std::to_string(speed_m_s.size()) + " speeds");
  }
  if (depth_m.size() < 2) {
    throw std::invalid_argument("SvpLayers: a profile needs at least 2 points, got " +
                                std::to_string(depth_m.size()));
  }
  for (std::size_t i = 0; i < depth_m.size(); ++i) {
    if (!std::isfinite(depth_m[i])) {
      throw std::invalid_argument("SvpLayers: point " + std::to_string(i) + ": depth not finite");
    }
    if (!std::isfinite(speed_m_s[i]) || speed_m_s[i] <= 0.0) {
      throw std::invalid_argument("SvpLayers: point " + std::to_string(i) +
                                  ": speed must be finite and positive");
    }
    if (i > 0 && !(depth_m[i] > depth_m[i - 1])) {
      throw std::invalid_argument("SvpLayers: point " + std::to_string(i) +
                                  ": depths must increase strictly");
    }
  }
  depth_m_.assign(depth_m.begin(), depth_m.end());
  speed_m_s_.assign(speed_m_s.begin(), speed_m_s.end());
  gradient_per_s_.resize(depth_m_.size() - 1);
  for (std::size_t k = 0; k + 1 < depth_m_.size(); ++k) {
    gradient_per_s_[k] = (speed_m_s_[k + 1] - speed_m_s_[k]) / (depth_m_[k + 1] - depth_m_[k]);
  }
  max_speed_from_ = speed_m_s_;
  for (std::size_t k = max_speed_from_.size() - 1; k-- > 0;) {
    max_speed_from_[k] = std::max(max_speed_from_[k], max_speed_from_[k + 1]);
  }
  // Bins no wider than the thinnest layer (at most 8192; then a few steps per lookup).
  const double range_m = depth_m_.back() - depth_m_.front();
  double thinnest_m = range_m;
  for (std::size_t k = 0; k + 1 < depth_m_.size(); ++k)
    thinnest_m = std::min(thinnest_m, depth_m_[k + 1] - depth_m_[k]);
  const auto bins = static_cast<std::size_t>(
      std::clamp(std::ceil(range_m / thinnest_m), 1.0, 8192.0));
  bins_per_m_ = static_cast<double>(bins) / range_m;
  // The bin of a point by the lookup's own expression: the bin is monotonic in depth, so a point
  // in a lower bin is shallower than any depth in a higher one (no rounding case to correct).
  const auto bin_of = [&](double z) {
    return std::min(static_cast<std::size_t>((z - depth_m_.front()) * bins_per_m_), bins - 1);
  };
  bin_first_.assign(bins, 0);
  std::size_t k = 0;
  for (std::size_t b = 0; b < bins; ++b) {
    while (k < depth_m_.size() && bin_of(depth_m_[k]) < b) ++k;
    bin_first_[b] = k;
  }
}

SvpLayers SvpLayers::constant(double speed_m_s) {
  // Two points suffice: speed is constant above the first and below the last point anyway.
  const double depth[] = {0.0, 1.0};
  const double speed[] = {speed_m_s, speed_m_s};
  return SvpLayers(depth, speed);
}

std::size_t SvpLayers::layer_of(double depth_m) const noexcept {
  if (depth_m_.size() < 2) return 0;
  // First point deeper than depth_m; the layer above it holds depth_m. Clamped to the first and
  // last layers outside the profile (where speed is constant, not the layer's gradient).
  const std::size_t idx = points_above(depth_m);
  if (idx == 0) return 0;
  return std::min(idx - 1, depth_m_.size() - 2);
}

double SvpLayers::speed_at(double depth_m) const noexcept {
  if (depth_m_.empty()) return std::numeric_limits<double>::quiet_NaN();
  if (!(depth_m > depth_m_.front())) return speed_m_s_.front();
  if (depth_m >= depth_m_.back()) return speed_m_s_.back();
  const std::size_t k = layer_of(depth_m);
  return speed_m_s_[k] + gradient_per_s_[k] * (depth_m - depth_m_[k]);
}

}  // namespace mbemu::core
