#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "src/core/hasrm.hpp"
#include "src/core/pyramid.hpp"
#include "src/core/synthetic_svp.hpp"
#include "src/core/synthetic_terrain.hpp"
#include "src/core/tracer.hpp"
#include "tests/core/reference_tracer.hpp"

using namespace mbemu::core;
using mbemu::test::reference_trace;

namespace {

constexpr double kPi = 3.14159265358979323846;
double deg2rad(double deg) { return deg * kPi / 180.0; }

RayLaunch launch(const Eigen::Vector3d& p0, double theta_deg, double az_deg) {
  const double t = deg2rad(theta_deg);
  const double a = deg2rad(az_deg);
  return {p0, Eigen::Vector3d(std::sin(t) * std::cos(a), std::sin(t) * std::sin(a), std::cos(t))};
}

const char* status_name(HitStatus s) {
  switch (s) {
    case HitStatus::hit: return "hit";
    case HitStatus::turned: return "turned";
    case HitStatus::out_of_grid: return "out_of_grid";
    case HitStatus::hole: return "hole";
  }
  return "?";
}

/// HASRM against the dense reference for one ray: same status; a hit within 1 cm and 1e-6
/// relative time, lying on the terrain.
void compare(const HasrmTracer& tracer, const SvpLayers& svp, const RayLaunch& ray,
             TraceScratch& scratch) {
  const Hit got = tracer.trace(ray, svp, scratch);
  const Hit ref = reference_trace(tracer.field(), svp, ray);
  INFO("dir " << ray.dir_ned.transpose() << " hasrm " << status_name(got.status) << " "
              << got.p_ned.transpose() << " reference " << status_name(ref.status) << " "
              << ref.p_ned.transpose());
  REQUIRE(got.status == ref.status);
  if (!ref.ok()) {
    CHECK(std::isnan(got.t_oneway_s));
    return;
  }
  CHECK((got.p_ned - ref.p_ned).norm() < 0.01);
  CHECK(std::fabs(got.t_oneway_s - ref.t_oneway_s) < 1e-6 * ref.t_oneway_s);
  CHECK(std::fabs(got.path_m - ref.path_m) < 0.01);
  CHECK(std::fabs(got.theta.rad() - ref.theta.rad()) < 1e-4);
  // The reported point lies on the bilinear surface.
  CHECK(std::fabs(got.p_ned.z() - tracer.field().depth_at(got.p_ned.x(), got.p_ned.y())) < 1e-6);
}

struct Scene {
  std::string name;
  HeightField field;
};

std::vector<Scene> scenes(const GridSpec& g) {
  const double yc = g.centre_y_m();
  std::vector<Scene> out;
  out.push_back({"flat", flat_terrain(g, 150.0)});
  out.push_back({"slope", slope_terrain(g, 150.0, 0.1, -0.25)});
  out.push_back({"rough", rough_terrain(g, 150.0, 25.0, 7)});
  out.push_back({"seamount", seamount_terrain(g, 300.0, 220.0, 250.0)});
  out.push_back({"canyon wall", canyon_wall_terrain(g, 100.0, 320.0, yc + 150.0, 4.0)});
  out.push_back({"thin ridge", thin_ridge_terrain(g, 200.0, 80.0, yc + 100.0)});
  return out;
}

}  // namespace

TEST_CASE("HASRM agrees with the dense reference on every kind of terrain", "[core]") {
  const int which_svp = GENERATE(0, 1);
  const SvpLayers svp = which_svp == 0 ? munk_svp() : thermocline_svp();
  GridSpec g;
  g.rows_north = 161;
  g.cols_east = 181;
  g.cell_m = 10.0;
  g.x0_m = 1000.0;
  g.y0_m = -500.0;
  for (const Scene& scene : scenes(g)) {
    DYNAMIC_SECTION(scene.name << (which_svp == 0 ? " munk" : " thermocline")) {
      const HasrmTracer tracer(scene.field);
      auto scratch = tracer.make_scratch();
      const Eigen::Vector3d p0(g.centre_x_m() + 3.3, g.centre_y_m() - 1.7, 6.0);
      for (const double theta : {0.0, 4.0, 17.0, 33.0, 45.0, 58.0, 66.0}) {
        for (const double az : {90.0, 270.0, 20.0, 200.0}) {
          compare(tracer, svp, launch(p0, theta, az), *scratch);
        }
      }
    }
  }
}

TEST_CASE("HASRM agrees with the dense reference at 1000 m depth", "[core][slow]") {
  const SvpLayers svp = munk_svp();
  GridSpec g;
  g.rows_north = 141;
  g.cols_east = 441;
  g.cell_m = 10.0;
  const HasrmTracer tracer(rough_terrain(g, 1000.0, 40.0, 11));
  auto scratch = tracer.make_scratch();
  const Eigen::Vector3d p0(g.centre_x_m(), g.centre_y_m(), 5.0);
  for (const double theta : {0.0, 20.0, 45.0, 60.0}) {
    compare(tracer, svp, launch(p0, theta, 90.0), *scratch);
  }
}

TEST_CASE("Grazing rays over a thin ridge and a steep wall find the first contact", "[core]") {
  const SvpLayers svp = thermocline_svp();
  GridSpec g;
  g.rows_north = 41;
  g.cols_east = 201;
  g.cell_m = 5.0;
  const double yc = g.centre_y_m();
  const Eigen::Vector3d p0(g.centre_x_m(), yc, 2.0);
  const HasrmTracer ridge(thin_ridge_terrain(g, 60.0, 30.0, yc + 150.0));
  const HasrmTracer wall(canyon_wall_terrain(g, 20.0, 80.0, yc + 200.0, 0.5));
  auto s1 = ridge.make_scratch();
  auto s2 = wall.make_scratch();
  // Launch angles sweeping through the ones that just clip the ridge top at 30 m.
  for (double theta = 74.0; theta <= 82.0; theta += 0.5) {
    compare(ridge, svp, launch(p0, theta, 90.0), *s1);
    compare(wall, svp, launch(p0, theta, 90.0), *s2);
  }
}

TEST_CASE("Holes and the grid's edge end a ray without a hit", "[core]") {
  const SvpLayers svp = munk_svp();
  GridSpec g;
  g.rows_north = 101;
  g.cols_east = 101;
  g.cell_m = 10.0;
  HeightField base = flat_terrain(g, 200.0);
  std::vector<float> depth = base.nodes();
  // A no-data patch 300..400 m east of the western edge, all along north.
  for (std::size_t i = 0; i < g.rows_north; ++i) {
    for (std::size_t j = 30; j <= 40; ++j) depth[i * g.cols_east + j] = std::numeric_limits<float>::quiet_NaN();
  }
  const HasrmTracer tracer(HeightField(g.rows_north, g.cols_east, 0.0, 0.0, 10.0, depth));
  auto scratch = tracer.make_scratch();
  const Eigen::Vector3d p0(500.0, 600.0, 5.0);
  // West over the patch (at most 118 m deep over the 200 m hole top) to a hit beyond it; west
  // at 50 degrees down into it: hole; east: a hit; steep east: off the grid.
  const Hit over = tracer.trace(launch(p0, 70.0, 270.0), svp, *scratch);
  CHECK(over.status == HitStatus::hit);
  CHECK(over.p_ned.y() < 290.0);
  CHECK(tracer.trace(launch(p0, 50.0, 270.0), svp, *scratch).status == HitStatus::hole);
  CHECK(tracer.trace(launch(p0, 40.0, 90.0), svp, *scratch).status == HitStatus::hit);
  const Hit off = tracer.trace(launch(p0, 75.0, 90.0), svp, *scratch);
  CHECK(off.status == HitStatus::out_of_grid);
  CHECK(std::isnan(off.p_ned.x()));
  CHECK(std::isnan(off.t_oneway_s));
  // A ray starting above the hole, or off the grid.
  CHECK(tracer.trace(launch(Eigen::Vector3d(500.0, 350.0, 5.0), 0.0, 0.0), svp, *scratch).status ==
        HitStatus::hole);
  CHECK(tracer.trace(launch(Eigen::Vector3d(-5.0, 350.0, 5.0), 10.0, 0.0), svp, *scratch).status ==
        HitStatus::out_of_grid);
  for (const double theta : {10.0, 50.0, 65.0, 72.0, 75.0}) {
    for (const double az : {270.0, 90.0, 250.0}) compare(tracer, svp, launch(p0, theta, az), *scratch);
  }
}

TEST_CASE("Rays that turn before the seabed are reported as turned", "[core]") {
  // Strong positive gradient: rays beyond about 60 degrees turn above 400 m.
  const std::vector<double> z{0.0, 2000.0};
  const std::vector<double> c{1480.0, 1680.0};
  const SvpLayers svp(z, c);
  GridSpec g;
  g.rows_north = 601;
  g.cols_east = 601;
  g.cell_m = 10.0;
  const HasrmTracer tracer(flat_terrain(g, 400.0));
  auto scratch = tracer.make_scratch();
  // At 80 degrees the ray turns at about 233 m depth, 2.6 km out: inside the 6 km grid.
  const Eigen::Vector3d p0(3000.0, 3000.0, 5.0);
  const Hit turned = tracer.trace(launch(p0, 80.0, 45.0), svp, *scratch);
  CHECK(turned.status == HitStatus::turned);
  CHECK(std::isnan(turned.t_oneway_s));
  for (const double theta : {30.0, 60.0, 66.0, 70.0, 80.0}) compare(tracer, svp, launch(p0, theta, 45.0), *scratch);
}

TEST_CASE("Every pyramid level bounds the bilinear surface over its footprint", "[core]") {
  GridSpec g;
  g.rows_north = 77;  // odd sizes: clipped cells at the far edges
  g.cols_east = 50;
  g.cell_m = 3.0;
  const HeightField field = rough_terrain(g, 500.0, 60.0, 3);
  const MinPyramid pyr(field);
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  REQUIRE(pyr.rows(pyr.levels() - 1) == 1);
  REQUIRE(pyr.cols(pyr.levels() - 1) == 1);
  for (std::size_t level = 0; level < pyr.levels(); ++level) {
    const double size = std::ldexp(1.0, static_cast<int>(level));
    for (std::size_t i = 0; i < pyr.rows(level); ++i) {
      for (std::size_t j = 0; j < pyr.cols(level); ++j) {
        const double bound = pyr.bound(level, i, j);
        // Footprint in level-0 cell units, clipped to the grid.
        const double u0 = static_cast<double>(i) * size;
        const double u1 = std::min(u0 + size, static_cast<double>(g.rows_north - 1));
        const double v0 = static_cast<double>(j) * size;
        const double v1 = std::min(v0 + size, static_cast<double>(g.cols_east - 1));
        // The bound is the footprint's shallowest node, far edges included (brute force).
        double node_min = std::numeric_limits<double>::infinity();
        for (auto a = static_cast<std::size_t>(u0); a <= static_cast<std::size_t>(u1); ++a) {
          for (auto b = static_cast<std::size_t>(v0); b <= static_cast<std::size_t>(v1); ++b) {
            node_min = std::min(node_min, static_cast<double>(field.node(a, b)));
          }
        }
        CHECK(bound == node_min);
        for (int k = 0; k < 20; ++k) {
          const double x = g.x0_m + g.cell_m * (u0 + (u1 - u0) * unit(rng));
          const double y = g.y0_m + g.cell_m * (v0 + (v1 - v0) * unit(rng));
          REQUIRE(field.depth_at(x, y) >= bound);
        }
      }
    }
  }
  // Terrain and pyramid together within 1.5 times the float grid.
  const double grid_bytes = static_cast<double>(field.nodes().size() * sizeof(float));
  CHECK(static_cast<double>(pyr.memory_bytes()) + grid_bytes <= 1.5 * grid_bytes);
}

TEST_CASE("A hole bounds every pyramid level above it at the grid's shallowest valid depth",
          "[core]") {
  GridSpec g;
  g.rows_north = 33;
  g.cols_east = 33;
  std::vector<float> depth = flat_terrain(g, 100.0).nodes();
  depth[17 * 33 + 9] = std::numeric_limits<float>::quiet_NaN();
  depth[30 * 33 + 30] = 80.0F;  // the shallowest valid node, far from the hole
  const HeightField field(33, 33, 0.0, 0.0, 10.0, depth);
  const MinPyramid pyr(field);
  CHECK(pyr.hole_top_m() == 80.0F);
  const auto holds = [](std::size_t i, std::size_t j, std::size_t size, std::size_t ni,
                        std::size_t nj) {
    return ni >= i * size && ni <= (i + 1) * size && nj >= j * size && nj <= (j + 1) * size;
  };
  for (std::size_t level = 1; level < pyr.levels(); ++level) {
    const std::size_t size = std::size_t{1} << level;
    // Every cell whose footprint (far edges included) holds node (17, 9) or node (30, 30).
    for (std::size_t i = 0; i < pyr.rows(level); ++i) {
      for (std::size_t j = 0; j < pyr.cols(level); ++j) {
        const bool shallow = holds(i, j, size, 17, 9) || holds(i, j, size, 30, 30);
        CHECK(pyr.bound(level, i, j) == (shallow ? 80.0F : 100.0F));
      }
    }
  }
  CHECK(pyr.is_hole(16, 8));
  CHECK(pyr.cell_min(16, 8) == 80.0F);
  CHECK_FALSE(pyr.is_hole(15, 8));
  CHECK(pyr.cell_min(15, 8) == 100.0F);
}

TEST_CASE("trace_batch gives the same hits as tracing one ray at a time", "[core]") {
  const SvpLayers svp = munk_svp();
  GridSpec g;
  g.rows_north = 201;
  g.cols_east = 201;
  const HasrmTracer tracer(rough_terrain(g, 300.0, 30.0, 5));
  std::vector<RayLaunch> rays;
  const Eigen::Vector3d p0(g.centre_x_m(), g.centre_y_m(), 5.0);
  for (int b = 0; b < 128; ++b) {
    for (int r = 0; r < 9; ++r) {
      const double theta = -70.0 + 140.0 * b / 127.0 + 0.1 * (r % 3 - 1);
      const double az = 90.0 + 0.1 * (r / 3 - 1);
      rays.push_back(launch(p0, std::fabs(theta), theta < 0 ? az + 180.0 : az));
    }
  }
  std::vector<Hit> one(rays.size());
  auto scratch = tracer.make_scratch();
  for (std::size_t k = 0; k < rays.size(); ++k) one[k] = tracer.trace(rays[k], svp, *scratch);
  for (const unsigned threads : {1U, 2U, 0U, 2U, 5U}) {
    std::vector<Hit> batch(rays.size());
    trace_batch(tracer, svp, rays, batch, threads);
    for (std::size_t k = 0; k < rays.size(); ++k) {
      REQUIRE(batch[k].status == one[k].status);
      if (one[k].ok()) {
        REQUIRE(batch[k].p_ned == one[k].p_ned);
        REQUIRE(batch[k].t_oneway_s == one[k].t_oneway_s);
      }
    }
  }
  std::size_t hits = 0;
  for (const Hit& h : one) hits += h.ok() ? 1 : 0;
  CHECK(hits > rays.size() / 2);
}

TEST_CASE("trace_many over mixed rays (start depths, invalid, turning) equals trace one by one",
          "[core]") {
  const SvpLayers svp = thermocline_svp();
  GridSpec g;
  g.rows_north = 151;
  g.cols_east = 151;
  const HasrmTracer tracer(rough_terrain(g, 200.0, 40.0, 9));
  std::vector<RayLaunch> rays;
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> theta(0.0, 89.0);
  std::uniform_real_distribution<double> az(0.0, 360.0);
  for (int k = 0; k < 100; ++k) {
    // Runs of one start depth broken by others, some rays upward (invalid) or grazing.
    const double z0 = k % 7 == 0 ? 30.0 : (k % 11 == 0 ? 2.0 : 6.0);
    RayLaunch r = launch(Eigen::Vector3d(g.centre_x_m(), g.centre_y_m(), z0), theta(rng), az(rng));
    if (k % 13 == 0) r.dir_ned.z() = -r.dir_ned.z();
    if (k % 17 == 0) r = launch(r.p0_ned, 89.99, az(rng));
    rays.push_back(r);
  }
  auto scratch = tracer.make_scratch();
  std::vector<Hit> one(rays.size());
  for (std::size_t k = 0; k < rays.size(); ++k) one[k] = tracer.trace(rays[k], svp, *scratch);
  std::vector<Hit> many(rays.size());
  tracer.trace_many(rays, svp, many, *scratch);
  std::size_t hits = 0;
  std::size_t others = 0;
  for (std::size_t k = 0; k < rays.size(); ++k) {
    INFO("ray " << k);
    REQUIRE(many[k].status == one[k].status);
    if (one[k].ok()) {
      ++hits;
      CHECK(many[k].p_ned == one[k].p_ned);
      CHECK(many[k].t_oneway_s == one[k].t_oneway_s);
      CHECK(many[k].path_m == one[k].path_m);
      compare(tracer, svp, rays[k], *scratch);
    } else {
      ++others;
    }
  }
  CHECK(hits > 50);
  CHECK(others >= 8);  // the upward rays at least
}

TEST_CASE("Random rays over steep random relief find the same first contact as the reference",
          "[core]") {
  const int which_svp = GENERATE(0, 1);
  const SvpLayers svp = which_svp == 0 ? munk_svp() : thermocline_svp();
  GridSpec g;
  g.rows_north = 121;
  g.cols_east = 121;
  g.cell_m = 10.0;
  // +/- 70 m of relief on 10 m cells: slopes well beyond 45 degrees at the finest octaves.
  const HasrmTracer tracer(rough_terrain(g, 160.0, 70.0, 99 + static_cast<unsigned>(which_svp)));
  auto scratch = tracer.make_scratch();
  std::mt19937_64 rng(1234 + static_cast<unsigned>(which_svp));
  std::uniform_real_distribution<double> pos(400.0, 800.0);
  std::uniform_real_distribution<double> depth(1.0, 20.0);
  std::uniform_real_distribution<double> theta(0.0, 78.0);
  std::uniform_real_distribution<double> az(0.0, 360.0);
  for (int k = 0; k < 120; ++k) {
    const Eigen::Vector3d p0(pos(rng), pos(rng), depth(rng));
    compare(tracer, svp, launch(p0, theta(rng), az(rng)), *scratch);
  }
}

TEST_CASE("HASRM stays exact through a dense 1 m CTD cast", "[core]") {
  // 1000 layers of 1 m: rounding must not accumulate across the layer table.
  const SvpLayers svp = dense_munk_svp(1.0, 1000.0);
  GridSpec g;
  g.rows_north = 61;
  g.cols_east = 161;
  g.cell_m = 10.0;
  const HasrmTracer tracer(rough_terrain(g, 400.0, 30.0, 21));
  auto scratch = tracer.make_scratch();
  const Eigen::Vector3d p0(g.centre_x_m(), g.centre_y_m(), 4.5);
  for (const double theta : {0.0, 12.0, 35.0, 55.0, 62.0}) {
    compare(tracer, svp, launch(p0, theta, 90.0), *scratch);
    compare(tracer, svp, launch(p0, theta, 270.0), *scratch);
  }
}
