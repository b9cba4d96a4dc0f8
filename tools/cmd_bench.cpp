// mbemu bench: the paper's Tables 1 and 2 (hasrm-paper.md, section 3) for HASRM, DASRM, the
// fixed-step BVH + AABB baseline and the Embree chord caster (when built with Embree), measured
// in one run on this machine; Table 3, a high-relief scene (Table 2's with a 600 m seamount),
// with each method's memory; --growth: rays per second against depth, terrain nodes and SVP
// layers (issue 14).
// Table 1: random-relief terrains of mean depth 100, 500 and 1000 m (10 m cells), 128 beams over
// 120 deg, 1 x 1 deg beams, 4 rays per beam. Table 2: the 1000 m terrain with 4, 16, 25, 100 and
// 400 rays per beam. Each with all hardware threads and with one; a deep-water Munk profile of
// 50 layers, and HASRM also with a dense 1 m cast (1000 layers). Prints ms per ping, rays per
// second and each method's time ratio to HASRM in the same configuration; --json prints one JSON
// array of rows instead.
// Pings are taken along a straight north-going track (5 m apart) from the terrain's centre, the
// transducer 5 m deep; every ping traces all its rays with trace_batch. Seeds fix the terrain.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <iostream>
#include <memory>
#include <numbers>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "src/core/height_field.hpp"
#include "src/core/synthetic_svp.hpp"
#include "src/core/synthetic_terrain.hpp"
#include "src/core/tracer.hpp"
#include "src/core/tracer_factory.hpp"
#include "tools/cli.hpp"

namespace mbemu::tools {
namespace {

constexpr int kBeams = 128;
constexpr double kSwathDeg = 120.0;
constexpr double kBeamWidthDeg = 1.0;
constexpr double kCellM = 10.0;
constexpr double kTransducerDepthM = 5.0;
constexpr double kPingSpacingM = 5.0;

struct Row {
  int table = 1;
  std::string method;
  std::string svp;  // "munk_50" or "ctd_1m"
  std::size_t layers = 0;
  double depth_m = 0.0;
  int rays_per_beam = 0;
  unsigned threads = 1;
  int pings = 0;
  double ms_per_ping = 0.0;      // wall time
  double cpu_ms_per_ping = 0.0;  // process CPU time (all threads): robust on a loaded machine
  double rays_per_s = 0.0;       // wall
  double cpu_rays_per_s = 0.0;   // rays per CPU second (per core busy)
  double hit_fraction = 0.0;
  double build_ms = 0.0;
  double memory_mb = 0.0;           // the method's acceleration structure and buffers (MB)
  std::size_t grid_nodes = 0;       // terrain nodes (rows x cols)
  double ratio_to_hasrm = 0.0;      // this row's wall time / HASRM's (same table, depth, rays, threads)
  double cpu_ratio_to_hasrm = 0.0;  // the same with CPU times
};

/// A random-relief terrain wide enough for a 120 deg swath (plus refraction and the track).
std::shared_ptr<const core::HeightField> bench_terrain(double mean_depth_m, std::uint64_t seed,
                                                       int pings) {
  const double relief_m = std::max(10.0, 0.1 * mean_depth_m);
  const double half_swath_m = (mean_depth_m + relief_m) * std::tan(61.0 * std::numbers::pi / 180.0);
  const double half_m = 1.1 * half_swath_m + 100.0 + 0.5 * kPingSpacingM * pings;
  core::GridSpec g;
  g.cell_m = kCellM;
  g.rows_north = g.cols_east = static_cast<std::size_t>(std::ceil(2.0 * half_m / kCellM)) + 1;
  return std::make_shared<const core::HeightField>(
      core::rough_terrain(g, mean_depth_m, relief_m, seed));
}

/// Table 3's high-relief scene: Table 2's terrain (1000 m, +/- 100 m random relief) with a
/// 600 m Gaussian seamount (e-folding radius 400 m) 700 m east of the track, inside the swath:
/// slopes up to 52 deg, so a single global skip (the terrain's shallowest point, 400 m)
/// helps less, and the pyramid should help more.
std::shared_ptr<const core::HeightField> high_relief_terrain(std::uint64_t seed, int pings) {
  const auto base = bench_terrain(1000.0, seed, pings);
  const double cell_m = base->cell_m();
  const double north_c_m = 0.5 * cell_m * static_cast<double>(base->rows() - 1);
  const double east_c_m = 0.5 * cell_m * static_cast<double>(base->cols() - 1) + 700.0;
  constexpr double kHeightM = 600.0;
  constexpr double kRadiusM = 400.0;
  std::vector<float> z(base->nodes());
  for (std::size_t i = 0; i < base->rows(); ++i) {
    for (std::size_t j = 0; j < base->cols(); ++j) {
      const double dn = static_cast<double>(i) * cell_m - north_c_m;
      const double de = static_cast<double>(j) * cell_m - east_c_m;
      const double lift_m = kHeightM * std::exp(-(dn * dn + de * de) / (kRadiusM * kRadiusM));
      z[i * base->cols() + j] -= static_cast<float>(lift_m);
    }
  }
  return std::make_shared<const core::HeightField>(base->rows(), base->cols(), base->x0_m(),
                                                   base->y0_m(), base->cell_m(), std::move(z));
}

/// The growth table's terrains: Table 2's extent (and 1000 m depth, +/- 100 m relief) sampled by
/// n x n nodes, finer cells for larger n.
std::shared_ptr<const core::HeightField> sized_terrain(std::size_t n, std::uint64_t seed,
                                                       int pings) {
  const auto ref = bench_terrain(1000.0, seed, pings);
  core::GridSpec g;
  g.cell_m = ref->cell_m() * static_cast<double>(ref->rows() - 1) / static_cast<double>(n - 1);
  g.rows_north = g.cols_east = n;
  return std::make_shared<const core::HeightField>(core::rough_terrain(g, 1000.0, 100.0, seed));
}

/// One ping's rays: 128 beams equiangular over the swath (across track, in the east-down
/// plane of a vessel heading north), each with n = k x k rays spread over its 1 deg cone by a
/// concentric square-to-disc map of a k x k grid of cell centres.
std::vector<core::RayLaunch> ping_rays(const Eigen::Vector3d& p0_ned, int rays_per_beam) {
  const int k = std::max(1, static_cast<int>(std::lround(std::sqrt(rays_per_beam))));
  const double deg = std::numbers::pi / 180.0;
  const double cone_half_rad = 0.5 * kBeamWidthDeg * deg;
  std::vector<core::RayLaunch> rays;
  rays.reserve(static_cast<std::size_t>(kBeams * k * k));
  for (int b = 0; b < kBeams; ++b) {
    const double beam_rad = (-0.5 * kSwathDeg + kSwathDeg * b / (kBeams - 1)) * deg;
    for (int i = 0; i < k; ++i) {
      for (int j = 0; j < k; ++j) {
        // Concentric map (Shirley-Chiu) of the cell centre to the unit disc.
        const double a = 2.0 * (i + 0.5) / k - 1.0;
        const double c = 2.0 * (j + 0.5) / k - 1.0;
        double r = 0.0;
        double phi = 0.0;
        if (std::abs(a) > std::abs(c)) {
          r = a;
          phi = 0.25 * std::numbers::pi * (c / a);
        } else if (c != 0.0) {
          r = c;
          phi = 0.5 * std::numbers::pi - 0.25 * std::numbers::pi * (a / c);
        }
        const double along = cone_half_rad * r * std::cos(phi);
        const double across = beam_rad + cone_half_rad * r * std::sin(phi);
        core::RayLaunch ray;
        ray.p0_ned = p0_ned;
        ray.dir_ned = Eigen::Vector3d(std::sin(along), std::cos(along) * std::sin(across),
                                      std::cos(along) * std::cos(across));
        rays.push_back(ray);
      }
    }
  }
  return rays;
}

struct Scene {
  double depth_m = 0.0;
  std::shared_ptr<const core::HeightField> field;
};

/// Times `pings` pings (after one untimed warm-up ping) of one tracer.
Row measure(const core::Tracer& tracer, const core::SvpLayers& svp, const Scene& scene,
            int rays_per_beam, unsigned threads, int pings) {
  const double cell_m = scene.field->cell_m();
  const double cx = scene.field->x0_m() + 0.5 * cell_m * static_cast<double>(scene.field->rows() - 1);
  const double cy = scene.field->y0_m() + 0.5 * cell_m * static_cast<double>(scene.field->cols() - 1);
  auto fan_at = [&](int p) {
    const double x = cx + kPingSpacingM * (p - 0.5 * pings);
    return ping_rays(Eigen::Vector3d(x, cy, kTransducerDepthM), rays_per_beam);
  };
  const std::vector<core::RayLaunch> warm_up = fan_at(0);
  std::vector<std::vector<core::RayLaunch>> fans;
  for (int p = 1; p <= pings; ++p) fans.push_back(fan_at(p));
  std::vector<core::Hit> hits(warm_up.size());
  core::trace_batch(tracer, svp, warm_up, hits, threads);  // warm-up: scratch, caches
  std::size_t hit_count = 0;
  const std::clock_t c0 = std::clock();
  const auto t0 = std::chrono::steady_clock::now();
  for (const auto& fan : fans) {
    core::trace_batch(tracer, svp, fan, hits, threads);
    for (const core::Hit& h : hits) hit_count += h.ok() ? 1 : 0;
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double cpu_seconds = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
  Row row;
  row.method = tracer.name();
  row.depth_m = scene.depth_m;
  row.rays_per_beam = rays_per_beam;
  row.threads = threads;
  row.pings = pings;
  row.ms_per_ping = 1e3 * seconds / pings;
  row.cpu_ms_per_ping = 1e3 * cpu_seconds / pings;
  const double rays = static_cast<double>(hits.size()) * pings;
  row.rays_per_s = rays / seconds;
  row.cpu_rays_per_s = cpu_seconds > 0.0 ? rays / cpu_seconds : 0.0;
  row.hit_fraction = static_cast<double>(hit_count) / rays;
  row.layers = svp.depth_m().size() - 1;
  row.grid_nodes = scene.field->rows() * scene.field->cols();
  return row;
}

std::string json_of(const std::vector<Row>& rows) {
  std::ostringstream os;
  os.setf(std::ios::fixed);
  os << "[\n";
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const Row& r = rows[k];
    os.precision(4);
    os << "  {\"table\": " << r.table << ", \"method\": \"" << r.method << "\", \"depth_m\": "
       << r.depth_m << ", \"rays_per_beam\": " << r.rays_per_beam << ", \"threads\": " << r.threads
       << ", \"ms_per_ping\": " << r.ms_per_ping << ", \"rays_per_s\": ";
    os.precision(0);
    os << r.rays_per_s << ", \"cpu_rays_per_s\": " << r.cpu_rays_per_s;
    os.precision(4);
    os << ", \"svp\": \"" << r.svp << "\", \"layers\": " << r.layers << ", \"pings\": " << r.pings
       << ", \"beams\": " << kBeams << ", \"hit_fraction\": " << r.hit_fraction
       << ", \"build_ms\": " << r.build_ms << ", \"memory_mb\": " << r.memory_mb
       << ", \"grid_nodes\": " << r.grid_nodes
       << ", \"cpu_ms_per_ping\": " << r.cpu_ms_per_ping
       << ", \"ratio_to_hasrm\": " << r.ratio_to_hasrm
       << ", \"cpu_ratio_to_hasrm\": " << r.cpu_ratio_to_hasrm << "}"
       << (k + 1 < rows.size() ? ",\n" : "\n");
  }
  os << "]\n";
  return os.str();
}

void print_table(std::ostream& os, const std::vector<Row>& rows, int table,
                 const std::vector<double>& columns, unsigned threads, double table2_depth_m) {
  const bool t1 = table == 1;
  os << (t1 ? "Table 1" : "Table 2") << ", " << threads << (threads == 1 ? " thread" : " threads")
     << ": wall ms per ping | CPU ms per ping, all threads (CPU time / HASRM's), ";
  if (t1)
    os << kBeams << " beams x 4 rays, by mean depth";
  else
    os << table2_depth_m << " m, by rays per beam";
  os << "\n  method          ";
  for (double c : columns) {
    char buf[32];
    std::snprintf(buf, sizeof buf, t1 ? "%27.0f m" : "%19.0f rays/beam", c);
    os << buf << "  ";
  }
  os << '\n';
  for (const char* label : {"bvh", "dasrm", "embree", "hasrm", "hasrm ctd_1m"}) {
    const std::string name(label);
    const std::string method = name.substr(0, name.find(' '));
    const std::string svp = name.find("ctd") != std::string::npos ? "ctd_1m" : "munk_50";
    char head[32];
    std::snprintf(head, sizeof head, "  %-16s", label);
    os << head;
    for (double c : columns) {
      const auto it = std::find_if(rows.begin(), rows.end(), [&](const Row& r) {
        return r.table == table && r.method == method && r.svp == svp && r.threads == threads &&
               (t1 ? r.depth_m == c : r.rays_per_beam == static_cast<int>(c));
      });
      char buf[64];
      if (it == rows.end())
        std::snprintf(buf, sizeof buf, "%29s", "-");
      else
        std::snprintf(buf, sizeof buf, "%9.3f |%9.3f (%5.1fx)", it->ms_per_ping, it->cpu_ms_per_ping,
                      it->cpu_ratio_to_hasrm);
      os << buf << "  ";
    }
    os << '\n';
  }
  os << '\n';
}

int run_bench(const Args& args) {
  const bool quick = args.flag("quick");
  const bool json = args.flag("json");
  const long pings_opt = args.integer_or("pings", quick ? 2 : 10);
  const long seed_opt = args.integer_or("seed", 1);
  if (pings_opt < 1) throw UsageError("--pings must be at least 1");
  if (seed_opt < 0) throw UsageError("--seed must be >= 0");
  const int pings = static_cast<int>(pings_opt);
  // The BVH baseline is the slowest (with DASRM): a fifth of the pings, at least 2 (or all).
  const int bvh_pings = std::min(pings, std::max(2, pings / 5));
  const auto seed = static_cast<std::uint64_t>(seed_opt);
  const unsigned hw = std::max(1U, std::thread::hardware_concurrency());
  std::vector<unsigned> thread_counts = {hw};
  if (hw > 1) thread_counts.push_back(1);
  // Filters for profiling one configuration: Table 2 only, one method (HASRM kept for the
  // ratios), one rays-per-beam count, one thread count.
  // --method: a comma-separated list of methods (HASRM always measured, for the ratios).
  std::vector<std::string> only_methods;
  if (const std::optional<std::string> list = args.get("method")) {
    std::stringstream ss(*list);
    for (std::string m; std::getline(ss, m, ',');) {
      if (std::find(core::kTracerMethods.begin(), core::kTracerMethods.end(), m) ==
          core::kTracerMethods.end())
        throw UsageError("--method must list methods among " + core::tracer_method_list());
      only_methods.push_back(m);
    }
  }
  const bool only_method = !only_methods.empty();
  const long only_rays = args.integer_or("rays-per-beam", 0);
  if (only_rays < 0 || only_rays > 10'000) throw UsageError("--rays-per-beam must be 1..10000");
  const long only_threads = args.integer_or("threads", 0);
  if (only_threads < 0 || only_threads > 1024) throw UsageError("--threads must be 1..1024");
  if (only_threads > 0) thread_counts = {static_cast<unsigned>(only_threads)};
  const std::string only_svp = args.get_or("svp", "");
  if (!only_svp.empty() && only_svp != "munk_50" && only_svp != "ctd_1m")
    throw UsageError("--svp must be munk_50 or ctd_1m");
  const bool filtered = only_method || only_rays > 0;

  const core::SvpLayers munk = core::munk_svp(51, 5000.0);
  const core::SvpLayers ctd = core::dense_munk_svp(1.0, 1000.0);
  const std::vector<double> depths = quick ? std::vector<double>{100.0}
                                           : std::vector<double>{100.0, 500.0, 1000.0};
  const double table2_depth = quick ? 100.0 : 1000.0;
  const std::vector<int> table2_rays = only_rays > 0 ? std::vector<int>{static_cast<int>(only_rays)}
                                     : quick        ? std::vector<int>{4, 16}
                                                    : std::vector<int>{4, 16, 25, 100, 400};

  std::vector<Row> rows;
  struct NamedSvp {
    std::string name;
    const core::SvpLayers* svp;
  };
  const auto wanted = [&](std::string_view method) {
    return !only_method || method == "hasrm" ||
           std::find(only_methods.begin(), only_methods.end(), method) != only_methods.end();
  };
  // Measures the wanted methods on one scene: every profile (HASRM also with the dense cast
  // where ctd is set), rays-per-beam count and thread count.
  auto run_rows = [&](int table, const Scene& scene, const std::vector<NamedSvp>& svps,
                      const std::vector<std::string_view>& methods,
                      const std::vector<int>& rays_per_beam, const std::vector<unsigned>& threads_list,
                      int n_pings, bool ctd_row) {
    for (std::string_view method : methods) {
      if (!wanted(method)) continue;
      const auto t0 = std::chrono::steady_clock::now();
      const auto tracer = core::make_tracer(method, scene.field);
      const double build_ms =
          1e3 * std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const double memory_mb = 1e-6 * static_cast<double>(tracer->memory_bytes());
      const int n = method == "bvh" ? std::min(n_pings, bvh_pings) : n_pings;
      std::vector<NamedSvp> list = svps;
      if (ctd_row && method == "hasrm") list.push_back({"ctd_1m", &ctd});
      for (int rpb : rays_per_beam) {
        for (unsigned threads : threads_list) {
          for (const NamedSvp& sv : list) {
            if (!only_svp.empty() && sv.name != only_svp) continue;
            Row r = measure(*tracer, *sv.svp, scene, rpb, threads, n);
            r.table = table;
            r.svp = sv.name;
            r.build_ms = build_ms;
            r.memory_mb = memory_mb;
            rows.push_back(r);
          }
          if (!json) std::cerr << '.' << std::flush;
        }
      }
    }
  };
  const std::vector<std::string_view> all_methods(core::kTracerMethods.begin(),
                                                  core::kTracerMethods.end());
  const std::vector<NamedSvp> munk_only = {{"munk_50", &munk}};
  const bool growth = args.flag("growth");
  const bool high_relief = args.flag("high-relief");
  if (growth) {
    // Growth tables: HASRM and Embree (or the --method list), Table 2's 400 rays per beam
    // (or --rays-per-beam), all threads, at most 3 pings per row.
    const std::vector<std::string_view> peers = {"hasrm", "embree"};
    const std::vector<int> rpb = {only_rays > 0 ? static_cast<int>(only_rays) : 400};
    const std::vector<unsigned> hw_only = {thread_counts.front()};
    const int n = std::min(pings, 3);
    // Table 4: depth (Table 1's terrains, 100 m ... 6000 m, the EM 304's range).
    for (double d : {100.0, 200.0, 500.0, 1000.0, 2000.0, 4000.0, 6000.0})
      run_rows(4, Scene{d, bench_terrain(d, seed, pings)}, munk_only, peers, rpb, hw_only, n, false);
    // Table 5: terrain size, Table 2's extent in n x n nodes (Embree up to 2k x 2k: its BVH
    // and the triangulation grow to gigabytes beyond).
    const long max_nodes = args.integer_or("growth-max-nodes", 8192);
    for (std::size_t side : {1024U, 2048U, 4096U, 8192U, 16384U}) {
      if (static_cast<long>(side) > max_nodes) break;
      std::vector<std::string_view> m = {"hasrm"};
      if (side <= 2048) m.push_back("embree");
      run_rows(5, Scene{1000.0, sized_terrain(side, seed, pings)}, munk_only, m, rpb, hw_only, n,
               false);
    }
    // Table 6: SVP layers over the water column (the Munk profile sampled every 1000/L m to
    // 1000 m; L = 1000 is the ctd_1m cast).
    const Scene t2{1000.0, bench_terrain(1000.0, seed, pings)};
    std::vector<core::SvpLayers> casts;
    for (int layers : {10, 20, 50, 100, 200, 500, 1000})
      casts.push_back(core::dense_munk_svp(1000.0 / layers, 1000.0));
    for (const core::SvpLayers& cast : casts)
      run_rows(6, t2, {{"munk_" + std::to_string(cast.depth_m().size() - 1) + "_1000m", &cast}},
               peers, rpb, hw_only, n, false);
  } else if (high_relief) {
    run_rows(3, Scene{1000.0, high_relief_terrain(seed, pings)}, munk_only, all_methods,
             {only_rays > 0 ? static_cast<int>(only_rays) : 400}, thread_counts, pings, false);
  } else {
    if (!filtered)
      for (double d : depths)
        run_rows(1, Scene{d, bench_terrain(d, seed, pings)}, munk_only, all_methods, {4},
                 thread_counts, pings, true);
    run_rows(2, Scene{table2_depth, bench_terrain(table2_depth, seed, pings)}, munk_only,
             all_methods, table2_rays, thread_counts, pings, true);
    if (!filtered && !quick)
      run_rows(3, Scene{1000.0, high_relief_terrain(seed, pings)}, munk_only, all_methods, {400},
               thread_counts, pings, false);
  }
  if (!json) std::cerr << '\n';

  // Ratios to HASRM measured in the same run and configuration.
  for (Row& r : rows) {
    const auto it = std::find_if(rows.begin(), rows.end(), [&](const Row& h) {
      return h.method == "hasrm" && h.table == r.table && h.depth_m == r.depth_m &&
             h.rays_per_beam == r.rays_per_beam && h.threads == r.threads &&
             h.grid_nodes == r.grid_nodes &&
             h.svp == (r.svp == "ctd_1m" ? std::string("munk_50") : r.svp);
    });
    r.ratio_to_hasrm = it != rows.end() && it->ms_per_ping > 0.0 ? r.ms_per_ping / it->ms_per_ping : 0.0;
    r.cpu_ratio_to_hasrm =
        it != rows.end() && it->cpu_ms_per_ping > 0.0 ? r.cpu_ms_per_ping / it->cpu_ms_per_ping : 0.0;
  }

  if (json) {
    std::cout << json_of(rows);
    return 0;
  }
  std::cout << "mbemu bench: " << kBeams << " beams over " << kSwathDeg << " deg, "
            << kBeamWidthDeg << " x " << kBeamWidthDeg << " deg beams, random relief, "
            << kCellM << " m cells; Munk SVP " << munk.depth_m().size() - 1
            << " layers (ctd_1m: " << ctd.depth_m().size() - 1 << " layers); " << pings
            << " pings per row (bvh: " << bvh_pings << "); seed " << seed << "\n\n";
  if (!filtered && !growth && !high_relief)
    for (unsigned threads : thread_counts) print_table(std::cout, rows, 1, depths, threads, table2_depth);
  std::vector<double> cols(table2_rays.begin(), table2_rays.end());
  if (!growth && !high_relief)
    for (unsigned threads : thread_counts) print_table(std::cout, rows, 2, cols, threads, table2_depth);
  std::cout << "all rows (wall ms per ping; CPU ms per ping of all threads; ratios to HASRM; tables 3"
               " high relief, 4-6 growth with depth, terrain nodes, SVP layers):\n"
               "  table method svp             depth_m     nodes rays/beam threads  ms/ping  cpu ms"
               "    rays/s cpu rays/s   hits  build_ms  mem_MB  x hasrm  cpu x\n";
  for (const Row& r : rows) {
    char buf[260];
    std::snprintf(buf, sizeof buf,
                  "  %5d %-6s %-15s %7.0f %9zu %9d %7u %8.3f %7.3f %9.3g %10.3g %6.3f %9.1f %7.1f "
                  "%8.2f %6.2f\n",
                  r.table, r.method.c_str(), r.svp.c_str(), r.depth_m, r.grid_nodes,
                  r.rays_per_beam, r.threads, r.ms_per_ping, r.cpu_ms_per_ping, r.rays_per_s,
                  r.cpu_rays_per_s, r.hit_fraction, r.build_ms, r.memory_mb, r.ratio_to_hasrm,
                  r.cpu_ratio_to_hasrm);
    std::cout << buf;
  }
  return 0;
}

const Registrar kBench(Command{
    "bench",
    "the paper's Tables 1 and 2 and a high-relief Table 3: HASRM vs DASRM vs BVH + AABB vs Embree, "
    "ms per ping and rays/s; --growth: how the cost grows",
    "",
    {
        {"json", "", "print one JSON array of result rows instead of tables"},
        {"quick", "", "a small run (100 m terrain, 4 and 16 rays per beam, 2 pings): a smoke test"},
        {"pings", "N", "timed pings per row (default 10; 2 with --quick); BVH: N/5, at least 2"},
        {"seed", "S", "terrain seed (default 1)"},
        {"method", "M[,M...]", "Table 2 only, for these methods (hasrm, dasrm, bvh, embree) and HASRM"},
        {"rays-per-beam", "N", "Table 2 only, with N rays per beam"},
        {"threads", "N", "measure with N threads only (default: all, then one)"},
        {"svp", "NAME", "measure with this profile only: munk_50 or ctd_1m (HASRM's dense cast)"},
        {"high-relief", "", "Table 3 only: 1000 m with a 600 m seamount in the swath, memory beside"},
        {"growth", "", "the growth tables only: rays/s against depth (100..6000 m), terrain nodes "
                       "(1k^2..8k^2) and SVP layers (10..1000), HASRM and Embree"},
        {"growth-max-nodes", "N", "largest terrain side of the growth table (default 8192; 16384 "
                                  "needs about 2 GB)"},
    },
    run_bench,
});

}  // namespace
}  // namespace mbemu::tools
