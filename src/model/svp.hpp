#pragma once
// A sound velocity profile as measured (a cast), format-neutral. The ray engine builds its
// layer model (src/core/svp_layers.hpp) from the depth/speed pairs.

#include <vector>

#include "src/model/time.hpp"

namespace mbemu::model {

struct SvpPoint {
  double depth_m = 0.0;        ///< below the water surface (m, down)
  double speed_m_s = 1500.0;   ///< sound speed (m/s)
  double temperature_c = 0.0;  ///< optional (NaN where unknown is not used: 0 means unset)
  double salinity_psu = 0.0;   ///< optional
};

struct SoundVelocityProfile {
  UtcNs t_utc_ns = 0;     ///< time of the cast
  double lat_deg = 0.0;   ///< where the cast was taken
  double lon_deg = 0.0;
  std::vector<SvpPoint> points;  ///< strictly increasing depth
};

}  // namespace mbemu::model
