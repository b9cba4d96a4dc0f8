// mbemu plot: the paper's Figures 9-11 from simulated data, as SVG files written here.
//   fig9_ray_paths.svg     beams of a 120-degree fan bent by the SVP over a flat seabed: beam
//                          axes (red), beam edges (light blue), initial straight directions
//                          (green dashed), true intersections (black) and measured soundings
//                          (pink); the SVP on the left.
//   fig10_svp_errors.svg   across-track depth error of the soundings over a flat seabed when the
//                          sonar's SVP is (a) the true one, (b) greater, (c) smaller.
//   fig11_error_maps.svg   (a) random terrain (mean 500 m, 10 m cells) and the depth errors of a
//                          simulated line over it for the three SVPs (b-d).
// Every figure is computed here by sim::Sonar over core::HasrmTracer; nothing is drawn from
// stored data.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "src/core/hasrm.hpp"
#include "src/core/ray.hpp"
#include "src/core/synthetic_terrain.hpp"
#include "src/geo/terrain.hpp"
#include "src/model/config_error.hpp"
#include "src/sim/frames.hpp"
#include "src/sim/nav_buffer.hpp"
#include "src/sim/preset.hpp"
#include "src/sim/sonar.hpp"
#include "tools/cli.hpp"
#include "tools/plot_water_column.hpp"
#include "tools/svg_plot.hpp"

namespace mbemu::tools {
namespace {

namespace fs = std::filesystem;

using namespace svg;  // the figure writer (tools/svg_plot.hpp)

/// A symmetric colour-scale limit for signed values up to max_abs: 1, 2 or 5 times a power of
/// ten, at least max_abs.
double nice_limit(double max_abs) {
  if (!(max_abs > 0.0)) return 1.0;
  const double p = std::pow(10.0, std::floor(std::log10(max_abs)));
  for (const double m : {1.0, 2.0, 5.0, 10.0})
    if (m * p >= max_abs) return m * p;
  return 10.0 * p;
}

// ---------------------------------------------------------------- the simulations

constexpr model::UtcNs kT0 = 1'717'243'200LL * model::kNsPerSecond;  // 2024-06-01T12:00:00Z
constexpr double kLat0 = 30.0, kLon0 = -40.0;

/// The SVP of Figures 9-11: straight to 300 m, speed rising to 600 m (rays bend up, away from
/// the vertical), falling to 1000 m (bend down), constant below (straight again).
core::SvpLayers figure_svp(double offset_m_s = 0.0, double gradient_per_s = 0.0) {
  const std::vector<double> z{0.0, 300.0, 600.0, 1000.0, 3000.0};
  std::vector<double> c{1500.0, 1500.0, 1525.0, 1490.0, 1490.0};
  for (std::size_t i = 0; i < c.size(); ++i) c[i] += offset_m_s + gradient_per_s * z[i];
  return core::SvpLayers(z, c);
}

struct World {
  std::shared_ptr<const core::HeightField> field;
  std::shared_ptr<const geo::Terrain> terrain;
  std::shared_ptr<const core::Tracer> tracer;
};

World make_world(core::HeightField f) {
  World w;
  w.field = std::make_shared<core::HeightField>(std::move(f));
  w.terrain = std::make_shared<geo::Terrain>(geo::place_terrain(w.field, kLat0, kLon0, "plot"));
  w.tracer = std::make_shared<core::HasrmTracer>(w.field);
  return w;
}

/// Fills nav with a vessel starting at the grid origin, heading north at speed_m_s, level.
void fill_nav(sim::NavBuffer& nav, const geo::Terrain& t, double duration_s, double speed_m_s) {
  for (int k = 0; k <= static_cast<int>(duration_s * 10.0); ++k) {
    const double ts = k / 10.0;
    const model::UtcNs tk = kT0 + model::seconds_to_ns(ts);
    const Eigen::Vector2d g = t.to_geo(speed_m_s * ts, 0.0);
    model::PositionSample p;
    p.t_utc_ns = tk;
    p.lat_deg = g.x();
    p.lon_deg = g.y();
    nav.push(p);
    model::AttitudeSample a;
    a.t_utc_ns = tk;
    nav.push(a);
  }
}

sim::SonarConfig paper_config(int beams, double beam_width_deg, int rays) {
  sim::SonarConfig c;
  sim::SonarPreset& p = c.preset;
  p.key = "paper";
  p.model_name = "PAPER128";
  p.beams_per_swath = beams;
  p.swath_deg = 120.0;
  p.beam_width_along_deg = beam_width_deg;
  p.beam_width_across_deg = beam_width_deg;
  p.spacing = sim::BeamSpacing::equiangular;
  p.rays_per_beam = rays;
  p.detection = sim::DetectionMode::energy_weighted;
  p.frequency_hz = p.min_frequency_hz = p.max_frequency_hz = 30'000.0;
  p.max_range_m = 8000.0;
  p.max_depth_m = 5000.0;
  p.max_ping_rate_hz = 5.0;
  p.detection_threshold_db = -1000.0;
  c.installation.waterline_z_m = 0.0;
  c.seed = 1;
  return c;
}

void figure9(const fs::path& out) {
  const double depth_m = 1200.0;
  core::GridSpec g;
  g.rows_north = g.cols_east = 501;
  g.cell_m = 20.0;
  g.x0_m = g.y0_m = -5000.0;
  const World w = make_world(core::flat_terrain(g, depth_m));
  sim::NavBuffer nav;
  fill_nav(nav, *w.terrain, 5.0, 0.0);
  // 15 beams over 120 degrees; a 4-degree beam so that its edges show at this scale.
  const sim::SonarConfig cfg = paper_config(15, 4.0, 25);
  sim::Sonar sonar(cfg, w.tracer, w.terrain, figure_svp());
  model::Ping ping;
  sonar.ping(kT0 + model::kNsPerSecond, nav, ping);

  Svg s(1000, 560);
  // The SVP panel.
  const Axes sv{70, 40, 150, 460, 1480, 1535, 0, depth_m};
  sv.draw(s, "sound speed (m/s)", "depth (m)", "SVP");
  std::vector<std::pair<double, double>> prof;
  const core::SvpLayers svp = figure_svp();
  for (double z = 0; z <= depth_m; z += 10) prof.emplace_back(sv.X(svp.speed_at(z)), sv.Y(z));
  s.polyline(prof, "black", 1.5);
  // The rays panel.
  const Axes ax{300, 40, 660, 460, -2600, 2600, 0, depth_m};
  ax.draw(s, "across-track distance (m, starboard +)", "depth (m)",
          "Figure 9: ray paths over a flat seabed (15 beams, 120 deg)");
  s.line(ax.X(-2600), ax.Y(depth_m), ax.X(2600), ax.Y(depth_m), "#7f7f7f", 2);
  core::Ray ray;
  const auto draw_ray = [&](double across_rad, const std::string& colour, double width) {
    const Eigen::Vector3d dir = sim::steered_direction(0.0, across_rad);
    if (!ray.init(svp, Eigen::Vector3d::Zero(), dir)) return;
    std::vector<std::pair<double, double>> pts;
    core::RayPoint pt;
    for (double z = 0.0; z <= depth_m + 1e-9; z += 5.0) {
      if (!ray.at_depth(z, pt)) break;
      const Eigen::Vector3d p = ray.position(pt);
      pts.emplace_back(ax.X(p.y()), ax.Y(p.z()));
    }
    s.polyline(pts, colour, width);
  };
  const double half_w = sim::deg2rad(0.5 * cfg.preset.beam_width_across_deg);
  for (std::size_t b = 0; b < sonar.beam_angles_rad().size(); ++b) {
    const double beta = sonar.beam_angles_rad()[b];
    // Initial straight direction.
    const double yz = depth_m * std::tan(beta);
    s.line(ax.X(0), ax.Y(0), ax.X(std::clamp(yz, -2600.0, 2600.0)),
           ax.Y(std::fabs(yz) > 2600 ? 2600 / std::tan(std::fabs(beta)) : depth_m), "#2ca02c", 1, "6,4");
    draw_ray(beta - half_w / std::cos(beta), "#9ecae1", 1);
    draw_ray(beta + half_w / std::cos(beta), "#9ecae1", 1);
    draw_ray(beta, "#d62728", 1.5);
  }
  for (std::size_t b = 0; b < ping.soundings.size(); ++b) {
    const sim::BeamTruth& t = sonar.last_truth()[b];
    if (t.valid) s.circle(ax.X(t.p_surface.y()), ax.Y(t.p_surface.z()), 4, "black");
    const model::Sounding& so = ping.soundings[b];
    if (so.valid()) s.circle(ax.X(static_cast<double>(so.y_m)), ax.Y(static_cast<double>(so.z_m)), 3, "#e377c2");
  }
  s.text(630, 545, "red: beam axes, light blue: beam edges (4 deg beams), green dashed: initial "
                   "directions, black: true hits, pink: measured soundings", 11);
  s.save(out);
}

/// One ping over a flat seabed with the sonar's SVP differing from the truth; returns
/// (across distance, depth error) of every valid sounding.
std::vector<std::pair<double, double>> flat_errors(const World& w, double depth_m,
                                                    double offset_m_s, double gradient_per_s) {
  sim::NavBuffer nav;
  fill_nav(nav, *w.terrain, 5.0, 0.0);
  sim::SonarConfig cfg = paper_config(128, 1.0, 25);
  cfg.errors.svp_offset_m_s = offset_m_s;
  cfg.errors.svp_gradient_per_s = gradient_per_s;
  sim::Sonar sonar(cfg, w.tracer, w.terrain, figure_svp());
  model::Ping ping;
  sonar.ping(kT0 + model::kNsPerSecond, nav, ping);
  std::vector<std::pair<double, double>> out;
  for (const model::Sounding& so : ping.soundings)
    if (so.valid()) out.emplace_back(static_cast<double>(so.y_m), static_cast<double>(so.z_m) - depth_m);
  return out;
}

struct SvpCase {
  const char* name;
  double offset_m_s, gradient_per_s;
};
constexpr SvpCase kCases[] = {{"zero-error SVP", 0.0, 0.0},
                              {"greater SVP (+4 m/s, +0.004 /s)", 4.0, 0.004},
                              {"smaller SVP (-4 m/s, -0.004 /s)", -4.0, -0.004}};

void figure10(const fs::path& out) {
  const double depth_m = 1000.0;
  core::GridSpec g;
  g.rows_north = g.cols_east = 401;
  g.cell_m = 20.0;
  g.x0_m = g.y0_m = -4000.0;
  const World w = make_world(core::flat_terrain(g, depth_m));
  Svg s(1200, 420);
  const char* letters[] = {"(a)", "(b)", "(c)"};
  for (int k = 0; k < 3; ++k) {
    const auto e = flat_errors(w, depth_m, kCases[k].offset_m_s, kCases[k].gradient_per_s);
    double lo = 0, hi = 0;
    for (const auto& [y, dz] : e) { lo = std::min(lo, dz); hi = std::max(hi, dz); }
    const double pad = 0.1 * std::max(hi - lo, 0.05);
    // Depth error positive down: plotted downwards like depth.
    const Axes ax{80.0 + 390.0 * k, 40, 300, 300, -1900, 1900, lo - pad, hi + pad};
    ax.draw(s, "across-track distance (m)", "depth error (m, deeper +)",
            std::string(letters[k]) + " " + kCases[k].name);
    s.line(ax.X(-1900), ax.Y(0), ax.X(1900), ax.Y(0), "#7f7f7f", 1, "4,3");
    std::vector<std::pair<double, double>> pts;
    for (const auto& [y, dz] : e) pts.emplace_back(ax.X(y), ax.Y(dz));
    s.polyline(pts, "#e377c2", 1.5);
    for (const auto& p : pts) s.circle(p.first, p.second, 2, "#e377c2");
  }
  s.text(600, 405, "Figure 10: across-track sounding error over a flat seabed at 1000 m "
                   "(128 beams, 120 deg, 1 x 1 deg, 25 rays per beam, energy-weighted detection)", 12);
  s.save(out);
}

void figure11(const fs::path& out) {
  const double mean_m = 500.0;
  core::GridSpec g;
  g.cell_m = 10.0;  // the paper's 10 m x 10 m
  g.x0_m = -200.0;
  g.y0_m = -1200.0;
  g.rows_north = 101;  // 1 km along
  g.cols_east = 241;   // 2.4 km across
  const World w = make_world(core::rough_terrain(g, mean_m, 40.0, 2024));
  const double speed_m_s = 6.0;
  sim::NavBuffer nav(16384);
  fill_nav(nav, *w.terrain, 120.0, speed_m_s);

  Svg s(1290, 470);
  // (a) the terrain.
  const core::HeightField& f = *w.field;
  double dmin = 1e9, dmax = -1e9;
  for (float v : f.nodes()) { dmin = std::min(dmin, static_cast<double>(v)); dmax = std::max(dmax, static_cast<double>(v)); }
  const double xa0 = g.x0_m, xa1 = g.x0_m + g.cell_m * static_cast<double>(g.rows_north - 1);
  const double ya0 = g.y0_m, ya1 = g.y0_m + g.cell_m * static_cast<double>(g.cols_east - 1);
  const auto panel = [&](int k) { return Axes{60.0 + 310.0 * k, 40, 215, 360, ya0, ya1, xa1, xa0}; };
  {
    const Axes ax = panel(0);
    for (std::size_t i = 0; i + 1 < f.rows(); ++i)
      for (std::size_t j = 0; j + 1 < f.cols(); ++j) {
        const double x = g.x0_m + g.cell_m * static_cast<double>(i), y = g.y0_m + g.cell_m * static_cast<double>(j);
        const double v = (static_cast<double>(f.node(i, j)) - dmin) / (dmax - dmin);
        s.rect(ax.X(y), ax.Y(x + g.cell_m), ax.X(y + g.cell_m) - ax.X(y) + 0.3,
               ax.Y(x) - ax.Y(x + g.cell_m) + 0.3, hex(sequential(1.0 - v)));
      }
    ax.draw(s, "east (m)", "north (m)", "(a) random terrain, depth");
    colour_bar(s, ax.px + ax.pw + 4, ax.py + 40, 200, std::round(dmax), std::round(dmin), false, "m");
  }
  // (b-d) errors of a line of pings north along y = 0.
  const char* letters[] = {"(b)", "(c)", "(d)"};
  std::array<double, 3> emax{};
  std::vector<std::vector<std::array<double, 3>>> maps(3);
  for (int k = 0; k < 3; ++k) {
    sim::SonarConfig cfg = paper_config(128, 1.0, 16);
    cfg.errors.svp_offset_m_s = kCases[k].offset_m_s;
    cfg.errors.svp_gradient_per_s = kCases[k].gradient_per_s;
    sim::Sonar sonar(cfg, w.tracer, w.terrain, figure_svp());
    model::Ping ping;
    for (model::UtcNs t = kT0 + model::kNsPerSecond; t < kT0 + 115 * model::kNsPerSecond;
         t += model::seconds_to_ns(sonar.next_ping_interval_s())) {
      sonar.ping(t, nav, ping);
      const double x_ref = speed_m_s * model::seconds_between(kT0, t);
      for (const model::Sounding& so : ping.soundings) {
        if (!so.valid()) continue;
        const double x = x_ref + static_cast<double>(so.x_m), y = static_cast<double>(so.y_m);
        const double truth = f.depth_at(x, y);
        if (!std::isfinite(truth) || x < xa0 || x > xa1) continue;
        const double err = static_cast<double>(so.z_m) - truth;
        maps[static_cast<std::size_t>(k)].push_back({x, y, err});
        emax[static_cast<std::size_t>(k)] = std::max(emax[static_cast<std::size_t>(k)], std::fabs(err));
      }
    }
  }
  // Colour scales: (b) its own (its errors are a tenth of the others'); (c) and (d) one shared
  // scale, so that the two SVP errors compare. Each map has its bar beside it.
  const double scale_b = nice_limit(emax[0]);
  const double scale_cd = nice_limit(std::max(emax[1], emax[2]));
  for (int k = 0; k < 3; ++k) {
    const Axes ax = panel(k + 1);
    const double scale = k == 0 ? scale_b : scale_cd;
    s.rect(ax.px, ax.py, ax.pw, ax.ph, "#d9d9d9");
    for (const auto& p : maps[static_cast<std::size_t>(k)])
      s.rect(ax.X(p[1]) - 1.2, ax.Y(p[0]) - 1.2, 2.4, 2.4, hex(diverging(p[2] / scale)));
    ax.draw(s, "east (m)", "north (m)", std::string(letters[k]) + " error, " + kCases[k].name);
    colour_bar(s, ax.px + ax.pw + 4, ax.py + 40, 200, -scale, scale, true, "m", 5);
  }
  s.text(645, 455, "Figure 11: depth error (measured minus true, deeper +) of a simulated line "
                   "over random terrain (mean 500 m, 10 m cells, 128 beams, 120 deg)", 12);
  s.save(out);
}

int run(const Args& args) {
  if (args.get("water-column")) return plot_water_column(args);
  const fs::path out = *args.get("out");
  fs::create_directories(out);
  const std::string only = args.get_or("figure", "all");
  if (only == "all" || only == "9") figure9(out / "fig9_ray_paths.svg");
  if (only == "all" || only == "10") figure10(out / "fig10_svp_errors.svg");
  if (only == "all" || only == "11") figure11(out / "fig11_error_maps.svg");
  if (only != "all" && only != "9" && only != "10" && only != "11")
    throw UsageError("--figure must be 9, 10, 11 or all");
  std::cout << "figures written to " << out.string() << '\n';
  return 0;
}

const Registrar registrar{Command{
    "plot",
    "render the paper's Figures 9-11 as SVG, or a water-column fan and echogram",
    "",
    {
        {"out", "DIR", "output directory (created)", true},
        {"figure", "N", "only figure 9, 10 or 11 (default all)", false},
        {"water-column", "FILE", "instead: one fan and the echogram of a water-column file "
                                 "(mbemu simulate --water-column's water_column.mbwc)", false},
        {"ping", "N", "with --water-column: the fan to draw (file order, from 0; default 0)", false},
        {"format", "svg|png", "with --water-column: svg (default, with axes) or png", false},
        {"db-range", "LO:HI", "with --water-column: the colour scale (default: from the fan)", false},
    },
    run}};

}  // namespace
}  // namespace mbemu::tools
