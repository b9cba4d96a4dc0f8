#pragma once
// Test fixtures of the sonar simulation: an independent flat-seabed tracer (a ray to one depth,
// with core::Ray's closed form), flat terrain placed on the Earth, and a vessel track.

#include <cmath>
#include <memory>

#include "src/core/height_field.hpp"
#include "src/core/ray.hpp"
#include "src/core/tracer.hpp"
#include "src/geo/terrain.hpp"
#include "src/sim/frames.hpp"
#include "src/sim/nav_buffer.hpp"
#include "src/sim/sonar.hpp"

namespace mbemu::test {

/// A tracer for a seabed that is flat at depth_m: the first intersection of a ray with the
/// plane z = depth_m is the ray at that depth. Holes of the field are honoured at the hit.
class FlatTracer final : public core::Tracer {
 public:
  FlatTracer(double depth_m, std::shared_ptr<const core::HeightField> field)
      : depth_m_(depth_m), field_(std::move(field)) {}
  struct Scratch final : core::TraceScratch {
    core::Ray ray;
  };
  [[nodiscard]] std::unique_ptr<core::TraceScratch> make_scratch() const override {
    return std::make_unique<Scratch>();
  }
  core::Hit trace(const core::RayLaunch& l, const core::SvpLayers& svp,
                  core::TraceScratch& scratch) const noexcept override {
    core::Hit h;
    core::Ray& ray = static_cast<Scratch&>(scratch).ray;
    if (!ray.init(svp, l.p0_ned, l.dir_ned)) return h;
    core::RayPoint pt;
    if (!ray.at_depth(depth_m_, pt)) {
      h.status = core::HitStatus::turned;
      return h;
    }
    const Eigen::Vector3d p = ray.position(pt);
    if (!field_->contains(p.x(), p.y())) return h;
    if (std::isnan(field_->depth_at(p.x(), p.y()))) {
      h.status = core::HitStatus::hole;
      return h;
    }
    h.status = core::HitStatus::hit;
    h.p_ned = p;
    h.t_oneway_s = pt.t_s;
    h.path_m = pt.path_m;
    h.theta = pt.theta;
    return h;
  }
  [[nodiscard]] const char* name() const noexcept override { return "flat-test"; }

 private:
  double depth_m_;
  std::shared_ptr<const core::HeightField> field_;
};

inline constexpr double kLat0Deg = 45.0;
inline constexpr double kLon0Deg = -60.0;

/// A flat field of depth_m, 4 km x 4 km around the origin, 10 m cells.
inline std::shared_ptr<const core::HeightField> flat_field(double depth_m, double half_m = 2000.0,
                                                           double cell_m = 10.0) {
  const auto n = static_cast<std::size_t>(2.0 * half_m / cell_m) + 1;
  return std::make_shared<core::HeightField>(n, n, -half_m, -half_m, cell_m,
                                             std::vector<float>(n * n, static_cast<float>(depth_m)));
}

inline std::shared_ptr<const geo::Terrain> place(std::shared_ptr<const core::HeightField> f) {
  return std::make_shared<geo::Terrain>(geo::place_terrain(std::move(f), kLat0Deg, kLon0Deg, "test"));
}

/// Fills `nav` with a vessel at the terrain origin moving north at speed_m_s, 20 Hz for
/// duration_s from t0, with attitude given by roll_deg(t_s), pitch_deg(t_s), heading 0 (north).
template <typename RollFn>
void fill_track(sim::NavBuffer& nav, const geo::Terrain& terrain, model::UtcNs t0,
                double duration_s, double speed_m_s, RollFn roll_deg, double heading_deg = 0.0) {
  const double h = sim::deg2rad(heading_deg);
  for (int k = 0; k <= static_cast<int>(duration_s * 20.0); ++k) {
    const double t_s = k / 20.0;
    const model::UtcNs t = t0 + model::seconds_to_ns(t_s);
    const Eigen::Vector2d geo =
        terrain.to_geo(speed_m_s * t_s * std::cos(h), speed_m_s * t_s * std::sin(h));
    model::PositionSample p;
    p.t_utc_ns = t;
    p.lat_deg = geo.x();
    p.lon_deg = geo.y();
    nav.push(p);
    model::AttitudeSample a;
    a.t_utc_ns = t;
    a.roll_deg = roll_deg(t_s);
    a.heading_deg = heading_deg;
    nav.push(a);
  }
}

/// A preset of `beams` beams over +-half_deg, `rays` rays, centre-ray detection, long range.
inline sim::SonarPreset test_preset(int beams = 61, double half_deg = 60.0, int rays = 1,
                                    sim::DetectionMode mode = sim::DetectionMode::centre_ray) {
  sim::SonarPreset p;
  p.key = "test";
  p.beams_per_swath = beams;
  p.swath_deg = 2.0 * half_deg;
  p.spacing = sim::BeamSpacing::equiangular;
  p.rays_per_beam = rays;
  p.detection = mode;
  p.max_range_m = 5000.0;
  p.max_depth_m = 3000.0;
  p.detection_threshold_db = -1000.0;  // no low-SNR rejection unless a test wants it
  return p;
}

/// Installation with the rx array at the reference point and the waterline there.
inline model::Installation plain_installation() {
  model::Installation in;
  in.waterline_z_m = 0.0;
  return in;
}

}  // namespace mbemu::test
