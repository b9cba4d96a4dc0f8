// DASRM and the fixed-step BVH caster on real survey data with holes: the JD211 BAG (2 m cells,
// about 54 % no-data), against the dense reference on the triangulated surface. Statuses must
// match (hits, holes, rays leaving the grid) and hits agree to 1 cm (DASRM) or to the chord bound.

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>
#include <vector>

#include "src/core/dasrm.hpp"
#include "src/core/fixed_step.hpp"
#include "src/core/synthetic_svp.hpp"
#include "src/geo/terrain.hpp"
#include "tests/core/test_dasrm_cases.hpp"
#include "tests/core/test_mesh_reference.hpp"
#include "tests/test_data.hpp"

using namespace mbemu::core;
using namespace mbemu::test;

TEST_CASE("DASRM and the BVH caster agree with the reference on a real BAG with holes",
          "[core][slow]") {
  MBEMU_REQUIRE_DATA(bag, "terrain/JD211_public_Release_1-4_UTM.bag");
  const mbemu::geo::Terrain terrain = mbemu::geo::load_terrain(bag.string());
  const auto field = terrain.shared_height_field();
  const HeightField& f = *field;
  const DasrmTracer dasrm(field);
  const FixedStepBvhTracer bvh(field);
  auto sd = dasrm.make_scratch();
  auto sb = bvh.make_scratch();
  const SvpLayers svp = thermocline_svp(3000.0);
  const double deg = std::numbers::pi / 180.0;
  double z_min = 1e9;
  double z_max = -1e9;
  for (float z : f.nodes()) {
    if (std::isnan(z)) continue;
    z_min = std::min(z_min, static_cast<double>(z));
    z_max = std::max(z_max, static_cast<double>(z));
  }
  const double g_max = max_gradient_per_s(svp, z_min - 20.0, z_max);

  // Transducer positions over valid nodes, spread through the grid.
  std::vector<Eigen::Vector3d> origins;
  for (std::size_t i = 40; i + 40 < f.rows() && origins.size() < 12; i += 97) {
    for (std::size_t j = 40; j + 40 < f.cols(); j += 131) {
      if (!std::isnan(f.node(i, j))) {
        // Off the node by a fraction of a cell: rays do not run along grid lines, where the
        // hole status of the cells on either side would decide by rounding.
        origins.emplace_back(f.x0_m() + f.cell_m() * (static_cast<double>(i) + 0.37),
                             f.y0_m() + f.cell_m() * (static_cast<double>(j) + 0.61), 2.0);
        break;
      }
    }
  }
  REQUIRE(origins.size() >= 6);
  int seen[4] = {0, 0, 0, 0};
  for (const Eigen::Vector3d& p0 : origins) {
    for (int a = -60; a <= 60; a += 8) {
      for (const double az : {83.0, 31.0}) {
        RayLaunch ray;
        ray.p0_ned = p0;
        const double th = std::abs(a) * deg;
        const double phi = (a < 0 ? az + 180.0 : az) * deg;
        ray.dir_ned = Eigen::Vector3d(std::sin(th) * std::cos(phi), std::sin(th) * std::sin(phi),
                                      std::cos(th));
        const Hit want = triangulated_reference(f, svp, ray);
        const Hit d = dasrm.trace(ray, svp, *sd);
        const Hit b = bvh.trace(ray, svp, *sb);
        INFO("origin (" << p0.x() << ", " << p0.y() << "), angle " << a << ", azimuth " << az);
        REQUIRE(static_cast<int>(d.status) == static_cast<int>(want.status));
        REQUIRE(static_cast<int>(b.status) == static_cast<int>(want.status));
        ++seen[static_cast<int>(want.status)];
        if (!want.ok()) continue;
        CHECK((d.p_ned - want.p_ned).norm() < 0.01);
        CHECK(std::abs(d.t_oneway_s - want.t_oneway_s) < 1e-6 * want.t_oneway_s);
        // The seabed (51-53 m) lies in the thermocline (gradients up to 1.4 /s): a 20 m chord
        // sags up to L^2 p g / 8 from the arc, which moves a hit on the nearly flat seabed by
        // sag / cos(theta) at most.
        const double p = std::sin(th) / svp.speed_at(p0.z());
        const double sag_m = 20.0 * 20.0 * p * g_max / 8.0;
        CHECK((b.p_ned - want.p_ned).norm() <= sag_m / std::max(std::cos(want.theta.rad()), 0.1) + 1e-3);
      }
    }
  }
  CHECK(seen[static_cast<int>(HitStatus::hit)] > 50);
  CHECK(seen[static_cast<int>(HitStatus::hole)] > 5);
}
