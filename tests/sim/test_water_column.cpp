// The water-column stage on its own: a flat seabed fan built analytically (constant sound speed,
// straight rays), so every expected sample follows from the geometry.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "src/core/ray.hpp"
#include "src/core/svp_layers.hpp"
#include "src/sim/acoustics.hpp"
#include "src/sim/beam_fan.hpp"
#include "src/sim/frames.hpp"
#include "src/sim/water_column.hpp"

using namespace mbemu;

namespace {

constexpr double kC = 1500.0;

sim::SonarPreset wc_preset() {
  sim::SonarPreset p;
  p.key = "wc-test";
  p.beams_per_swath = 121;
  p.swath_deg = 120.0;
  p.sample_rate_hz = 40'000.0;
  p.pulse_length_s = 1.0e-4;
  p.source_level_db = 215.0;
  p.max_range_m = 1000.0;
  return p;
}

/// A fan over a flat seabed depth_m below a transducer at the surface (heading north: across =
/// east), straight rays at kC; the detection is the centre ray's.
struct FlatFan {
  model::Ping ping;
  core::SvpLayers svp = core::SvpLayers::constant(kC);
  std::vector<sim::WaterColumnBeamInput> beams;
  std::vector<sim::SeabedArrival> echoes;
  std::vector<double> beam_angle_rad;

  FlatFan(const sim::SonarPreset& p, double depth_m, int rays = 25) {
    ping.sound_speed_at_tx_m_s = static_cast<float>(kC);
    ping.ping_counter = 7;
    beam_angle_rad = sim::beam_angles_rad(p.beams_per_swath, sim::deg2rad(p.half_swath_deg()),
                                          sim::BeamSpacing::equiangular);
    const auto offsets = sim::ray_offsets(rays, sim::deg2rad(0.5 * p.beam_width_along_deg),
                                          sim::deg2rad(0.5 * p.beam_width_across_deg));
    for (const double th : beam_angle_rad) {
      sim::WaterColumnBeamInput b;
      b.beam_angle_re_vertical_deg = static_cast<float>(sim::rad2deg(th));
      b.axis_dir_ned = Eigen::Vector3d(0.0, std::sin(th), std::cos(th));
      b.detected_twtt_s = 2.0 * depth_m / (kC * std::cos(th));
      b.first_echo = static_cast<std::uint32_t>(echoes.size());
      for (const sim::RayOffset& o : offsets) {
        const double ac = th + o.across_rad / std::max(std::cos(th), 0.1);
        const Eigen::Vector3d u =
            Eigen::Vector3d(std::sin(o.along_rad), std::sin(ac) * std::cos(o.along_rad),
                            std::cos(ac) * std::cos(o.along_rad))
                .normalized();
        const double r = depth_m / u.z();
        const double inc = std::acos(u.z());
        sim::SeabedArrival e;
        e.twtt_s = 2.0 * r / kC;
        e.path_m = r;
        e.incidence_rad = inc;
        e.backscatter_lin = std::pow(10.0, 0.1 * sim::backscatter_db(inc, p.bs_normal_db, p.bs_oblique_db,
                                                                     sim::deg2rad(p.specular_width_deg)));
        e.weight = o.weight;
        echoes.push_back(e);
      }
      b.num_echoes = static_cast<std::uint32_t>(offsets.size());
      beams.push_back(b);
    }
  }
  [[nodiscard]] sim::WaterColumnInput input() const {
    sim::WaterColumnInput in;
    in.ping = &ping;
    in.svp = &svp;
    in.absorption_db_per_km = 60.0;
    in.beams = beams;
    in.echoes = echoes;
    return in;
  }
};

sim::WaterColumnConfig quiet_config() {
  sim::WaterColumnConfig c;
  c.enabled = true;
  c.speckle = false;
  return c;
}

std::span<const std::int16_t> samples_of(const model::WaterColumn& wc, std::size_t beam) {
  const model::WaterColumnBeam& b = wc.beams[beam];
  return std::span(wc.amplitude_cdb).subspan(b.first_sample, b.num_samples);
}

/// Index of the loudest sample in [from, to).
std::size_t loudest(std::span<const std::int16_t> s, std::size_t from, std::size_t to) {
  to = std::min(to, s.size());
  return static_cast<std::size_t>(std::max_element(s.begin() + static_cast<std::ptrdiff_t>(from),
                                                   s.begin() + static_cast<std::ptrdiff_t>(to)) -
                                  s.begin());
}

}  // namespace

TEST_CASE("On a flat seabed each beam's bottom sample is its sounding's range and its echo peaks there",
          "[sim][water_column]") {
  const sim::SonarPreset p = wc_preset();
  const double depth_m = GENERATE(20.0, 52.0, 200.0);
  const FlatFan fan(p, depth_m);
  sim::WaterColumnSim wcs(quiet_config(), p, 1);
  model::WaterColumn wc;
  wcs.compute(fan.input(), wc);
  const double fs = wcs.sample_rate_hz();
  CHECK(wc.sample_rate_hz == Approx(10'000.0));
  REQUIRE(wc.beams.size() == fan.beams.size());
  CHECK(wc.ping_counter == 7);
  for (std::size_t b = 0; b < wc.beams.size(); ++b) {
    INFO("beam " << b << " at " << fan.beams[b].beam_angle_re_vertical_deg << " deg");
    const double sounding_samples = fan.beams[b].detected_twtt_s * fs;
    CHECK(std::fabs(static_cast<double>(wc.beams[b].detected_range_samples) - sounding_samples) <= 0.5);
    // The echo's loudest sample (after the side-lobe arc's neighbourhood) at the bottom, within
    // one sample near nadir, within the echo's spread outside.
    const auto s = samples_of(wc, b);
    const double nadir_samples = 2.0 * depth_m / kC * fs;
    const auto from = static_cast<std::size_t>(0.5 * (nadir_samples + sounding_samples));
    const std::size_t peak = b == 60 ? loudest(s, 1, s.size()) : loudest(s, std::max<std::size_t>(from, 1), s.size());
    const double th = std::fabs(fan.beam_angle_rad[b]);
    const double spread_samples = 2.0 * depth_m / (kC * std::cos(th)) * sim::deg2rad(1.0) * std::tan(th) * fs;
    CHECK(std::fabs(static_cast<double>(peak) - sounding_samples) <= 1.0 + spread_samples);
  }
}

TEST_CASE("A point target appears at the beam and sample the geometry predicts", "[sim][water_column]") {
  const sim::SonarPreset p = wc_preset();
  const FlatFan fan(p, 80.0);
  sim::WaterColumnConfig c = quiet_config();
  // On the axis of beam 80 (20 deg to starboard), 40 m out: grid x north = along, y east = across.
  const std::size_t beam = 80;
  const double th = fan.beam_angle_rad[beam];
  const double range_m = 40.0;
  c.points.push_back(sim::PointTarget{0.0, range_m * std::sin(th), range_m * std::cos(th), -10.0});
  sim::WaterColumnSim wcs(c, p, 1);
  model::WaterColumn wc;
  wcs.compute(fan.input(), wc);
  const double fs = wcs.sample_rate_hz();
  const auto expected = static_cast<std::size_t>(std::lround(2.0 * range_m / kC * fs));
  // In its beam: the loudest sample before the seabed is the target's.
  const auto s = samples_of(wc, beam);
  const std::size_t bottom = wc.beams[beam].detected_range_samples;
  const std::size_t peak = loudest(s, 2, bottom - 5);
  CHECK(std::abs(static_cast<long>(peak) - static_cast<long>(expected)) <= 1);
  // At that sample: the loudest beam is its beam.
  std::size_t best_beam = 0;
  std::int16_t best = std::numeric_limits<std::int16_t>::min();
  for (std::size_t b = 0; b < wc.beams.size(); ++b) {
    const std::int16_t v = samples_of(wc, b)[peak];
    if (v > best) {
      best = v;
      best_beam = b;
    }
  }
  CHECK(best_beam == beam);
  // Without the target the sample is far quieter.
  sim::WaterColumnSim empty(quiet_config(), p, 1);
  model::WaterColumn wc0;
  empty.compute(fan.input(), wc0);
  CHECK(samples_of(wc, beam)[peak] > samples_of(wc0, beam)[peak] + 2000);  // +20 dB
}

TEST_CASE("The side-lobe arc sits at the minimum slant range in every beam", "[sim][water_column]") {
  const sim::SonarPreset p = wc_preset();
  const double depth_m = 60.0;
  const FlatFan fan(p, depth_m);
  sim::WaterColumnSim wcs(quiet_config(), p, 1);
  model::WaterColumn wc;
  wcs.compute(fan.input(), wc);
  const double fs = wcs.sample_rate_hz();
  const double arc_samples = 2.0 * depth_m / kC * fs;  // the nadir range
  for (const std::size_t b : {0UL, 10UL, 25UL, 35UL, 85UL, 100UL, 120UL}) {
    INFO("beam " << b);
    const auto s = samples_of(wc, b);
    const std::size_t bottom = wc.beams[b].detected_range_samples;
    // The loudest sample in the water (before this beam's own echo) is the arc.
    const std::size_t peak = loudest(s, 2, bottom - bottom / 20);
    CHECK(std::fabs(static_cast<double>(peak) - arc_samples) <= 2.0);
  }
  // Without side lobes there is no arc.
  sim::WaterColumnConfig c = quiet_config();
  c.side_lobe_db = -80.0;
  sim::WaterColumnSim no_lobes(c, p, 1);
  model::WaterColumn wc1;
  no_lobes.compute(fan.input(), wc1);
  const auto arc = static_cast<std::size_t>(std::lround(arc_samples));
  CHECK(samples_of(wc, 0)[arc] > samples_of(wc1, 0)[arc] + 2000);
}

TEST_CASE("Water-column samples follow the beam's curved ray through the SVP", "[sim][water_column]") {
  sim::SonarPreset p = wc_preset();
  // A strong gradient: rays bend and the straight range differs from the time by many samples.
  const std::vector<double> z_m{0.0, 400.0}, c_m_s{1540.0, 1440.0};
  const core::SvpLayers svp(z_m, c_m_s);
  FlatFan fan(p, 300.0);
  fan.svp = svp;
  fan.ping.sound_speed_at_tx_m_s = 1540.0F;
  const std::size_t beam = 110;  // 50 deg
  core::Ray ray;
  REQUIRE(ray.init(svp, Eigen::Vector3d::Zero(), fan.beams[beam].axis_dir_ned));
  const double t1_s = 0.12;
  core::RayPoint pt;
  REQUIRE(ray.at_time(t1_s, pt));
  const Eigen::Vector3d q = ray.position(pt);
  sim::WaterColumnConfig c = quiet_config();
  c.points.push_back(sim::PointTarget{q.x(), q.y(), q.z(), 0.0});
  sim::WaterColumnSim wcs(c, p, 1);
  model::WaterColumn wc;
  wcs.compute(fan.input(), wc);
  const double fs = wcs.sample_rate_hz();
  const auto s = samples_of(wc, beam);
  const std::size_t peak = loudest(s, 2, wc.beams[beam].detected_range_samples - 10);
  const double on_ray = 2.0 * t1_s * fs;
  const double straight = 2.0 * q.norm() / 1540.0 * fs;
  REQUIRE(std::fabs(on_ray - straight) > 10.0);  // the case discriminates
  CHECK(std::fabs(static_cast<double>(peak) - on_ray) <= 1.5);
}

TEST_CASE("The volume-backscatter profile shows at its depth", "[sim][water_column]") {
  const sim::SonarPreset p = wc_preset();
  const FlatFan fan(p, 100.0);
  sim::WaterColumnConfig c = quiet_config();
  c.side_lobe_db = -80.0;
  c.sv_profile = {{0.0, -100.0}, {39.0, -100.0}, {40.0, -50.0}, {50.0, -50.0}, {51.0, -100.0}};
  sim::WaterColumnSim wcs(c, p, 1);
  model::WaterColumn wc;
  wcs.compute(fan.input(), wc);
  const double fs = wcs.sample_rate_hz();
  const auto s = samples_of(wc, 60);  // nadir
  const auto at = [&](double range_m) { return s[static_cast<std::size_t>(2.0 * range_m / kC * fs)]; };
  CHECK(at(45.0) > at(30.0) + 3000);  // the layer is 50 dB stronger, TVG 30 log R differs 1.8 dB
  CHECK(at(45.0) > at(60.0) + 3000);
}

TEST_CASE("The water column is deterministic for a seed and its speckle depends on it", "[sim][water_column]") {
  const sim::SonarPreset p = wc_preset();
  const FlatFan fan(p, 40.0);
  sim::WaterColumnConfig c;
  c.enabled = true;
  c.phase = model::WaterColumnPhase::bits16;
  c.schools.push_back(sim::FishSchool{10.0, 5.0, 20.0, 10.0, 6.0, 4.0, 30.0, 0.5, -40.0});
  c.plumes.push_back(sim::GasPlume{0.0, -10.0, 40.0, 5.0, 0.2, 0.05, 0.0, 3.0, 0.4, -45.0});
  model::WaterColumn a, b, d;
  sim::WaterColumnSim s1(c, p, 42), s2(c, p, 42), s3(c, p, 43);
  s1.compute(fan.input(), a);
  s2.compute(fan.input(), b);
  s3.compute(fan.input(), d);
  REQUIRE(a.total_samples() > 0);
  CHECK(a.phase_cdeg.size() == a.amplitude_cdb.size());
  CHECK(a.amplitude_cdb == b.amplitude_cdb);
  CHECK(a.phase_cdeg == b.phase_cdeg);
  CHECK(a.amplitude_cdb != d.amplitude_cdb);
}

TEST_CASE("A gas plume rises and drifts with the current from ping to ping", "[sim][water_column]") {
  const sim::SonarPreset p = wc_preset();
  sim::WaterColumnConfig c = quiet_config();
  c.plumes.push_back(sim::GasPlume{0.0, 0.0, 50.0, 10.0, 0.25, 0.1, 0.0, 4.0, 0.0, -45.0});
  sim::WaterColumnSim wcs(c, p, 3);
  const model::UtcNs t0 = 1'700'000'000'000'000'000LL;
  const auto bubbles = wcs.scatterers_at(t0);
  REQUIRE(bubbles.size() == 160);  // 40 m of column at 4 per metre
  for (const sim::Scatterer& s : bubbles) {
    CHECK(s.p_ned.z() <= 50.0);
    CHECK(s.p_ned.z() >= 10.0 - 1e-9);
    // Drift: north offset = 0.1 m/s x age = 0.1 x (50 - depth) / 0.25.
    CHECK(s.p_ned.x() == Approx(0.4 * (50.0 - s.p_ned.z())).margin(1e-6));
  }
  // Two seconds later every bubble alive then has risen half a metre.
  const std::vector<sim::Scatterer> before(bubbles.begin(), bubbles.end());
  const auto later = wcs.scatterers_at(t0 + 2'000'000'000LL);
  REQUIRE(later.size() == before.size());
  // One bubble a second leaves the source: the bubble k of then is the bubble k - 2 of now.
  for (std::size_t k = 2; k < before.size(); ++k) {
    CHECK(later[k - 2].p_ned.z() == Approx(before[k].p_ned.z() - 0.5).margin(1e-6));
    CHECK(later[k - 2].p_ned.x() == Approx(before[k].p_ned.x() + 0.2).margin(1e-6));
  }
}

TEST_CASE("A strong target above the seabed wins the beam's detection, a weak one does not",
          "[sim][water_column]") {
  const sim::SonarPreset p = wc_preset();
  sim::WaterColumnConfig c = quiet_config();
  c.points.push_back(sim::PointTarget{0.0, 0.0, 30.0, 10.0});   // a loud float over nadir
  sim::WaterColumnSim wcs(c, p, 1);
  (void)wcs.scatterers_at(0);
  const double seabed_twtt_s = 2.0 * 50.0 / kC;
  const double seabed_db = 120.0;
  const double t_nadir = wcs.strongest_target_twtt_s(Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ(),
                                                     Eigen::Vector3d::UnitX(), seabed_twtt_s,
                                                     seabed_db, kC, 60.0);
  CHECK(t_nadir == Approx(2.0 * 30.0 / kC));
  // A weak one alone, on its beam's axis: the seabed stays the detection.
  sim::WaterColumnConfig cw = quiet_config();
  cw.points.push_back(sim::PointTarget{0.0, 20.0, 30.0, -60.0});
  sim::WaterColumnSim weak(cw, p, 1);
  (void)weak.scatterers_at(0);
  const Eigen::Vector3d toward_weak = Eigen::Vector3d(0.0, 20.0, 30.0).normalized();
  const double t_weak = weak.strongest_target_twtt_s(Eigen::Vector3d::Zero(), toward_weak,
                                                     Eigen::Vector3d::UnitX(), seabed_twtt_s,
                                                     seabed_db, kC, 60.0);
  CHECK(std::isnan(t_weak));
}

// ---------------------------------------------------------------- through sim::Sonar

#include "tests/sim/sim_fixtures.hpp"

namespace {

constexpr model::UtcNs kT0 = 1'700'000'000LL * model::kNsPerSecond;

struct SonarScene {
  std::shared_ptr<const core::HeightField> field;
  std::shared_ptr<const geo::Terrain> terrain;
  std::shared_ptr<const core::Tracer> tracer;
  sim::NavBuffer nav;
  explicit SonarScene(double depth_m)
      : field(test::flat_field(depth_m)), terrain(test::place(field)),
        tracer(std::make_shared<test::FlatTracer>(depth_m, field)) {
    test::fill_track(nav, *terrain, kT0, 10.0, 0.0, [](double) { return 0.0; });
  }
};

sim::SonarConfig sonar_config(sim::DetectionMode mode, int rays) {
  sim::SonarConfig c;
  c.preset = test::test_preset(101, 60.0, rays, mode);
  c.preset.sample_rate_hz = 40'000.0;
  c.installation = test::plain_installation();
  c.errors.twtt_noise_scale = 1.0;  // the sounding's time is noisy: the water column follows it
  c.seed = 5;
  c.water_column.enabled = true;
  return c;
}

}  // namespace

TEST_CASE("Through the sonar, every beam's bottom sample is its sounding's two-way time",
          "[sim][water_column]") {
  const sim::DetectionMode mode =
      GENERATE(sim::DetectionMode::centre_ray, sim::DetectionMode::energy_weighted);
  const double depth_m = GENERATE(20.0, 52.0, 300.0);
  SonarScene scene(depth_m);
  const sim::SonarConfig cfg = sonar_config(mode, 9);
  sim::Sonar sonar(cfg, scene.tracer, scene.terrain, core::SvpLayers::constant(1500.0));
  model::Ping ping;
  model::WaterColumn wc;
  REQUIRE(sonar.ping(kT0 + model::kNsPerSecond, scene.nav, ping, &wc) == sim::PingStatus::ok);
  REQUIRE(wc.beams.size() == ping.soundings.size());
  CHECK(wc.ping_counter == ping.ping_counter);
  CHECK(wc.t_utc_ns == ping.t_utc_ns);
  const double fs = static_cast<double>(wc.sample_rate_hz);
  std::size_t checked = 0;
  for (std::size_t b = 0; b < ping.soundings.size(); ++b) {
    const model::Sounding& s = ping.soundings[b];
    INFO("beam " << b);
    CHECK(wc.beams[b].beam_angle_re_vertical_deg == s.beam_angle_re_vertical_deg);
    if (!s.valid()) {
      CHECK(wc.beams[b].detected_range_samples == 0);
      continue;
    }
    CHECK(std::fabs(static_cast<double>(wc.beams[b].detected_range_samples) -
                    static_cast<double>(s.twtt_s) * fs) <= 0.5);
    CHECK(wc.beams[b].num_samples > wc.beams[b].detected_range_samples);
    ++checked;
  }
  CHECK(checked == ping.soundings.size());
  // Without a request, no water column and the same bathymetry.
  sim::Sonar plain(cfg, scene.tracer, scene.terrain, core::SvpLayers::constant(1500.0));
  model::Ping ping0;
  REQUIRE(plain.ping(kT0 + model::kNsPerSecond, scene.nav, ping0) == sim::PingStatus::ok);
  for (std::size_t b = 0; b < ping.soundings.size(); ++b)
    CHECK(ping0.soundings[b].twtt_s == ping.soundings[b].twtt_s);
}

TEST_CASE("Through the sonar, a loud target above the seabed wins its beam's detection and shows in "
          "the water column", "[sim][water_column]") {
  SonarScene scene(60.0);
  sim::SonarConfig cfg = sonar_config(sim::DetectionMode::energy_weighted, 9);
  cfg.errors.twtt_noise_scale = 0.0;
  // 20 m below the transducer, under the vessel's position at the ping (the track starts at the
  // terrain origin and stands still): geo-referenced through the terrain.
  const Eigen::Vector2d geo = scene.terrain->to_geo(0.0, 0.0);
  cfg.water_column.points.push_back(sim::PointTarget{geo.x(), geo.y(), 20.0, 10.0});
  cfg.water_column.speckle = false;
  sim::Sonar sonar(cfg, scene.tracer, scene.terrain, core::SvpLayers::constant(1500.0));
  model::Ping ping;
  model::WaterColumn wc;
  REQUIRE(sonar.ping(kT0 + model::kNsPerSecond, scene.nav, ping, &wc) == sim::PingStatus::ok);
  const std::size_t nadir = 50;
  REQUIRE(ping.soundings[nadir].valid());
  CHECK(static_cast<double>(ping.soundings[nadir].twtt_s) == Approx(2.0 * 20.0 / 1500.0).margin(1e-6));
  CHECK(ping.soundings[nadir].z_m == Approx(20.0).margin(0.01));
  // A beam far from it keeps the seabed.
  CHECK(ping.soundings[5].z_m == Approx(60.0).margin(0.05));
  // In the water column: the target's sample, which is the beam's bottom detection.
  const auto s = samples_of(wc, nadir);
  const double fs = static_cast<double>(wc.sample_rate_hz);
  const auto target = static_cast<std::size_t>(std::lround(2.0 * 20.0 / 1500.0 * fs));
  CHECK(wc.beams[nadir].detected_range_samples == target);
  const std::size_t lp = loudest(s, 2, s.size());
  INFO("loudest " << lp << " = " << s[lp] << ", target sample " << s[target] << ", n " << s.size());
  CHECK(std::abs(static_cast<long>(lp) - static_cast<long>(target)) <= 1);
}

// ---------------------------------------------------------------- configuration

#include "src/model/config_error.hpp"
#include "src/sim/sim_config.hpp"

TEST_CASE("The water_column section is read with its targets and checked with file, line and key",
          "[sim][water_column]") {
  const std::string dir = sim::source_config_dir();
  const sim::SimulationConfig ok = sim::parse_simulation_config(
      "sonar: em2040\n"
      "water_column:\n"
      "  enabled: true\n"
      "  phase: 16bit\n"
      "  decimation: 8\n"
      "  points: [{lat_deg: 45.0, lon_deg: -60.0, depth_m: 20, ts_db: -5}]\n"
      "  schools: [{lat_deg: 45.0, lon_deg: -60.0, depth_m: 10, length_m: 8, width_m: 4, "
      "height_m: 2, density_per_m3: 2, ts_db: -40}]\n"
      "  plumes: [{lat_deg: 45.0, lon_deg: -60.0, source_depth_m: 40, top_depth_m: 2}]\n"
      "  sv_profile: [{depth_m: 0, sv_db: -90}, {depth_m: 100, sv_db: -70}]\n",
      "wc.yaml", dir);
  const sim::WaterColumnConfig& w = ok.sonar.water_column;
  CHECK(w.enabled);
  CHECK(w.phase == model::WaterColumnPhase::bits16);
  CHECK(sim::water_column_sample_rate_hz(ok.sonar.preset, w) == Approx(5'000.0));
  REQUIRE(w.points.size() == 1);
  CHECK(w.points[0].ts_db == -5.0);
  REQUIRE(w.schools.size() == 1);
  CHECK(w.schools[0].density_per_m3 == 2.0);
  REQUIRE(w.plumes.size() == 1);
  CHECK(w.plumes[0].rise_speed_m_s == 0.25);  // the default
  REQUIRE(w.sv_profile.size() == 2);
  // Off by default.
  CHECK_FALSE(sim::parse_simulation_config("sonar: em2040\n", "a.yaml", dir).sonar.water_column.enabled);

  const auto error_of = [&](const std::string& text) {
    try {
      (void)sim::parse_simulation_config(text, "bad.yaml", dir);
    } catch (const model::ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  CHECK(error_of("sonar: em2040\nwater_column:\n  decimation: 0\n") ==
        "bad.yaml:3: water_column.decimation: must be in 1 .. 64");
  CHECK(error_of("sonar: em2040\nwater_column:\n  enabled: true\n  colour: red\n") ==
        "bad.yaml:4: water_column.colour: unknown key");
  CHECK(error_of("sonar: em2040\nwater_column:\n  phase: 12bit\n") ==
        "bad.yaml:3: water_column.phase: expected off, 8bit or 16bit");
  CHECK(error_of("sonar: em2040\nwater_column:\n  max_range_m: 5000\n").find(
            "water_column.max_range_m: must be in 0 .. the preset's max_range_m") != std::string::npos);
  CHECK(error_of("sonar: em2040\nwater_column:\n  points: [{lat_deg: 1, depth: 3}]\n") ==
        "bad.yaml:3: water_column.points[0].depth: unknown key");
}
