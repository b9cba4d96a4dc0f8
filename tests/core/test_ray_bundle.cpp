#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "src/core/ray.hpp"
#include "src/core/ray_bundle.hpp"
#include "src/core/svp_layers.hpp"
#include "src/core/synthetic_svp.hpp"

using mbemu::core::Ray;
using mbemu::core::RayBundle;
using mbemu::core::RayPoint;
using mbemu::core::SvpLayers;

namespace {

constexpr double kPi = 3.14159265358979323846;

Eigen::Vector3d direction(double theta_rad, double azimuth_rad) {
  return {std::sin(theta_rad) * std::cos(azimuth_rad), std::sin(theta_rad) * std::sin(azimuth_rad),
          std::cos(theta_rad)};
}

/// A profile with irregular layers, one of them 1 mm thin (more bins than the lookup keeps).
SvpLayers irregular_svp() {
  const std::vector<double> z{2.0, 3.0, 3.001, 10.0, 47.5, 48.0, 300.0, 1200.0, 4000.0};
  const std::vector<double> c{1510.0, 1509.0, 1509.0, 1495.0, 1490.0, 1491.0, 1485.0, 1493.0,
                              1540.0};
  return SvpLayers(z, c);
}

void same_point(const RayPoint& a, const RayPoint& b) {
  CHECK(a.depth_m == b.depth_m);
  CHECK(a.h_m == Approx(b.h_m).epsilon(1e-12).margin(1e-9));
  CHECK(a.t_s == Approx(b.t_s).epsilon(1e-12).margin(1e-15));
  CHECK(a.path_m == Approx(b.path_m).epsilon(1e-12).margin(1e-9));
  CHECK(a.theta.rad() == Approx(b.theta.rad()).epsilon(1e-12).margin(1e-12));
}

}  // namespace

TEST_CASE("The constant-time point lookup equals a binary search over the profile", "[core]") {
  std::mt19937_64 rng(3);
  for (const SvpLayers& svp : {mbemu::core::munk_svp(), mbemu::core::dense_munk_svp(1.0, 1000.0),
                               mbemu::core::thermocline_svp(), SvpLayers::constant(1500.0),
                               irregular_svp()}) {
    const auto depth = svp.depth_m();
    std::vector<double> queries{-10.0, 0.0, depth.front(), depth.back(), depth.back() + 1.0, 1e9};
    for (const double d : depth) {
      queries.push_back(d);
      queries.push_back(std::nextafter(d, -1e300));
      queries.push_back(std::nextafter(d, 1e300));
    }
    std::uniform_real_distribution<double> u(depth.front() - 5.0, depth.back() + 5.0);
    for (int k = 0; k < 5000; ++k) queries.push_back(u(rng));
    for (const double q : queries) {
      const auto expected =
          static_cast<std::size_t>(std::upper_bound(depth.begin(), depth.end(), q) - depth.begin());
      INFO("depth " << q);
      REQUIRE(svp.points_above(q) == expected);
    }
  }
}

TEST_CASE("Tables built together equal each ray's own table, for mixed bundles", "[core]") {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> theta(0.0, 89.5 * kPi / 180.0);
  std::uniform_real_distribution<double> az(-kPi, kPi);
  for (const SvpLayers& svp : {mbemu::core::munk_svp(), mbemu::core::thermocline_svp(),
                               mbemu::core::dense_munk_svp(1.0, 1000.0), irregular_svp(),
                               SvpLayers::constant(1500.0)}) {
    for (const double cover_m : {0.5, 40.0, 650.0, 1000.0, 6000.0}) {
      for (const std::size_t count : {std::size_t{1}, std::size_t{7}, RayBundle::kMaxRays}) {
        RayBundle bundle;
        std::vector<Ray> alone(count);
        for (std::size_t k = 0; k < count; ++k) {
          // Mostly one start depth; some rays elsewhere, one invalid (upward), one near
          // horizontal that turns in the profile.
          double z0 = 5.0;
          if (k % 5 == 3) z0 = 47.75;
          Eigen::Vector3d dir = direction(theta(rng), az(rng));
          if (k == 2) dir.z() = -0.5;
          if (k == 4) dir = direction(89.9 * kPi / 180.0, 0.3);
          const Eigen::Vector3d p0(10.0, -3.0, z0);
          const bool ok = bundle[k].init(svp, p0, dir);
          REQUIRE(alone[k].init(svp, p0, dir) == ok);
        }
        bundle.cover_depth(count, cover_m);
        for (std::size_t k = 0; k < count; ++k) {
          if (!alone[k].valid()) {
            CHECK_FALSE(bundle[k].valid());
            continue;
          }
          const double z_end = std::min(alone[k].turning_depth_m(), 7000.0);
          INFO("cover " << cover_m << " ray " << k << " to " << z_end);
          CHECK(bundle[k].turning_depth_m() == alone[k].turning_depth_m());
          // Depths inside the covered part, below it (lazy extension), and the turning point.
          for (int q = 0; q <= 60; ++q) {
            const double z0 = alone[k].start_depth_m();
            const double z = q == 60 ? z_end : z0 + (z_end - z0) * q / 60.0;
            RayPoint a;
            RayPoint b;
            REQUIRE(alone[k].at_depth(z, a));
            REQUIRE(bundle[k].at_depth(z, b));
            same_point(b, a);
            double tan_a = 0.0;
            double tan_b = 0.0;
            const double h_alone = alone[k].h_at_depth(z, &tan_a);
            CHECK(bundle[k].h_at_depth(z, &tan_b) == Approx(h_alone).epsilon(1e-12).margin(1e-9));
            if (std::isfinite(tan_a)) CHECK(tan_b == Approx(tan_a).epsilon(1e-9));
            // The inverse problem (the sonar's), each on its own table.
            RayPoint ta;
            RayPoint tb;
            REQUIRE(alone[k].at_time(a.t_s, ta));
            REQUIRE(bundle[k].at_time(b.t_s, tb));
            CHECK(tb.depth_m == Approx(ta.depth_m).epsilon(1e-12).margin(1e-9));
          }
        }
      }
    }
  }
}

TEST_CASE("Tables that omit the boundaries above a floor answer every query as the full table",
          "[core]") {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> theta(0.0, 80.0 * kPi / 180.0);
  std::uniform_real_distribution<double> az(-kPi, kPi);
  for (const SvpLayers& svp : {mbemu::core::munk_svp(), mbemu::core::thermocline_svp(),
                               mbemu::core::dense_munk_svp(1.0, 1000.0), irregular_svp()}) {
    for (const double floor_m : {30.0, 600.0, 950.0}) {
      const double cover_m = floor_m + 200.0;
      // What is queried first above the floor: a depth, a travel time, a path length.
      for (const int first_query : {0, 1, 2}) {
        RayBundle bundle;
        std::vector<Ray> alone(RayBundle::kMaxRays);
        for (std::size_t k = 0; k < RayBundle::kMaxRays; ++k) {
          const Eigen::Vector3d dir = direction(theta(rng), az(rng));
          const Eigen::Vector3d p0(0.0, 0.0, 5.0);
          REQUIRE(bundle[k].init(svp, p0, dir));
          REQUIRE(alone[k].init(svp, p0, dir));
        }
        bundle.cover_depth(RayBundle::kMaxRays, cover_m, floor_m);
        std::size_t fewer = 0;
        for (std::size_t k = 0; k < RayBundle::kMaxRays; ++k) {
          const double z_end = std::min(alone[k].turning_depth_m(), cover_m);
          if (!(z_end > floor_m + 1.0)) continue;
          INFO("floor " << floor_m << " ray " << k << " first query " << first_query);
          RayPoint a;
          RayPoint b;
          // Below the floor: the same points from the shorter table.
          for (int q = 0; q <= 20; ++q) {
            const double z = floor_m + (z_end - floor_m) * q / 20.0;
            REQUIRE(alone[k].at_depth(z, a));
            REQUIRE(bundle[k].at_depth(z, b));
            same_point(b, a);
          }
          if (bundle[k].table_nodes() < alone[k].table_nodes()) ++fewer;
          // Above it: answered exactly too (the table is rebuilt in full).
          const double z_shallow = 5.0 + 0.37 * (floor_m - 5.0);
          REQUIRE(alone[k].at_depth(z_shallow, a));
          if (first_query == 1) {
            RayPoint ta;
            RayPoint tb;
            REQUIRE(alone[k].at_time(a.t_s, ta));
            REQUIRE(bundle[k].at_time(a.t_s, tb));
            CHECK(tb.depth_m == Approx(ta.depth_m).epsilon(1e-12));
            CHECK(tb.h_m == Approx(ta.h_m).epsilon(1e-12).margin(1e-9));
          } else if (first_query == 2) {
            RayPoint sa;
            RayPoint sb;
            REQUIRE(alone[k].at_path_length(a.path_m, sa));
            REQUIRE(bundle[k].at_path_length(a.path_m, sb));
            CHECK(sb.depth_m == Approx(sa.depth_m).epsilon(1e-12));
            CHECK(sb.t_s == Approx(sa.t_s).epsilon(1e-12));
          } else {
            CHECK(bundle[k].h_at_depth(z_shallow) ==
                  Approx(alone[k].h_at_depth(z_shallow)).epsilon(1e-12));
          }
          REQUIRE(bundle[k].at_depth(z_shallow, b));
          same_point(b, a);
          REQUIRE(alone[k].at_depth(z_end, a));
          REQUIRE(bundle[k].at_depth(z_end, b));
          same_point(b, a);
        }
        // The floor shortens tables where at least two boundaries lie between start and floor.
        const auto between = std::count_if(svp.depth_m().begin(), svp.depth_m().end(),
                                           [&](double z) { return z > 5.0 && z <= floor_m; });
        if (between >= 2) CHECK(fewer > 0);
      }
    }
  }
}
