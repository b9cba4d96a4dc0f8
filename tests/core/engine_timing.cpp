// A small timing program for the ray engine (not a test: no thresholds, not run by CTest).
// Scene of the paper's Table 2: rough terrain of 1000 m mean depth on 10 m cells, a 51-point
// Munk SVP, one ping of 128 beams over 120 degrees, 1 x 1 degree beams of N x N rays.
// Usage: engine_timing [rays_per_beam=400] [repeats=20] [mean_depth_m=1000] [dense_svp=0]

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <vector>

#include "src/core/hasrm.hpp"
#include "src/core/synthetic_svp.hpp"
#include "src/core/synthetic_terrain.hpp"

using namespace mbemu::core;

int main(int argc, char** argv) {
  const int rays_per_beam = argc > 1 ? std::atoi(argv[1]) : 400;
  const int repeats = argc > 2 ? std::atoi(argv[2]) : 20;
  const double depth_m = argc > 3 ? std::atof(argv[3]) : 1000.0;
  const bool dense = argc > 4 && std::atoi(argv[4]) != 0;
  const auto side = static_cast<int>(std::lround(std::sqrt(rays_per_beam)));

  GridSpec g;
  g.rows_north = g.cols_east = static_cast<std::size_t>(std::ceil(depth_m * 4.6 / 10.0)) + 1;
  g.cell_m = 10.0;
  const HasrmTracer tracer(rough_terrain(g, depth_m, 0.05 * depth_m, 1));
  const SvpLayers svp = dense ? dense_munk_svp(1.0, std::max(1000.0, 1.5 * depth_m)) : munk_svp();

  constexpr double kDeg = 3.14159265358979323846 / 180.0;
  std::vector<RayLaunch> rays;
  const Eigen::Vector3d p0(g.centre_x_m(), g.centre_y_m(), 5.0);
  for (int b = 0; b < 128; ++b) {
    const double across_deg = -60.0 + 120.0 * (b + 0.5) / 128.0;
    for (int r = 0; r < side * side; ++r) {
      const double da = ((r % side) + 0.5) / side - 0.5;  // within the 1 x 1 degree beam
      const double df = ((r / side) + 0.5) / side - 0.5;
      const double a = (across_deg + da) * kDeg;
      const double f = df * kDeg;
      rays.push_back({p0, Eigen::Vector3d(std::sin(f), std::sin(a) * std::cos(f),
                                          std::cos(a) * std::cos(f))});
    }
  }
  std::vector<Hit> hits(rays.size());
  for (const unsigned threads : {1U, 0U}) {
    std::vector<double> ms;
    const std::clock_t cpu0 = std::clock();
    for (int k = 0; k < repeats; ++k) {
      const auto t0 = std::chrono::steady_clock::now();
      trace_batch(tracer, svp, rays, hits, threads);
      const auto t1 = std::chrono::steady_clock::now();
      ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
    }
    const double cpu_ms = 1e3 * static_cast<double>(std::clock() - cpu0) / CLOCKS_PER_SEC / repeats;
    std::sort(ms.begin(), ms.end());
    const double median = ms[ms.size() / 2];
    std::size_t ok = 0;
    for (const Hit& h : hits) ok += h.ok() ? 1 : 0;
    std::printf("depth %.0f m, %zu rays (%d per beam), svp %zu points, threads %u: %.2f ms per ping "
                "(min %.2f), %.2f M rays/s, CPU %.2f ms per ping (%.0f ns per ray), %zu hits\n",
                depth_m, rays.size(), side * side, svp.depth_m().size(), threads, median, ms.front(),
                static_cast<double>(rays.size()) / median / 1e3, cpu_ms,
                cpu_ms * 1e6 / static_cast<double>(rays.size()), ok);
  }
  // Work per ray, single thread.
  auto scratch = tracer.make_scratch();
  double cells = 0.0;
  double evals = 0.0;
  for (const RayLaunch& r : rays) {
    (void)tracer.trace(r, svp, *scratch);
    const auto& s = static_cast<const HasrmScratch&>(*scratch).stats;
    cells += s.cells;
    evals += s.depth_evals;
  }
  std::printf("per ray: %.1f pyramid cells, %.1f depth evaluations\n",
              cells / static_cast<double>(rays.size()), evals / static_cast<double>(rays.size()));
  return 0;
}
