#include "src/daemon/timing.hpp"

#include <algorithm>
#include <cmath>

namespace mbemu::daemon {

double LatencyRing::quantile_ms(double q) const {
  if (count_ == 0) return 0.0;
  std::vector<std::int64_t> v(samples_.begin(),
                              samples_.begin() + static_cast<std::ptrdiff_t>(count_));
  const double pos = std::clamp(q, 0.0, 1.0) * static_cast<double>(count_ - 1);
  const auto k = static_cast<std::size_t>(std::ceil(pos));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return static_cast<double>(v[k]) * 1e-6;
}

}  // namespace mbemu::daemon
