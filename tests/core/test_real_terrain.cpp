// HASRM on real survey grids (loaded by src/geo), against the dense reference.

#include <catch2/catch.hpp>

#include <cmath>
#include <string>

#include "src/core/hasrm.hpp"
#include "src/core/synthetic_svp.hpp"
#include "src/geo/terrain.hpp"
#include "tests/core/reference_tracer.hpp"
#include "tests/test_data.hpp"

using namespace mbemu::core;

namespace {

constexpr double kPi = 3.14159265358979323846;

/// The node nearest the grid's centre whose depth exceeds min_depth_m and whose neighbourhood
/// holds no hole, scanning outwards ring by ring.
bool water_near_centre(const HeightField& f, double min_depth_m, Eigen::Vector3d& p0) {
  const auto ci = static_cast<long>(f.rows() / 2);
  const auto cj = static_cast<long>(f.cols() / 2);
  const long max_ring = static_cast<long>(std::max(f.rows(), f.cols()) / 2);
  for (long r = 0; r < max_ring; ++r) {
    for (long i = ci - r; i <= ci + r; ++i) {
      for (long j = cj - r; j <= cj + r; ++j) {
        if (i < 1 || j < 1 || i + 2 >= static_cast<long>(f.rows()) ||
            j + 2 >= static_cast<long>(f.cols())) {
          continue;
        }
        const double x = f.x0_m() + (static_cast<double>(i) + 0.5) * f.cell_m();
        const double y = f.y0_m() + (static_cast<double>(j) + 0.5) * f.cell_m();
        const double d = f.depth_at(x, y);
        if (std::isfinite(d) && d > min_depth_m) {
          p0 = Eigen::Vector3d(x, y, 3.0);
          return true;
        }
      }
    }
  }
  return false;
}

/// A fan across the line heading north: angles from -65 to 65 degrees.
void fan_matches_reference(const HeightField& field, int beams, std::size_t& hits,
                           std::size_t& holes) {
  const SvpLayers svp = munk_svp();
  const HasrmTracer tracer(field);
  auto scratch = tracer.make_scratch();
  Eigen::Vector3d p0;
  REQUIRE(water_near_centre(field, 10.0, p0));
  for (int b = 0; b < beams; ++b) {
    const double a = (-65.0 + 130.0 * b / (beams - 1)) * kPi / 180.0;
    const RayLaunch ray{p0, Eigen::Vector3d(0.02, std::sin(a), std::cos(a))};
    const Hit got = tracer.trace(ray, svp, *scratch);
    const Hit ref = mbemu::test::reference_trace(field, svp, ray);
    INFO("beam " << b << " hasrm " << static_cast<int>(got.status) << " " << got.p_ned.transpose()
                 << " reference " << static_cast<int>(ref.status) << " " << ref.p_ned.transpose());
    REQUIRE(got.status == ref.status);
    if (ref.ok()) {
      ++hits;
      CHECK((got.p_ned - ref.p_ned).norm() < 0.01);
      CHECK(std::fabs(got.t_oneway_s - ref.t_oneway_s) < 1e-6 * ref.t_oneway_s);
      CHECK(std::fabs(got.p_ned.z() - field.depth_at(got.p_ned.x(), got.p_ned.y())) < 1e-6);
    }
    if (ref.status == HitStatus::hole) ++holes;
  }
}

}  // namespace

TEST_CASE("A fan over the JD211 BAG survey (with holes) matches the dense reference", "[core]") {
  MBEMU_REQUIRE_DATA(bag, "terrain/JD211_public_Release_1-4_UTM.bag");
  const mbemu::geo::Terrain terrain = mbemu::geo::load_terrain(bag.string());
  const HeightField& field = terrain.height_field();
  std::size_t holes_in_grid = 0;
  for (const float d : field.nodes()) holes_in_grid += std::isnan(d) ? 1 : 0;
  CHECK(holes_in_grid > 0);
  std::size_t hits = 0;
  std::size_t holes = 0;
  fan_matches_reference(field, 41, hits, holes);
  CHECK(hits > 20);
}

TEST_CASE("A fan over the Hawaii grid (geographic, resampled) matches the dense reference",
          "[core]") {
  MBEMU_REQUIRE_DATA(tif, "terrain/hawaii.tif");
  const mbemu::geo::Terrain terrain = mbemu::geo::load_terrain(tif.string());
  std::size_t hits = 0;
  std::size_t holes = 0;
  fan_matches_reference(terrain.height_field(), 7, hits, holes);
  CHECK(hits > 3);
}
