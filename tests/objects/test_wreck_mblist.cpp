// The wreck demo end to end: mbemud records an EM 2040 line over the bundled wreck (the demo's
// mesh and placement on JD211), MB-System's mblist lists the .all, and the gridded soundings show
// the wreck's outline: the cells standing more than 1 m proud of the seabed agree with the placed
// mesh's top surface (rasterised here from its triangles, independently of the tracers), and
// their heights agree. Skipped where ../shared's BAG or MB-System is absent.

// GCC 12 at -O3 reports -Wnull-dereference false positives inside the standard library here.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wnull-dereference"
#endif

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>

#include "src/geo/terrain.hpp"
#include "src/sim/scene_objects.hpp"
#include "tests/objects/objects_fixtures.hpp"
#include "tests/skip.hpp"
#include "tests/test_data.hpp"

namespace fs = std::filesystem;
using namespace mbemu;

namespace {

/// MB-System's bin directory when mblist runs here, else empty.
fs::path mblist_dir() {
  fs::path dir = std::getenv("MBEMU_MBSYSTEM_BIN") != nullptr
                     ? fs::path(std::getenv("MBEMU_MBSYSTEM_BIN"))
                     : fs::path(MBEMU_SHARED_DATA_DIR).parent_path() / "tools" / "mb-system" / "bin";
  if (!fs::exists(dir / "mblist")) return {};
  const std::string probe = "LD_LIBRARY_PATH=\"" + (dir.parent_path() / "lib").string() + "\" \"" +
                            (dir / "mblist").string() + "\" -h >/dev/null 2>&1";
  return std::system(probe.c_str()) == 0 ? dir : fs::path();
}

/// The shallowest depth of the mesh at each cell centre of a square grid (NaN where it is not).
struct TopSurface {
  double x0_m, y0_m, cell_m;
  int n;
  std::vector<double> z;
  [[nodiscard]] double at(int i, int j) const { return z[static_cast<std::size_t>(i * n + j)]; }
};

TopSurface rasterise(const core::TriangleMesh& mesh, double x0, double y0, double cell, int n) {
  TopSurface t{x0, y0, cell, n, std::vector<double>(static_cast<std::size_t>(n * n), NAN)};
  for (std::size_t f = 0; f < mesh.triangle_count(); ++f) {
    const auto t32 = static_cast<std::uint32_t>(f);
    const Eigen::Vector3d a = mesh.vertex(t32, 0), b = mesh.vertex(t32, 1), c = mesh.vertex(t32, 2);
    const double det = (b.x() - a.x()) * (c.y() - a.y()) - (c.x() - a.x()) * (b.y() - a.y());
    if (std::abs(det) < 1e-12) continue;  // vertical in plan
    const int i0 = std::max(0, static_cast<int>(std::floor((std::min({a.x(), b.x(), c.x()}) - x0) / cell)));
    const int i1 = std::min(n - 1, static_cast<int>(std::ceil((std::max({a.x(), b.x(), c.x()}) - x0) / cell)));
    const int j0 = std::max(0, static_cast<int>(std::floor((std::min({a.y(), b.y(), c.y()}) - y0) / cell)));
    const int j1 = std::min(n - 1, static_cast<int>(std::ceil((std::max({a.y(), b.y(), c.y()}) - y0) / cell)));
    for (int i = i0; i <= i1; ++i) {
      for (int j = j0; j <= j1; ++j) {
        const double px = x0 + (i + 0.5) * cell, py = y0 + (j + 0.5) * cell;
        const double u = ((px - a.x()) * (c.y() - a.y()) - (c.x() - a.x()) * (py - a.y())) / det;
        const double v = ((b.x() - a.x()) * (py - a.y()) - (px - a.x()) * (b.y() - a.y())) / det;
        if (u < 0.0 || v < 0.0 || u + v > 1.0) continue;
        const double z = a.z() + u * (b.z() - a.z()) + v * (c.z() - a.z());
        double& into = t.z[static_cast<std::size_t>(i * n + j)];
        if (!(into <= z)) into = z;
      }
    }
  }
  return t;
}

}  // namespace

TEST_CASE("MB-System's mblist of the wreck demo's recording shows the wreck's outline",
          "[daemon][slow]") {
  MBEMU_REQUIRE_DATA(bag, "terrain/JD211_public_Release_1-4_UTM.bag");
  const fs::path wreck_ply = fs::path(MBEMU_REPO_DATA_DIR) / "objects" / "wreck.ply";
  REQUIRE(fs::exists(wreck_ply));
  const fs::path mb = mblist_dir();
  if (mb.empty()) MBEMU_SKIP("MB-System's mblist is not in ../shared/tools/mb-system/bin or does not run");
  const fs::path dir = test::temp_dir("mbemu-wreck-mblist");
  const geo::Terrain terrain = geo::load_terrain(bag.string());

  // The demo's wreck, upright so that its deck is a surface the soundings can see.
  const double north_m = 7245100.0, east_m = 621700.0;
  const std::string object = "    - {name: wreck, mesh_file: " + wreck_ply.string() +
                             ", x_north_m: 7245100, y_east_m: 621700, heading_deg: 35,"
                             " on_seabed: true, burial_m: 0.5}\n";
  const sim::SceneConfig scene = test::scene_of(object);
  const core::TriangleMesh placed = sim::place_object(scene.objects[0], terrain);

  // One line east over it at 8 m/s, no vessel motion, error-free EM 2040, .all recorded.
  const Eigen::Vector2d start = terrain.to_geo(north_m, east_m - 60.0);
  const Eigen::Vector2d end = terrain.to_geo(north_m, east_m + 80.0);
  std::ostringstream yaml;
  yaml.precision(10);
  yaml << "sonar: {preset: em2040}\nterrain: {file: " << bag.string() << "}\n"
       << "navigation:\n  inputs:\n    - name: builtin\n      type: builtin\n      builtin:\n"
       << "        waypoints_deg: [[" << start.x() << ", " << start.y() << "], [" << end.x() << ", "
       << end.y() << "]]\n        speed_m_s: 8\n        output_rate_hz: 20\n"
       << "        roll_amplitude_deg: 0\n        pitch_amplitude_deg: 0\n"
       << "        heave_amplitude_m: 0\n        yaw_amplitude_deg: 0\n"
       << "outputs:\n  kmall_udp: {enabled: false}\n"
       << "  recording: {enabled: true, directory: " << (dir / "rec").string() << ", formats: [all]}\n"
       << "kcontroller: {enabled: false}\nstatus: {log_level: warning}\n"
       << "scene:\n  objects:\n" << object;
  std::ofstream(dir / "wreck.yaml") << yaml.str();
  const std::string run = "timeout 90 " + std::string(MBEMUD) + " --config " +
                          (dir / "wreck.yaml").string() + " --duration-s 16 > " +
                          (dir / "mbemud.log").string() + " 2>&1";
  REQUIRE(std::system(run.c_str()) == 0);
  fs::path all;
  for (const auto& e : fs::directory_iterator(dir / "rec"))
    if (e.path().extension() == ".all") all = e.path();
  REQUIRE(!all.empty());
  const std::string list = "LD_LIBRARY_PATH=\"" + (mb.parent_path() / "lib").string() + "\" " +
                           (mb / "mblist").string() + " -F58 -I " + all.string() +
                           " -MA -OXYz > " + (dir / "list.txt").string() + " 2> " +
                           (dir / "mblist.err").string();
  REQUIRE(std::system(list.c_str()) == 0);

  // Grid the soundings: 1 m cells over 100 m around the wreck, median depth per cell.
  constexpr int kN = 100;
  constexpr double kCell_m = 1.0;
  const double x0 = north_m - 50.0, y0 = east_m - 50.0;
  std::map<int, std::vector<double>> cells;
  std::ifstream in(dir / "list.txt");
  double lon = 0.0, lat = 0.0, depth = 0.0;
  std::size_t n_soundings = 0;
  while (in >> lon >> lat >> depth) {
    ++n_soundings;
    const Eigen::Vector2d g = terrain.to_grid(lat, lon);
    const int i = static_cast<int>(std::floor((g.x() - x0) / kCell_m));
    const int j = static_cast<int>(std::floor((g.y() - y0) / kCell_m));
    if (i >= 0 && i < kN && j >= 0 && j < kN) cells[i * kN + j].push_back(depth);
  }
  REQUIRE(n_soundings > 10000);
  const TopSurface top = rasterise(placed, x0, y0, kCell_m, kN);
  // Heights above the seabed, measured and expected; the listing's depth datum from the open seabed.
  struct Cell { double measured_m, expected_m; };
  std::vector<Cell> compared;
  std::vector<double> datum;
  for (auto& [k, depths] : cells) {
    std::nth_element(depths.begin(), depths.begin() + depths.size() / 2, depths.end());
    const int i = k / kN, j = k % kN;
    const double seabed = terrain.height_field().depth_at(x0 + (i + 0.5) * kCell_m, y0 + (j + 0.5) * kCell_m);
    if (!std::isfinite(seabed)) continue;
    const double t = top.at(i, j);
    const double expected = std::isfinite(t) ? std::max(0.0, seabed - t) : 0.0;
    compared.push_back({seabed - depths[depths.size() / 2], expected});
    if (!std::isfinite(t)) datum.push_back(compared.back().measured_m);
  }
  REQUIRE(datum.size() > 1000);
  std::nth_element(datum.begin(), datum.begin() + datum.size() / 2, datum.end());
  const double offset_m = datum[datum.size() / 2];
  CHECK(std::abs(offset_m) < 0.5);
  // The outline: cells more than 1 m proud, measured and expected.
  int both = 0, either = 0;
  std::vector<double> height_error;
  for (const Cell& c : compared) {
    const bool m = c.measured_m - offset_m > 1.0, e = c.expected_m > 1.0;
    both += m && e ? 1 : 0;
    either += m || e ? 1 : 0;
    if (m && e) height_error.push_back(std::abs(c.measured_m - offset_m - c.expected_m));
  }
  int expected_cells = 0;
  for (double z : top.z) expected_cells += std::isfinite(z) ? 1 : 0;
  INFO("sounded cells " << compared.size() << ", cells under the mesh " << expected_cells);
  INFO("cells on the wreck: both " << both << ", either " << either << "; datum " << offset_m << " m");
  REQUIRE(both > 200);  // the deck alone covers about 500 m^2
  CHECK(static_cast<double>(both) / either > 0.7);
  std::nth_element(height_error.begin(), height_error.begin() + height_error.size() / 2, height_error.end());
  CHECK(height_error[height_error.size() / 2] < 0.3);
  fs::remove_all(dir);
}
