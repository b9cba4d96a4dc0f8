// mbemu simulate: a whole survey line offline, as fast as the machine allows. The sonar of a
// simulation config flies a navigation source (an NMEA/attitude log, or a survey-line plan run
// by drivers::NavGenerator) over a terrain; every ping goes to DIR/soundings.csv (see
// src/sim/soundings_csv.hpp) and to the datagram files of the codecs (DIR/line.kmall, .all,
// .s7k); with --water-column each ping's fan too, where a recording puts it (line.kmwcd,
// line.wcd, 7018 in line.s7k). Deterministic for a seed.

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "drivers/nav_generator.hpp"
#include "drivers/nav_log.hpp"
#include "protocols/codec.hpp"
#include "protocols/synthesis.hpp"
#include "src/core/synthetic_terrain.hpp"
#include "src/core/tracer_factory.hpp"
#include "src/geo/svp_file.hpp"
#include "src/geo/terrain.hpp"
#include "src/model/config_error.hpp"
#include "src/sim/frames.hpp"
#include "src/sim/nav_buffer.hpp"
#include "src/sim/sim_config.hpp"
#include "src/sim/sonar.hpp"
#include "src/sim/soundings_csv.hpp"
#include "tools/cli.hpp"

namespace mbemu::tools {
namespace {

namespace fs = std::filesystem;

// ---------------------------------------------------------------- navigation sources

/// Feeds a NavBuffer with samples in time order, ahead of the ping being simulated.
class NavSource {
 public:
  virtual ~NavSource() = default;
  /// Pushes every sample with time <= t_utc_ns not pushed yet.
  virtual void feed_until(model::UtcNs t_utc_ns, sim::NavBuffer& nav) = 0;
  [[nodiscard]] virtual model::UtcNs start_utc_ns() const = 0;
  /// End of the navigation (the last ping is before it).
  [[nodiscard]] virtual model::UtcNs end_utc_ns() const = 0;
  /// Positions along the track (for the extent of a synthetic terrain).
  [[nodiscard]] virtual std::vector<Eigen::Vector2d> track_lat_lon() const = 0;
};

/// A survey line planned through waypoints (drivers::NavGenerator), sampled at 10 Hz
/// (position) and 50 Hz (attitude).
class PlanSource final : public NavSource {
 public:
  explicit PlanSource(drivers::NavGeneratorConfig cfg) : gen_(std::move(cfg)) {
    t_pos_ = t_att_ = gen_.config().start_utc_ns;
  }
  void feed_until(model::UtcNs t, sim::NavBuffer& nav) override {
    for (; t_pos_ <= t; t_pos_ += kPosStepNs) nav.push(gen_.position_at(t_pos_));
    for (; t_att_ <= t; t_att_ += kAttStepNs) nav.push(gen_.attitude_at(t_att_));
  }
  [[nodiscard]] model::UtcNs start_utc_ns() const override { return gen_.config().start_utc_ns; }
  [[nodiscard]] model::UtcNs end_utc_ns() const override {
    return gen_.config().start_utc_ns +
           model::seconds_to_ns(gen_.path_length_m() / gen_.config().speed_m_s);
  }
  [[nodiscard]] std::vector<Eigen::Vector2d> track_lat_lon() const override {
    std::vector<Eigen::Vector2d> out;
    for (const drivers::Waypoint& w : gen_.config().waypoints) out.emplace_back(w.lat_deg, w.lon_deg);
    return out;
  }

 private:
  static constexpr model::UtcNs kPosStepNs = 100'000'000;
  static constexpr model::UtcNs kAttStepNs = 20'000'000;
  drivers::NavGenerator gen_;
  model::UtcNs t_pos_ = 0, t_att_ = 0;
};

/// A recorded log. Without attitude records, heading comes from HDT (or the course over
/// ground) with zero roll, pitch and heave.
class LogSource final : public NavSource {
 public:
  explicit LogSource(const std::string& path) {
    drivers::NavLog log = drivers::read_nav_log(path);
    positions_ = std::move(log.positions);
    attitudes_ = std::move(log.attitudes);
    std::erase_if(positions_, [](const model::PositionSample& p) {
      return p.t_utc_ns == 0 || p.gga_quality == 0 || !std::isfinite(p.lat_deg);
    });
    std::stable_sort(positions_.begin(), positions_.end(),
                     [](const auto& a, const auto& b) { return a.t_utc_ns < b.t_utc_ns; });
    if (positions_.size() < 2)
      throw model::ConfigError(path, 0, "", "the log holds fewer than two usable position fixes");
    if (attitudes_.empty()) {
      if (!log.headings.empty()) {
        for (const drivers::HeadingSample& h : log.headings) {
          model::AttitudeSample a;
          a.t_utc_ns = h.t_utc_ns;
          a.heading_deg = h.heading_deg;
          attitudes_.push_back(a);
        }
      } else {
        for (const model::PositionSample& p : positions_) {
          model::AttitudeSample a;
          a.t_utc_ns = p.t_utc_ns;
          a.heading_deg = std::isfinite(p.cog_deg) ? static_cast<double>(p.cog_deg) : 0.0;
          attitudes_.push_back(a);
        }
      }
      std::cerr << "mbemu simulate: " << path << ": no attitude records; heading from "
                << (log.headings.empty() ? "course over ground" : "HDT")
                << ", roll/pitch/heave zero\n";
    }
    std::stable_sort(attitudes_.begin(), attitudes_.end(),
                     [](const auto& a, const auto& b) { return a.t_utc_ns < b.t_utc_ns; });
  }
  void feed_until(model::UtcNs t, sim::NavBuffer& nav) override {
    for (; ip_ < positions_.size() && positions_[ip_].t_utc_ns <= t; ++ip_) nav.push(positions_[ip_]);
    for (; ia_ < attitudes_.size() && attitudes_[ia_].t_utc_ns <= t; ++ia_) nav.push(attitudes_[ia_]);
  }
  [[nodiscard]] model::UtcNs start_utc_ns() const override {
    return std::max(positions_.front().t_utc_ns, attitudes_.front().t_utc_ns);
  }
  [[nodiscard]] model::UtcNs end_utc_ns() const override {
    return std::min(positions_.back().t_utc_ns, attitudes_.back().t_utc_ns);
  }
  [[nodiscard]] std::vector<Eigen::Vector2d> track_lat_lon() const override {
    std::vector<Eigen::Vector2d> out;
    for (const auto& p : positions_) out.emplace_back(p.lat_deg, p.lon_deg);
    return out;
  }

 private:
  std::vector<model::PositionSample> positions_;
  std::vector<model::AttitudeSample> attitudes_;
  std::size_t ip_ = 0, ia_ = 0;
};

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::string cur;
  std::istringstream in(s);
  while (std::getline(in, cur, sep)) out.push_back(cur);
  return out;
}

double to_number(const std::string& s, const std::string& where) {
  try {
    std::size_t used = 0;
    const double v = std::stod(s, &used);
    if (used != s.size() || !std::isfinite(v)) throw std::invalid_argument(s);
    return v;
  } catch (const std::exception&) {
    throw UsageError(where + ": '" + s + "' is not a number");
  }
}

/// A plan: items "LAT,LON" (waypoints), "speed_m_s=V", "start=ISO8601"-less epoch seconds
/// "start_utc_s=T", "seed=N". Items separated by ';' (inline) or lines (file, '#' comments).
drivers::NavGeneratorConfig parse_plan(const std::vector<std::string>& items, const std::string& where,
                                       std::uint64_t seed) {
  drivers::NavGeneratorConfig cfg;
  cfg.loop = false;
  cfg.seed = seed;
  cfg.speed_m_s = 4.0;
  cfg.start_utc_ns = model::from_civil(2024, 6, 1, 12, 0, 0);
  for (std::string item : items) {
    if (auto h = item.find('#'); h != std::string::npos) item.resize(h);
    item.erase(0, item.find_first_not_of(" \t\r"));
    item.erase(item.find_last_not_of(" \t\r") + 1);
    if (item.empty()) continue;
    if (auto eq = item.find('='); eq != std::string::npos) {
      const std::string key = item.substr(0, eq), value = item.substr(eq + 1);
      if (key == "speed_m_s") cfg.speed_m_s = to_number(value, where + " speed_m_s");
      else if (key == "start_utc_s") cfg.start_utc_ns = model::seconds_to_ns(to_number(value, where + " start_utc_s"));
      else if (key == "roll_deg") cfg.motion.roll_deg.amplitude = to_number(value, where + " roll_deg");
      else if (key == "pitch_deg") cfg.motion.pitch_deg.amplitude = to_number(value, where + " pitch_deg");
      else if (key == "heave_m") cfg.motion.heave_m.amplitude = to_number(value, where + " heave_m");
      else if (key == "yaw_deg") cfg.motion.yaw_deg.amplitude = to_number(value, where + " yaw_deg");
      else throw UsageError(where + ": unknown plan key '" + key +
                            "' (speed_m_s, start_utc_s, roll_deg, pitch_deg, heave_m, yaw_deg)");
      continue;
    }
    std::replace(item.begin(), item.end(), ' ', ',');
    std::vector<std::string> f;
    for (const std::string& x : split(item, ','))
      if (!x.empty()) f.push_back(x);
    if (f.size() != 2) throw UsageError(where + ": waypoint '" + item + "' is not LAT,LON");
    cfg.waypoints.push_back({to_number(f[0], where + " latitude"), to_number(f[1], where + " longitude")});
  }
  if (cfg.waypoints.size() < 2) throw UsageError(where + ": a plan needs at least two waypoints");
  return cfg;
}

std::unique_ptr<NavSource> make_nav_source(const std::string& spec, std::uint64_t seed) {
  if (spec.rfind("plan:", 0) == 0)
    return std::make_unique<PlanSource>(parse_plan(split(spec.substr(5), ';'), "--nav plan", seed));
  if (fs::path(spec).extension() == ".plan") {
    std::ifstream in(spec);
    if (!in) throw model::ConfigError(spec, 0, "", "cannot open the plan file");
    std::vector<std::string> lines;
    for (std::string line; std::getline(in, line);) lines.push_back(line);
    return std::make_unique<PlanSource>(parse_plan(lines, spec, seed));
  }
  return std::make_unique<LogSource>(spec);
}

// ---------------------------------------------------------------- terrain

/// "synthetic:flat:DEPTH" or "synthetic:rough:MEAN:RELIEF[:SEED]": a grid covering the track
/// with a margin for the swath; else a raster file.
geo::Terrain make_terrain(const std::string& spec, const NavSource& nav, double half_swath_deg,
                          double max_range_m) {
  if (spec.rfind("synthetic:", 0) != 0) return geo::load_terrain(spec);
  const std::vector<std::string> f = split(spec.substr(10), ':');
  if (f.empty() || (f[0] != "flat" && f[0] != "rough") || (f[0] == "flat" && f.size() != 2) ||
      (f[0] == "rough" && f.size() != 3 && f.size() != 4))
    throw UsageError("--terrain synthetic:flat:DEPTH_M or synthetic:rough:MEAN_M:RELIEF_M[:SEED]");
  const double depth_m = to_number(f[1], "--terrain depth");
  const std::vector<Eigen::Vector2d> track = nav.track_lat_lon();
  const double lat0 = track.front().x(), lon0 = track.front().y();
  // Extent of the track in a local frame at its first point.
  auto probe = std::make_shared<core::HeightField>(2, 2, 0.0, 0.0, 1.0, std::vector<float>(4, 1.0F));
  const geo::Terrain frame = geo::place_terrain(probe, lat0, lon0, "probe");
  double xmin = 0, xmax = 0, ymin = 0, ymax = 0;
  for (const Eigen::Vector2d& ll : track) {
    const Eigen::Vector2d g = frame.to_grid(ll.x(), ll.y());
    xmin = std::min(xmin, g.x()); xmax = std::max(xmax, g.x());
    ymin = std::min(ymin, g.y()); ymax = std::max(ymax, g.y());
  }
  const double margin_m = std::min(max_range_m, 1.2 * depth_m * std::tan(sim::deg2rad(half_swath_deg)) + 100.0);
  xmin -= margin_m; xmax += margin_m; ymin -= margin_m; ymax += margin_m;
  double cell_m = std::max(1.0, depth_m / 100.0);
  if (f[0] == "rough") cell_m = 10.0;  // the paper's 10 m x 10 m
  while ((xmax - xmin) / cell_m * (ymax - ymin) / cell_m > 16e6) cell_m *= 1.5;
  core::GridSpec grid;
  grid.cell_m = cell_m;
  grid.x0_m = xmin;
  grid.y0_m = ymin;
  grid.rows_north = static_cast<std::size_t>((xmax - xmin) / cell_m) + 2;
  grid.cols_east = static_cast<std::size_t>((ymax - ymin) / cell_m) + 2;
  core::HeightField field =
      f[0] == "flat" ? core::flat_terrain(grid, depth_m)
                     : core::rough_terrain(grid, depth_m, to_number(f[2], "--terrain relief"),
                                           f.size() == 4 ? static_cast<std::uint64_t>(to_number(f[3], "--terrain seed")) : 1);
  std::ostringstream d;
  d << spec << ", " << grid.rows_north << " x " << grid.cols_east << " nodes of " << cell_m << " m";
  return geo::place_terrain(std::make_shared<core::HeightField>(std::move(field)), lat0, lon0, d.str());
}

// ---------------------------------------------------------------- outputs

class FileOut {
 public:
  explicit FileOut(const fs::path& p) : path_(p), out_(p, std::ios::binary) {
    if (!out_) throw model::ConfigError(p.string(), 0, "", "cannot create the output file");
  }
  void write(std::span<const std::uint8_t> b) {
    out_.write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
  }
  void write(const std::string& s) { out_.write(s.data(), static_cast<std::streamsize>(s.size())); }
  void close() {
    out_.close();
    if (!out_) throw model::ConfigError(path_.string(), 0, "", "write failed");
  }

 private:
  fs::path path_;
  std::ofstream out_;
};

struct DatagramOut {
  const protocols::Codec* codec = nullptr;
  std::filesystem::path path;
  std::unique_ptr<FileOut> file;
  std::unique_ptr<protocols::RecordSink> sink;
  // The water-column companion (Codec::water_column_extension, as a recorder routes it):
  // line.kmwcd, line.wcd through the same codec's writer; none for .s7k (7018 in the file).
  std::filesystem::path wc_path;
  std::unique_ptr<FileOut> wc_file;
  std::unique_ptr<protocols::RecordSink> wc_sink;
  /// Where a WaterColumn record goes.
  [[nodiscard]] protocols::RecordSink& water_column_sink() const { return wc_sink ? *wc_sink : *sink; }
};

void progress(std::size_t done, std::size_t total, double elapsed_s) {
  const int width = 40;
  const double f = total ? static_cast<double>(done) / static_cast<double>(total) : 1.0;
  const int fill = static_cast<int>(f * width);
  std::fprintf(stderr, "\r[%s%s] %3d%% %zu/%zu pings %.1f s", std::string(static_cast<std::size_t>(fill), '#').c_str(),
               std::string(static_cast<std::size_t>(width - fill), ' ').c_str(),
               static_cast<int>(f * 100.0), done, total, elapsed_s);
}

int run(const Args& args) {
  const std::string config_path = *args.get("config");
  sim::SimulationConfig cfg = sim::load_simulation_config(config_path);
  if (args.get("seed")) cfg.sonar.seed = static_cast<std::uint64_t>(args.integer_or("seed", 1));
  const long max_pings = args.integer_or("pings", 0);
  if (max_pings < 0) throw UsageError("--pings must not be negative");
  const fs::path out_dir = *args.get("out");
  fs::create_directories(out_dir);

  std::unique_ptr<NavSource> nav_source = make_nav_source(*args.get("nav"), cfg.sonar.seed);
  auto terrain = std::make_shared<const geo::Terrain>(
      make_terrain(*args.get("terrain"), *nav_source, cfg.sonar.preset.half_swath_deg(),
                   cfg.sonar.preset.max_range_m));
  model::SoundVelocityProfile svp_cast;
  core::SvpLayers svp = core::SvpLayers::constant(1500.0);
  if (auto svp_path = args.get("svp")) {
    svp_cast = geo::load_svp(*svp_path);
    svp = geo::to_layers(svp_cast);
  } else {
    svp_cast.points = {{0.0, 1500.0, 0.0, 0.0}, {12000.0, 1500.0, 0.0, 0.0}};
    std::cerr << "mbemu simulate: no --svp: isovelocity water, 1500 m/s\n";
  }
  const std::string method = args.get_or("tracer", "hasrm");
  std::shared_ptr<const core::Tracer> tracer;
  try {
    tracer = core::make_tracer(method, terrain->shared_height_field());
  } catch (const std::invalid_argument& e) {
    throw UsageError(std::string("--tracer: ") + e.what());
  }
  // Objects on the seabed (the config's scene.objects): traced with the terrain.
  const std::vector<sim::PlacedObject> objects = sim::place_all(cfg.scene, *terrain);
  if (!objects.empty()) tracer = sim::make_scene(tracer, objects);
  // Logged positions are the GNSS antenna's; a plan flies the reference point.
  cfg.sonar.positions_at_antenna = dynamic_cast<const LogSource*>(nav_source.get()) != nullptr;
  sim::Sonar sonar(cfg.sonar, tracer, terrain, svp);

  // Outputs: the CSV and every codec present.
  FileOut csv(out_dir / "soundings.csv");
  csv.write(std::string(sim::kSoundingsCsvHeader) + "\n");
  std::vector<DatagramOut> datagrams;
  const std::vector<std::string> formats = split(args.get_or("formats", "kmall,all,s7k"), ',');
  for (const std::string& name : formats) {
    if (name.empty() || name == "none") continue;
    const protocols::Codec* codec = protocols::codec_for_name(name);
    if (codec == nullptr) throw UsageError("--formats: unknown format '" + name + "' (kmall, all, s7k)");
    DatagramOut d;
    d.codec = codec;
    d.path = out_dir / ("line" + std::string(codec->extension));
    d.file = std::make_unique<FileOut>(d.path);
    FileOut* f = d.file.get();
    d.sink = codec->make_writer([f](std::span<const std::uint8_t> b) { f->write(b); },
                                cfg.sonar.installation);
    datagrams.push_back(std::move(d));
  }

  // Water column (--water-column, or water_column.enabled in the config): every fan through
  // the codecs, beside each recording or inside it (DatagramOut::water_column_sink).
  const bool with_wc = args.flag("water-column") || cfg.sonar.water_column.enabled;
  // The fan lives in its record, so a ping reuses its buffers and nothing is copied to write it.
  protocols::Record wc_rec{model::WaterColumn{}};
  model::WaterColumn& wc = std::get<model::WaterColumn>(wc_rec);
  std::size_t wc_samples = 0, wc_fans = 0;
  if (with_wc) {
    for (DatagramOut& d : datagrams) {
      if (d.codec->water_column_extension.empty()) continue;
      d.wc_path = fs::path(d.path).replace_extension(d.codec->water_column_extension);
      d.wc_file = std::make_unique<FileOut>(d.wc_path);
      FileOut* f = d.wc_file.get();
      d.wc_sink = d.codec->make_writer([f](std::span<const std::uint8_t> b) { f->write(b); },
                                       cfg.sonar.installation);
    }
  }

  sim::NavBuffer nav(8192, 1.0);
  // The first ping once navigation is flowing; the last before it ends.
  model::UtcNs t = nav_source->start_utc_ns() + 200'000'000;
  const model::UtcNs t_end = nav_source->end_utc_ns() - 500'000'000;
  const double line_s = model::seconds_between(t, t_end);
  if (line_s <= 0.0) throw UsageError("--nav: the navigation is too short to ping");
  const std::size_t expected_pings =
      max_pings > 0 ? static_cast<std::size_t>(max_pings)
                    : static_cast<std::size_t>(line_s / std::max(sonar.next_ping_interval_s(), 1e-3)) + 1;
  svp_cast.t_utc_ns = t;
  for (DatagramOut& d : datagrams) d.sink->write(protocols::Record{svp_cast});

  const bool tty = isatty(STDERR_FILENO) != 0;
  const auto wall0 = std::chrono::steady_clock::now();
  model::Ping ping;
  std::string rows;
  std::size_t n_pings = 0, n_valid = 0, n_beams = 0, shown = 0;
  const model::UtcNs t_first = t;
  while (t <= t_end && (max_pings == 0 || n_pings < static_cast<std::size_t>(max_pings))) {
    // Navigation up to beyond the longest receive time.
    nav_source->feed_until(t + 2 * model::kNsPerSecond + model::seconds_to_ns(2.0 * sonar.next_ping_interval_s()), nav);
    sonar.ping(t, nav, ping, with_wc ? &wc : nullptr);
    rows.clear();
    sim::append_soundings_csv(ping, sonar.last_truth(), rows);
    csv.write(rows);
    if (!datagrams.empty()) {
      const protocols::Record pos_rec{protocols::position_of(ping)};
      const protocols::Record att_rec{protocols::AttitudeBlock{protocols::attitude_of(ping)}};
      const protocols::Record ping_rec{ping};
      for (DatagramOut& d : datagrams) {
        d.sink->write(pos_rec);
        d.sink->write(att_rec);
        d.sink->write(ping_rec);
      }
    }
    if (with_wc && !wc.beams.empty()) {
      // After its ping, as a sonar sends them.
      for (DatagramOut& d : datagrams) d.water_column_sink().write(wc_rec);
      wc_samples += wc.total_samples();
      ++wc_fans;
    }
    ++n_pings;
    n_beams += ping.soundings.size();
    n_valid += ping.valid_soundings();
    t += model::seconds_to_ns(sonar.next_ping_interval_s());
    if (tty && (n_pings * 100 / std::max<std::size_t>(expected_pings, 1) > shown || n_pings == 1)) {
      shown = n_pings * 100 / std::max<std::size_t>(expected_pings, 1);
      progress(std::min(n_pings, expected_pings), expected_pings,
               std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count());
    }
  }
  for (DatagramOut& d : datagrams) {
    if (d.wc_sink) {
      d.wc_sink->finish();
      d.wc_file->close();
    }
    d.sink->finish();
    d.file->close();
    if (d.codec->finalize_file != nullptr && !d.codec->finalize_file(d.path))
      throw std::runtime_error("completing " + d.path.string() + " failed");
  }
  csv.close();
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  const double sim_s = model::seconds_between(t_first, t);
  if (tty) std::fputc('\n', stderr);
  std::printf("simulated %zu pings (%.1f s of survey) in %.2f s wall: %.1fx real time\n", n_pings,
              sim_s, wall_s, wall_s > 0 ? sim_s / wall_s : 0.0);
  std::printf("soundings: %zu of %zu beams valid (%.1f %%)\n", n_valid, n_beams,
              n_beams ? 100.0 * static_cast<double>(n_valid) / static_cast<double>(n_beams) : 0.0);
  std::printf("terrain: %s\ntracer: %s\nsonar: %s (%s), %d beams x %d rays, seed %llu\noutput: %s\n",
              terrain->description().c_str(), tracer->name(), cfg.sonar.preset.model_name.c_str(),
              cfg.preset_file.c_str(), cfg.sonar.preset.beams_per_swath,
              cfg.sonar.preset.rays_per_beam, static_cast<unsigned long long>(cfg.sonar.seed),
              out_dir.string().c_str());
  if (with_wc) {
    std::printf("water column: %zu fans, %zu samples (%zu per ping)", wc_fans, wc_samples,
                n_pings ? wc_samples / n_pings : 0);
    for (const DatagramOut& d : datagrams)
      std::printf(", %s", (d.wc_sink ? d.wc_path : d.path).filename().string().c_str());
    std::printf("\n");
  }
  return 0;
}

const Registrar registrar{Command{
    "simulate",
    "simulate a survey line offline: soundings.csv plus .kmall/.all/.s7k",
    "",
    {
        {"config", "FILE", "simulation config (YAML; see config/sim-example.yaml)", true},
        {"nav", "SPEC", "NMEA/attitude log, a .plan file, or plan:LAT,LON;LAT,LON[;speed_m_s=V]", true},
        {"terrain", "FILE", "raster (GeoTIFF, BAG, ...) or synthetic:flat:D / synthetic:rough:D:R[:SEED]", true},
        {"out", "DIR", "output directory (created)", true},
        {"svp", "FILE", "true sound velocity profile (CSV, .asvp, .svp); default 1500 m/s", false},
        {"seed", "N", "override the config's seed", false},
        {"pings", "N", "stop after N pings (default: the whole line)", false},
        {"formats", "LIST", "datagram files: kmall,all,s7k (default all three; none)", false},
        {"tracer", "METHOD", "ray-seabed intersection: hasrm (default), dasrm or bvh", false},
        {"water-column", "", "also simulate every ping's water column (the config's water_column "
                             "section): line.kmwcd, line.wcd, 7018 in line.s7k", false},
    },
    run}};

}  // namespace
}  // namespace mbemu::tools
