#pragma once
// Tests only: the scenes the baseline tests share (terrain families, profiles, ray fans, a scene
// that produces every miss status). Terrains from the engine's synthetic_terrain generators.

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include "src/core/height_field.hpp"
#include "src/core/svp_layers.hpp"
#include "src/core/synthetic_svp.hpp"
#include "src/core/synthetic_terrain.hpp"
#include "src/core/tracer.hpp"

namespace mbemu::test {

struct TerrainCase {
  std::string name;
  std::shared_ptr<const core::HeightField> field;
  /// Every cell planar (z00 + z11 = z01 + z10): the triangulation equals the bilinear surface.
  bool cell_planar = false;
};

struct SvpCase {
  std::string name;
  core::SvpLayers svp;
};

/// 121 x 121 nodes, 10 m cells (1.2 km square, centre at (600, 600)), shallow enough that the
/// dense references stay fast.
inline std::vector<TerrainCase> baseline_terrains() {
  using namespace core;
  GridSpec g;
  g.rows_north = 121;
  g.cols_east = 121;
  g.cell_m = 10.0;
  auto mk = [](HeightField f) { return std::make_shared<const HeightField>(std::move(f)); };
  return {
      {"flat", mk(flat_terrain(g, 150.0)), true},
      {"sloped", mk(slope_terrain(g, 150.0, 0.08, -0.05)), true},
      {"rough", mk(rough_terrain(g, 150.0, 15.0, 42)), false},
      {"seamount", mk(seamount_terrain(g, 220.0, 120.0, 150.0)), false},
      {"canyon wall", mk(canyon_wall_terrain(g, 120.0, 220.0, 700.0, 30.0)), true},
      {"thin ridge", mk(thin_ridge_terrain(g, 200.0, 60.0, 680.0)), true},
  };
}

inline std::vector<SvpCase> baseline_svps() {
  return {{"deep-water Munk (50 layers)", core::munk_svp(51, 5000.0)},
          {"strong thermocline", core::thermocline_svp(3000.0)},
          {"isovelocity", core::SvpLayers::constant(1500.0)}};
}

/// An across-track fan (-65..65 deg every 5 deg) and a dozen rays at other azimuths, from a
/// transducer 5 m deep near the grid's centre.
inline std::vector<core::RayLaunch> baseline_fan(const core::HeightField& f) {
  const double cx = f.x0_m() + 0.5 * f.cell_m() * static_cast<double>(f.rows() - 1) - 3.3;
  const double cy = f.y0_m() + 0.5 * f.cell_m() * static_cast<double>(f.cols() - 1) + 1.7;
  const double deg = std::numbers::pi / 180.0;
  std::vector<core::RayLaunch> rays;
  for (int a = -65; a <= 65; a += 5) {
    core::RayLaunch r;
    r.p0_ned = Eigen::Vector3d(cx, cy, 5.0);
    r.dir_ned = Eigen::Vector3d(0.0, std::sin(a * deg), std::cos(a * deg));
    rays.push_back(r);
  }
  for (int k = 0; k < 12; ++k) {
    const double az = (17.0 + 29.0 * k) * deg;
    const double th = (8.0 + 4.5 * k) * deg;
    core::RayLaunch r;
    r.p0_ned = Eigen::Vector3d(cx, cy, 5.0);
    r.dir_ned = Eigen::Vector3d(std::sin(th) * std::cos(az), std::sin(th) * std::sin(az),
                                std::cos(th));
    rays.push_back(r);
  }
  return rays;
}

/// Largest |gradient| (1/s) of the profile's layers that overlap depths [z_top, z_bottom]: with
/// the launch's Snell parameter p it bounds a ray's curvature p |g| there (the chord-sag bound of
/// the fixed-step caster).
inline double max_gradient_per_s(const core::SvpLayers& svp, double z_top, double z_bottom) {
  double g = 0.0;
  const auto d = svp.depth_m();
  const auto k = svp.gradient_per_s();
  for (std::size_t i = 0; i < k.size(); ++i)
    if (d[i + 1] >= z_top && d[i] <= z_bottom) g = std::max(g, std::abs(k[i]));
  return g;
}

/// A small flat grid (400 m square, 60 m deep) with a no-data patch, in water with a strong
/// positive gradient, and rays that hit, turn, leave the grid and meet the hole.
struct StatusCase {
  std::shared_ptr<const core::HeightField> field;
  core::SvpLayers svp;
  std::vector<core::RayLaunch> rays;
};

inline StatusCase status_case() {
  const std::size_t n = 41;
  std::vector<float> z(n * n, 60.0F);
  // Hole: nodes 28..31 north, 18..22 east (x 280..310 m, y 180..220 m).
  for (std::size_t i = 28; i <= 31; ++i)
    for (std::size_t j = 18; j <= 22; ++j) z[i * n + j] = std::numeric_limits<float>::quiet_NaN();
  StatusCase sc;
  sc.field = std::make_shared<const core::HeightField>(n, n, 0.0, 0.0, 10.0, std::move(z));
  const std::vector<double> depth = {0.0, 100.0};
  const std::vector<double> speed = {1500.0, 1560.0};
  sc.svp = core::SvpLayers(depth, speed);
  const double deg = std::numbers::pi / 180.0;
  const Eigen::Vector3d p0(200.0, 200.0, 2.0);
  for (int az = 0; az < 360; az += 15) {
    for (double th : {0.0, 20.0, 45.0, 70.0, 76.0, 80.0, 84.0}) {
      core::RayLaunch r;
      r.p0_ned = p0;
      r.dir_ned = Eigen::Vector3d(std::sin(th * deg) * std::cos(az * deg),
                                  std::sin(th * deg) * std::sin(az * deg), std::cos(th * deg));
      sc.rays.push_back(r);
    }
  }
  // Straight down into the hole, and from above the hole at an angle.
  core::RayLaunch down;
  down.p0_ned = Eigen::Vector3d(295.0, 200.0, 2.0);
  down.dir_ned = Eigen::Vector3d(0.0, 0.0, 1.0);
  sc.rays.push_back(down);
  down.dir_ned = Eigen::Vector3d(0.3, -0.2, 1.0);
  sc.rays.push_back(down);
  return sc;
}

}  // namespace mbemu::test
