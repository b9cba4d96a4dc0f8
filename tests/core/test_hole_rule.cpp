// The hole rule shared by every intersection method (docs/engine.md, "hole"): a no-data cell is
// unknown seabed from the grid's shallowest valid depth down. A ray crossing above that depth
// goes on and hits the seabed beyond; one that reaches it over the hole reports hole. HASRM,
// DASRM, the fixed-step BVH caster and both dense references against straight-ray geometry.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <memory>
#include <numbers>
#include <vector>

#include "src/core/dasrm.hpp"
#include "src/core/fixed_step.hpp"
#include "src/core/hasrm.hpp"
#include "src/core/hole_map.hpp"
#include "src/core/svp_layers.hpp"
#include "tests/core/reference_tracer.hpp"
#include "tests/core/test_mesh_reference.hpp"

using namespace mbemu::core;

namespace {

constexpr double kSeabedM = 50.0;
constexpr double kCellM = 10.0;
constexpr std::size_t kNodes = 101;
// No-data nodes in columns 40..50: hole cells span y 390..510 m over the whole grid.
constexpr double kHoleStartYM = 390.0;
constexpr double kHoleEndYM = 510.0;

std::shared_ptr<const HeightField> flat_with_hole() {
  std::vector<float> z(kNodes * kNodes, static_cast<float>(kSeabedM));
  for (std::size_t i = 0; i < kNodes; ++i)
    for (std::size_t j = 40; j <= 50; ++j) z[i * kNodes + j] = std::numeric_limits<float>::quiet_NaN();
  return std::make_shared<const HeightField>(kNodes, kNodes, 0.0, 0.0, kCellM, std::move(z));
}

/// Iso-velocity water: rays are straight lines.
SvpLayers iso_svp() {
  const std::vector<double> depth = {0.0, 500.0};
  const std::vector<double> speed = {1500.0, 1500.0};
  return {depth, speed};
}

/// A ray due east from (500, 300, 5) m at theta_deg from the vertical.
RayLaunch east_ray(double theta_deg) {
  const double t = theta_deg * std::numbers::pi / 180.0;
  return {Eigen::Vector3d(500.0, 300.0, 5.0), Eigen::Vector3d(0.0, std::sin(t), std::cos(t))};
}

/// Every method's answer for one ray: HASRM, DASRM, fixed-step BVH, bilinear and triangulated
/// dense references.
std::vector<Hit> all_methods(const std::shared_ptr<const HeightField>& field, const SvpLayers& svp,
                             const RayLaunch& ray) {
  const HasrmTracer hasrm(field);
  const DasrmTracer dasrm(field);
  const FixedStepBvhTracer bvh(field);
  auto sh = hasrm.make_scratch();
  auto sd = dasrm.make_scratch();
  auto sb = bvh.make_scratch();
  return {hasrm.trace(ray, svp, *sh), dasrm.trace(ray, svp, *sd), bvh.trace(ray, svp, *sb),
          mbemu::test::reference_trace(*field, svp, ray),
          mbemu::test::triangulated_reference(*field, svp, ray)};
}

}  // namespace

TEST_CASE("The hole top is the shallowest valid node of the grid", "[core]") {
  const auto field = flat_with_hole();
  CHECK(HoleMap(*field).hole_top_m() == kSeabedM);
  std::vector<float> z(field->nodes().begin(), field->nodes().end());
  z[3 * kNodes + 7] = 31.5F;
  CHECK(HoleMap(HeightField(kNodes, kNodes, 0.0, 0.0, kCellM, z)).hole_top_m() == 31.5);
  std::vector<float> none(4, std::numeric_limits<float>::quiet_NaN());
  CHECK(hole_top_depth_m(HeightField(2, 2, 0.0, 0.0, kCellM, none)) ==
        -std::numeric_limits<double>::infinity());
}

TEST_CASE("A ray 20 m above a hole in a 50 m flat field hits the seabed beyond it; one that "
          "descends into the hole reports hole",
          "[core]") {
  const auto field = flat_with_hole();
  const SvpLayers svp = iso_svp();
  const char* names[] = {"hasrm", "dasrm", "bvh", "reference", "triangulated reference"};

  // 84 degrees: over the last hole cell edge (y 510 m) the ray is at 5 + 210 / tan(84 deg) =
  // 27.1 m, more than 20 m above the 50 m hole top; it reaches 50 m at y = 300 + 45 tan(84 deg).
  const double theta = 84.0 * std::numbers::pi / 180.0;
  const double z_over_hole_end = 5.0 + (kHoleEndYM - 300.0) / std::tan(theta);
  REQUIRE(z_over_hole_end <= kSeabedM - 20.0);
  const double y_hit = 300.0 + (kSeabedM - 5.0) * std::tan(theta);
  REQUIRE(y_hit > kHoleEndYM);
  const double path_m = (kSeabedM - 5.0) / std::cos(theta);
  const std::vector<Hit> over = all_methods(field, svp, east_ray(84.0));
  for (std::size_t k = 0; k < over.size(); ++k) {
    INFO(names[k]);
    REQUIRE(over[k].status == HitStatus::hit);
    CHECK(std::fabs(over[k].p_ned.x() - 500.0) < 1e-6);
    CHECK(std::fabs(over[k].p_ned.y() - y_hit) < 0.01);
    CHECK(std::fabs(over[k].p_ned.z() - kSeabedM) < 0.01);
    CHECK(std::fabs(over[k].path_m - path_m) < 0.01);
    CHECK(std::fabs(over[k].t_oneway_s - path_m / 1500.0) < 1e-6);
  }

  // 70 degrees: the ray would reach 50 m at y = 300 + 45 tan(70 deg) = 423.6 m, over the hole.
  const double y_into = 300.0 + (kSeabedM - 5.0) * std::tan(70.0 * std::numbers::pi / 180.0);
  REQUIRE(y_into > kHoleStartYM);
  REQUIRE(y_into < kHoleEndYM);
  const std::vector<Hit> into = all_methods(field, svp, east_ray(70.0));
  for (std::size_t k = 0; k < into.size(); ++k) {
    INFO(names[k]);
    CHECK(into[k].status == HitStatus::hole);
    CHECK(std::isnan(into[k].t_oneway_s));
  }

  // Straight down over the hole, and starting over it below the hole top: hole at once.
  for (const double z0 : {5.0, 50.0, 60.0}) {
    const RayLaunch down{Eigen::Vector3d(500.0, 450.0, z0), Eigen::Vector3d(0.0, 0.0, 1.0)};
    const std::vector<Hit> got = all_methods(field, svp, down);
    for (std::size_t k = 0; k < got.size(); ++k) {
      INFO(names[k] << " from " << z0 << " m");
      CHECK(got[k].status == HitStatus::hole);
    }
  }
}

TEST_CASE("A ray that would turn above the seabed but leaves the grid first is out_of_grid in "
          "every method, the triangulated reference included",
          "[core]") {
  // Flat 50 m over 1 km; speed 1500 m/s at the surface rising 1.2 /s to 1560 m/s at 50 m.
  // A ray launched 80 degrees from the vertical (p = sin 80 / 1500) turns where c = 1 / p,
  // 19.3 m deep, 220 m (R cos 80, R = 1 / (p g) = 1269 m) from its start: above the seabed.
  std::vector<float> z(kNodes * kNodes, static_cast<float>(kSeabedM));
  const auto field = std::make_shared<const HeightField>(kNodes, kNodes, 0.0, 0.0, kCellM, std::move(z));
  const std::vector<double> depth = {0.0, 50.0, 500.0};
  const std::vector<double> speed = {1500.0, 1560.0, 1560.0};
  const SvpLayers svp(depth, speed);
  const double t = 80.0 * std::numbers::pi / 180.0;
  const char* names[] = {"hasrm", "dasrm", "bvh", "reference", "triangulated reference"};
  // 10 m from the east edge (y = 1000 m), heading east: it leaves the grid before it turns.
  const RayLaunch near_edge{Eigen::Vector3d(500.0, 990.0, 5.0), Eigen::Vector3d(0.0, std::sin(t), std::cos(t))};
  const std::vector<Hit> out = all_methods(field, svp, near_edge);
  for (std::size_t k = 0; k < out.size(); ++k) {
    INFO(names[k]);
    CHECK(out[k].status == HitStatus::out_of_grid);
  }
  // From the middle it turns inside the grid.
  const RayLaunch middle{Eigen::Vector3d(500.0, 300.0, 5.0), Eigen::Vector3d(0.0, std::sin(t), std::cos(t))};
  const std::vector<Hit> turns = all_methods(field, svp, middle);
  for (std::size_t k = 0; k < turns.size(); ++k) {
    INFO(names[k]);
    CHECK(turns[k].status == HitStatus::turned);
  }
}
