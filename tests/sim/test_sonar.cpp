#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <numeric>
#include <vector>

#include "src/core/svp_layers.hpp"
#include "src/sim/frames.hpp"
#include "src/sim/sonar.hpp"
#include "protocols/swath_reference.hpp"
#include "tests/sim/sim_fixtures.hpp"

using namespace mbemu;
using sim::deg2rad;

namespace {

double dbl(float v) { return static_cast<double>(v); }

constexpr model::UtcNs kT0 = 1'700'000'000LL * model::kNsPerSecond;

struct Scene {
  double depth_m;
  std::shared_ptr<const core::HeightField> field;
  std::shared_ptr<const geo::Terrain> terrain;
  std::shared_ptr<const core::Tracer> tracer;
  explicit Scene(double d) : depth_m(d), field(test::flat_field(d)), terrain(test::place(field)),
                             tracer(std::make_shared<test::FlatTracer>(d, field)) {}
};

sim::SonarConfig config_of(const sim::SonarPreset& p, std::uint64_t seed = 7) {
  sim::SonarConfig c;
  c.preset = p;
  c.installation = test::plain_installation();
  c.seed = seed;
  return c;
}

// A linear SVP 1520 - 0.05 z down to 1000 m, then constant: rays bend (speed decreasing).
core::SvpLayers gradient_svp() {
  const std::vector<double> z{0.0, 1000.0};
  const std::vector<double> c{1520.0, 1470.0};
  return core::SvpLayers(z, c);
}


/// The energy centroid (slant range, m) of one beam's echo over a flat seabed depth_m below the
/// transducer, in straight rays (an upright sonar, no errors), by dense quadrature over the beam's
/// -3 dB cone; independent of the sonar's fan and stages. A direction at offsets (a, c) from the
/// beam axis (along: a = u_a half_along; across, widened by 1 / cos of the steering as the
/// sonar does: c = u_c half_across / cos beta, (u_a, u_c) over the unit disc) echoes with the
/// sonar equation: two-way pattern exp(-2 ln2 (u_a^2 + u_c^2)) x backscatter law x the seabed
/// area per solid angle r^2 / cos i x r^-4 x two-way absorption, times the solid angle per
/// offset element cos a cos c / n_z. Flat: the incidence is the direction's angle from the
/// vertical, r = depth / n_z.
double echo_centroid_range_m(const sim::SonarPreset& p, double beta_rad, double depth_m,
                             double absorption_db_per_km) {
  const double half_a = 0.5 * deg2rad(p.beam_width_along_deg);
  const double half_c = 0.5 * deg2rad(p.beam_width_across_deg) / std::max(std::cos(beta_rad), 0.1);
  const double w = deg2rad(p.specular_width_deg);
  const double bs_n = std::pow(10.0, 0.1 * p.bs_normal_db), bs_o = std::pow(10.0, 0.1 * p.bs_oblique_db);
  const double alpha_np_per_m = 2.0 * absorption_db_per_km * 1e-3 * std::log(10.0) / 10.0;
  constexpr int kRadial = 400, kAround = 720;  // midpoint rule in r and angle
  double sum_e = 0.0, sum_er = 0.0;
  for (int i = 0; i < kRadial; ++i) {
    const double rho = (i + 0.5) / kRadial;
    for (int k = 0; k < kAround; ++k) {
      const double phi = 2.0 * sim::kPi * (k + 0.5) / kAround;
      const double a = rho * std::cos(phi) * half_a;
      const double c = beta_rad + rho * std::sin(phi) * half_c;
      const double nz = std::sqrt(1.0 - std::sin(a) * std::sin(a) - std::sin(c) * std::sin(c));
      const double inc = std::acos(nz);
      const double r = depth_m / nz;
      const double bs = bs_n * std::exp(-inc * inc / (2.0 * w * w)) + bs_o * nz * nz;
      const double e = rho * std::exp(-2.0 * std::log(2.0) * rho * rho) * bs * (r * r / nz) /
                       std::pow(r, 4) * std::exp(-alpha_np_per_m * r) * std::cos(a) * std::cos(c) / nz;
      sum_e += e;
      sum_er += e * r;
    }
  }
  return sum_er / sum_e;
}

/// One ping of 31 energy-weighted 2 x 2 degree beams over +-60 degrees, `rays` a beam, straight
/// rays to a flat seabed 200 m down, no errors.
struct WideBeamPing {
  explicit WideBeamPing(int rays)
      : scene(200.0), preset(wide_preset(rays)),
        sonar(config_of(preset), scene.tracer, scene.terrain, core::SvpLayers::constant(1500.0)) {
    test::fill_track(nav, *scene.terrain, kT0, 10.0, 0.0, [](double) { return 0.0; });
    status = sonar.ping(kT0 + model::kNsPerSecond, nav, ping);
  }
  static sim::SonarPreset wide_preset(int rays) {
    auto p = test::test_preset(31, 60.0, rays, sim::DetectionMode::energy_weighted);
    p.beam_width_across_deg = 2.0;
    p.beam_width_along_deg = 2.0;
    return p;
  }
  Scene scene;
  sim::SonarPreset preset;
  sim::NavBuffer nav;
  sim::Sonar sonar;
  model::Ping ping;
  sim::PingStatus status = sim::PingStatus::nav_invalid;
};

}  // namespace

TEST_CASE("With no errors and the true SVP a centre ray measures a flat seabed to under 1 mm",
          "[sim]") {
  const Scene scene(200.0);
  const bool bent = GENERATE(false, true);
  const core::SvpLayers svp = bent ? gradient_svp() : core::SvpLayers::constant(1500.0);
  sim::NavBuffer nav;
  test::fill_track(nav, *scene.terrain, kT0, 10.0, 0.0, [](double) { return 0.0; });
  sim::Sonar sonar(config_of(test::test_preset(61, 65.0, 1)), scene.tracer, scene.terrain, svp);
  model::Ping ping;
  REQUIRE(sonar.ping(kT0 + model::kNsPerSecond, nav, ping) == sim::PingStatus::ok);
  REQUIRE(ping.soundings.size() == 61);
  REQUIRE(ping.valid_soundings() == 61);
  for (std::size_t b = 0; b < ping.soundings.size(); ++b) {
    const model::Sounding& s = ping.soundings[b];
    CHECK(std::fabs(dbl(s.z_m) - scene.depth_m) < 1e-3);
    const sim::BeamTruth& t = sonar.last_truth()[b];
    REQUIRE(t.valid);
    CHECK(std::fabs(dbl(s.y_m) - t.p_surface.y()) < 1e-3);
    CHECK(std::fabs(dbl(s.x_m) - t.p_surface.x()) < 1e-3);
    CHECK(t.p_surface.z() == Approx(scene.depth_m).margin(1e-6));
  }
  // Independent of core::Ray (which both the test tracer and the sonar use): with straight
  // rays the across distance is depth tan(beta) and the TWTT 2 depth / (c cos beta); in the
  // constant gradient c = c0 + g z (g = -0.05 /s) each ray is a circular arc: with
  // p = sin(beta) / c0 and sin(theta) = p c(depth), the across distance is
  // (cos beta - cos theta) / (p g) and the one-way time ln(tan(theta / 2) / tan(beta / 2)) / g
  // (at nadir ln(c(depth) / c0) / g).
  const double c0 = bent ? 1520.0 : 1500.0, g = bent ? -0.05 : 0.0;
  const double c_bottom = c0 + g * scene.depth_m;
  for (std::size_t b = 0; b < ping.soundings.size(); ++b) {
    const model::Sounding& s = ping.soundings[b];
    const double beta = sonar.beam_angles_rad()[b];
    double y_m = 0.0, t_s = 0.0;
    if (!bent) {
      y_m = scene.depth_m * std::tan(beta);
      t_s = scene.depth_m / (c0 * std::cos(beta));
    } else if (beta == 0.0) {
      t_s = std::log(c_bottom / c0) / g;
    } else {
      const double p = std::sin(std::fabs(beta)) / c0;
      const double theta = std::asin(p * c_bottom);
      y_m = std::copysign((std::cos(beta) - std::cos(theta)) / (p * g), beta);
      t_s = std::log(std::tan(0.5 * theta) / std::tan(0.5 * std::fabs(beta))) / g;
    }
    INFO("beam " << b << " at " << sim::rad2deg(beta) << " deg");
    CHECK(dbl(s.y_m) == Approx(y_m).margin(2e-3));
    CHECK(sonar.last_truth()[b].p_surface.y() == Approx(y_m).margin(1e-3));
    CHECK(dbl(s.twtt_s) == Approx(2.0 * t_s).margin(2e-7));
  }
}

TEST_CASE("On a flat seabed the amplitude detection's range is the centroid of the beam's echo",
          "[sim]") {
  // Straight rays to a flat seabed 200 m down; 2 x 2 degree beams out to 60 degrees. The
  // detected range (half the noise-free TWTT at 1500 m/s) is the energy-weighted mean of the
  // rays; the reference integrates the same sonar equation over the cone densely
  // (echo_centroid_range_m). Tolerance 1 cm: the 400-ray fan's sampling error (3 mm at 60
  // degrees), against a centroid 4.07 m short of the axis' range at 60 degrees.
  const WideBeamPing run(400);
  const sim::SonarPreset& preset = run.preset;
  const sim::Sonar& sonar = run.sonar;
  const model::Ping& ping = run.ping;
  REQUIRE(run.status == sim::PingStatus::ok);
  double worst_m = 0.0;
  for (std::size_t b = 0; b < ping.soundings.size(); ++b) {
    const sim::BeamTruth& t = sonar.last_truth()[b];
    REQUIRE(t.valid);
    const double beta = sonar.beam_angles_rad()[b];
    const double centroid_m = echo_centroid_range_m(preset, beta, 200.0, sonar.absorption_db_per_km());
    const double detected_m = 0.5 * t.twtt_s * 1500.0;
    INFO("beam " << b << " at " << sim::rad2deg(beta) << " deg: detected " << detected_m
                 << " m, centroid " << centroid_m << " m, axis " << 200.0 / std::cos(beta) << " m");
    CHECK(std::fabs(detected_m - centroid_m) < 0.01);
    worst_m = std::max(worst_m, std::fabs(detected_m - centroid_m));
  }
  CHECK(worst_m < 0.01);
}

TEST_CASE("Footprint errors of a wide beam grow away from nadir as the echo's centroid says",
          "[sim]") {
  const WideBeamPing run(25);
  REQUIRE(run.status == sim::PingStatus::ok);
  const model::Sounding& nadir = run.ping.soundings[15];
  const model::Sounding& outer = run.ping.soundings[30];
  const double err_nadir = dbl(nadir.z_m) - 200.0;
  const double err_outer = dbl(outer.z_m) - 200.0;
  // The energy-weighted travel time is the echo's centroid while the sonar converts it along
  // its nominal angle: the depth error is (centroid - axis range) cos(beta). The echo's centroid
  // lies short of the axis' range (the near side of the footprint echoes more), so the outer
  // soundings read shallow: at 60 degrees -2.04 m, at nadir 5 mm deep. Margin 8 cm: the 25-ray
  // fan's sampling error (its centroid and the dense integral's differ by 0.11 m of range at 60
  // degrees, 0.055 m of depth), with half as much again for other beam geometries; the float
  // sounding adds 0.03 mm.
  const double beta = run.sonar.beam_angles_rad()[30];
  const double expected_m =
      (echo_centroid_range_m(run.preset, beta, 200.0, run.sonar.absorption_db_per_km()) - 200.0 / std::cos(beta)) *
      std::cos(beta);
  CHECK(expected_m < -2.0);
  CHECK(std::fabs(err_outer) > 10.0 * std::fabs(err_nadir));
  CHECK(err_outer == Approx(expected_m).margin(0.08));
}

TEST_CASE("An amplitude beam whose echoes all underflow is rejected for its SNR, not lost in NaN",
          "[sim]") {
  const Scene scene(200.0);
  sim::NavBuffer nav;
  test::fill_track(nav, *scene.terrain, kT0, 10.0, 0.0, [](double) { return 0.0; });
  auto preset = test::test_preset(11, 60.0, 9, sim::DetectionMode::energy_weighted);
  preset.bs_normal_db = -4000.0;  // 10^-400: every ray's echo energy is 0 in double precision
  preset.bs_oblique_db = -4000.0;
  sim::Sonar sonar(config_of(preset), scene.tracer, scene.terrain, core::SvpLayers::constant(1500.0));
  model::Ping ping;
  REQUIRE(sonar.ping(kT0 + model::kNsPerSecond, nav, ping) == sim::PingStatus::ok);
  REQUIRE(ping.soundings.size() == 11);
  for (const model::Sounding& snd : ping.soundings)
    CHECK(snd.invalid_reason == model::InvalidReason::low_snr);
}

TEST_CASE("A roll bias gives the analytic across-track depth error y tan(delta)", "[sim]") {
  const Scene scene(100.0);
  const double delta_deg = GENERATE(0.1, -0.2);
  sim::NavBuffer nav;
  test::fill_track(nav, *scene.terrain, kT0, 10.0, 0.0, [](double) { return 0.0; });
  auto cfg = config_of(test::test_preset(41, 60.0, 1));
  cfg.errors.roll_deg.bias = delta_deg;  // the sensor reads roll delta too starboard-down
  sim::Sonar sonar(cfg, scene.tracer, scene.terrain, core::SvpLayers::constant(1500.0));
  model::Ping ping;
  REQUIRE(sonar.ping(kT0 + model::kNsPerSecond, nav, ping) == sim::PingStatus::ok);
  const double d = deg2rad(delta_deg);
  for (const model::Sounding& s : ping.soundings) {
    REQUIRE(s.valid());
    const double beta = deg2rad(static_cast<double>(s.beam_angle_re_vertical_deg));
    // Exact for straight rays: the beam truly points at beta + delta; the sonar converts the
    // range D / cos(beta + delta) along beta.
    const double z_exact = 100.0 * std::cos(beta) / std::cos(beta + d);
    CHECK(dbl(s.z_m) == Approx(z_exact).margin(1e-4));
  }
  // Small-angle form: the swath tilts; its antisymmetric part (which cancels the symmetric
  // second-order term D delta^2 / 2) is y tan(delta). Sign: an over-read roll (delta > 0)
  // deepens the starboard side.
  const std::size_t n = ping.soundings.size();
  for (std::size_t i = 0; i < n / 2; ++i) {
    const model::Sounding& port = ping.soundings[i];
    const model::Sounding& stbd = ping.soundings[n - 1 - i];
    const double tilt_err = 0.5 * (dbl(stbd.z_m) - dbl(port.z_m));
    const double half_width = 0.5 * (dbl(stbd.y_m) - dbl(port.y_m));
    INFO("beam angle " << stbd.beam_angle_re_vertical_deg);
    CHECK(tilt_err == Approx(half_width * std::tan(d)).epsilon(0.01));
    if (delta_deg > 0) CHECK(stbd.z_m > port.z_m);
  }
}

TEST_CASE("A latency gives the error the vessel's motion predicts", "[sim]") {
  const Scene scene(100.0);
  const double roll_rate_deg_s = 2.0;  // the vessel rolls steadily to starboard
  const double speed_m_s = 5.0;        // heading north
  const double latency_s = 0.05;
  sim::NavBuffer nav;
  test::fill_track(nav, *scene.terrain, kT0, 20.0, speed_m_s,
                   [&](double t_s) { return -10.0 + roll_rate_deg_s * t_s; });
  auto cfg = config_of(test::test_preset(41, 60.0, 1));
  cfg.errors.latency_s = latency_s;
  sim::Sonar sonar(cfg, scene.tracer, scene.terrain, core::SvpLayers::constant(1500.0));
  sim::Sonar exact(config_of(test::test_preset(41, 60.0, 1)), scene.tracer, scene.terrain,
                   core::SvpLayers::constant(1500.0));
  model::Ping ping, ref;
  const model::UtcNs t = kT0 + 5 * model::kNsPerSecond;
  REQUIRE(sonar.ping(t, nav, ping) == sim::PingStatus::ok);
  REQUIRE(exact.ping(t, nav, ref) == sim::PingStatus::ok);
  // The sonar's roll lags by rate * latency: the beams truly point delta = -rate * latency
  // re their nominal angles (to port), so the starboard side reads shallower.
  const double d = -deg2rad(roll_rate_deg_s * latency_s);
  for (const model::Sounding& s : ping.soundings) {
    REQUIRE(s.valid());
    const double beta = deg2rad(static_cast<double>(s.beam_angle_re_vertical_deg));
    CHECK(dbl(s.z_m) == Approx(100.0 * std::cos(beta) / std::cos(beta + d)).margin(1e-4));
  }
  // The position lags too: the ping is placed speed * latency behind (south of) the truth.
  const double m_per_deg_lat = 111'132.954 - 559.822 * std::cos(2.0 * deg2rad(test::kLat0Deg));
  const double behind_m = (ref.lat_deg - ping.lat_deg) * m_per_deg_lat;
  CHECK(behind_m == Approx(speed_m_s * latency_s).epsilon(0.01));
}

TEST_CASE("A wrong SVP bends the swath up or down as the paper's Figure 10 shows", "[sim]") {
  const Scene scene(500.0);
  sim::NavBuffer nav;
  test::fill_track(nav, *scene.terrain, kT0, 10.0, 0.0, [](double) { return 0.0; });
  const core::SvpLayers true_svp = gradient_svp();
  const auto run = [&](double offset_m_s, double gradient_per_s) {
    auto cfg = config_of(test::test_preset(41, 60.0, 1));
    cfg.errors.svp_offset_m_s = offset_m_s;
    cfg.errors.svp_gradient_per_s = gradient_per_s;
    sim::Sonar sonar(cfg, scene.tracer, scene.terrain, true_svp);
    model::Ping ping;
    REQUIRE(sonar.ping(kT0 + model::kNsPerSecond, nav, ping) == sim::PingStatus::ok);
    std::vector<double> err;
    for (const model::Sounding& s : ping.soundings) err.push_back(dbl(s.z_m) - 500.0);
    return err;
  };
  const std::vector<double> exact = run(0.0, 0.0);
  const std::vector<double> greater = run(5.0, 0.01);  // faster and steeper than the truth
  const std::vector<double> smaller = run(-5.0, -0.01);
  // Sign (Figure 10b/c, depth positive down): with the greater SVP every computed depth
  // exceeds the true one, most at nadir, and the swath's edges curve up (their error shrinks
  // with the beam angle as the stronger bending of the sonar's rays shortens their depth); with
  // the smaller SVP every depth is too shallow and the edges curve down.
  const std::size_t nadir = 20;
  CHECK(std::fabs(exact[nadir]) < 1e-3);
  for (std::size_t i = 0; i < greater.size(); ++i) {
    CHECK(greater[i] > 0.0);
    CHECK(smaller[i] < 0.0);
  }
  for (std::size_t i = nadir; i + 1 < greater.size(); ++i) {
    CHECK(greater[i + 1] < greater[i]);
    CHECK(smaller[i + 1] > smaller[i]);
    CHECK(greater[40 - i - 1] < greater[40 - i]);
    CHECK(smaller[40 - i - 1] > smaller[40 - i]);
  }
  // At nadir the ray is straight in both: the depth error is the ratio of the mean speeds over
  // the water column, offset 5 m/s plus gradient 0.01/s over half the depth.
  CHECK(greater[nadir] == Approx(500.0 * (5.0 + 0.01 * 250.0) / (1520.0 - 0.05 * 250.0)).epsilon(0.01));
}

TEST_CASE("A constant SVP offset scales every sounding by the speed ratio", "[sim]") {
  const Scene scene(300.0);
  sim::NavBuffer nav;
  test::fill_track(nav, *scene.terrain, kT0, 10.0, 0.0, [](double) { return 0.0; });
  auto cfg = config_of(test::test_preset(21, 60.0, 1));
  cfg.errors.svp_offset_m_s = 15.0;
  sim::Sonar sonar(cfg, scene.tracer, scene.terrain, core::SvpLayers::constant(1500.0));
  model::Ping ping;
  REQUIRE(sonar.ping(kT0 + model::kNsPerSecond, nav, ping) == sim::PingStatus::ok);
  // Straight rays in both profiles: range scales by 1515 / 1500 along the right angle.
  for (const model::Sounding& s : ping.soundings) {
    const double beta = deg2rad(static_cast<double>(s.beam_angle_re_vertical_deg));
    CHECK(dbl(s.z_m) == Approx(300.0 * 1515.0 / 1500.0).margin(2e-3));
    CHECK(dbl(s.y_m) == Approx(300.0 * 1515.0 / 1500.0 * std::tan(beta)).margin(2e-3));
  }
}

TEST_CASE("The same seed gives the same ping bit for bit and other seeds independent noise",
          "[sim]") {
  const Scene scene(100.0);
  sim::NavBuffer nav;
  test::fill_track(nav, *scene.terrain, kT0, 30.0, 3.0,
                   [](double t_s) { return 3.0 * std::sin(t_s); });
  auto make = [&](std::uint64_t seed) {
    auto cfg = config_of(test::test_preset(101, 65.0, 9, sim::DetectionMode::automatic), seed);
    cfg.errors.roll_deg.white_sigma = 0.02;
    cfg.errors.heave_m.gauss_markov_sigma = 0.05;
    cfg.errors.twtt_noise_scale = 1.0;
    cfg.errors.speckle = true;
    return std::make_unique<sim::Sonar>(cfg, scene.tracer, scene.terrain,
                                        core::SvpLayers::constant(1500.0));
  };
  auto a = make(11), b = make(11), c = make(12);
  // Independence of the travel-time noise alone (the attitude errors are common to a ping).
  auto make_twtt_only = [&](std::uint64_t seed) {
    auto preset = test::test_preset(101, 65.0, 9, sim::DetectionMode::automatic);
    preset.noise_level_db = 60.0;  // low SNR: a travel-time sigma far above float resolution
    auto cfg = config_of(preset, seed);
    cfg.errors.twtt_noise_scale = 1.0;
    return std::make_unique<sim::Sonar>(cfg, scene.tracer, scene.terrain,
                                        core::SvpLayers::constant(1500.0));
  };
  auto na = make_twtt_only(11), nc = make_twtt_only(12);
  model::Ping pna, pnc;
  auto ref_preset = test::test_preset(101, 65.0, 9, sim::DetectionMode::automatic);
  ref_preset.noise_level_db = 60.0;
  auto ref = std::make_unique<sim::Sonar>(config_of(ref_preset), scene.tracer, scene.terrain,
                                          core::SvpLayers::constant(1500.0));
  model::Ping pa, pb, pc, pr;
  std::vector<double> noise_a, noise_c;
  for (int k = 0; k < 20; ++k) {
    const model::UtcNs t = kT0 + model::kNsPerSecond + k * 200'000'000LL;
    a->ping(t, nav, pa);
    b->ping(t, nav, pb);
    c->ping(t, nav, pc);
    ref->ping(t, nav, pr);
    na->ping(t, nav, pna);
    nc->ping(t, nav, pnc);
    REQUIRE(pa.soundings.size() == pb.soundings.size());
    CHECK(std::memcmp(pa.soundings.data(), pb.soundings.data(),
                      pa.soundings.size() * sizeof(model::Sounding)) == 0);
    CHECK(pa.si_samples_cdb == pb.si_samples_cdb);
    CHECK(pa.roll_deg == pb.roll_deg);
    CHECK(pa.roll_deg != pc.roll_deg);
    for (std::size_t i = 0; i < pa.soundings.size(); ++i) {
      // Standardised by the beam's stated travel-time sigma (from its vertical uncertainty).
      const model::Sounding& s = pr.soundings[i];
      const double beta = deg2rad(dbl(s.beam_angle_re_vertical_deg));
      const double sigma_t = 2.0 * dbl(s.uncertainty_vertical_m) / (1500.0 * std::cos(beta));
      noise_a.push_back((dbl(pna.soundings[i].twtt_s) - dbl(s.twtt_s)) / sigma_t);
      noise_c.push_back((dbl(pnc.soundings[i].twtt_s) - dbl(s.twtt_s)) / sigma_t);
    }
  }
  // Travel-time noise of seeds 11 and 12 against the noise-free sonar: present, uncorrelated.
  const auto mean = [](const std::vector<double>& v) {
    return std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
  };
  const double ma = mean(noise_a), mc = mean(noise_c);
  double sab = 0, saa = 0, scc = 0;
  for (std::size_t i = 0; i < noise_a.size(); ++i) {
    sab += (noise_a[i] - ma) * (noise_c[i] - mc);
    saa += (noise_a[i] - ma) * (noise_a[i] - ma);
    scc += (noise_c[i] - mc) * (noise_c[i] - mc);
  }
  // The noise has the standard deviation the sonar reports (unit variance once standardised).
  CHECK(std::sqrt(saa / static_cast<double>(noise_a.size())) == Approx(1.0).epsilon(0.1));
  CHECK(std::sqrt(scc / static_cast<double>(noise_c.size())) == Approx(1.0).epsilon(0.1));
  const double r = sab / std::sqrt(saa * scc);
  // 2020 samples: the standard error of r is about 0.022; this bound is ~4.5 sigma.
  CHECK(std::fabs(r) < 0.1);
}

TEST_CASE("Beams without a seabed are invalid with their reason, never fake depths", "[sim]") {
  SECTION("a hole in the terrain") {
    const auto n = std::size_t{401};
    std::vector<float> d(n * n, 100.0F);
    // No data east of y = 50 m.
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t j = 0; j < n; ++j)
        if (-2000.0 + 10.0 * static_cast<double>(j) > 50.0) d[i * n + j] = std::nanf("");
    auto field = std::make_shared<core::HeightField>(n, n, -2000.0, -2000.0, 10.0, d);
    auto terrain = test::place(field);
    auto tracer = std::make_shared<test::FlatTracer>(100.0, field);
    sim::NavBuffer nav;
    test::fill_track(nav, *terrain, kT0, 10.0, 0.0, [](double) { return 0.0; });
    sim::Sonar sonar(config_of(test::test_preset(21, 60.0, 1)), tracer, terrain,
                     core::SvpLayers::constant(1500.0));
    model::Ping ping;
    sonar.ping(kT0 + model::kNsPerSecond, nav, ping);
    CHECK(ping.soundings.front().valid());
    CHECK(ping.soundings.back().invalid_reason == model::InvalidReason::hole);
    CHECK(ping.soundings.back().z_m == 0.0F);
    CHECK_FALSE(sonar.last_truth().back().valid);
  }
  SECTION("rays turning in a strong gradient") {
    const Scene scene(1500.0);
    // Speed increasing fast with depth: the outer rays turn above 1500 m.
    const std::vector<double> z{0.0, 1000.0};
    const std::vector<double> c{1480.0, 1580.0};
    sim::NavBuffer nav;
    test::fill_track(nav, *scene.terrain, kT0, 10.0, 0.0, [](double) { return 0.0; });
    sim::Sonar sonar(config_of(test::test_preset(21, 75.0, 1)), scene.tracer, scene.terrain,
                     core::SvpLayers(z, c));
    model::Ping ping;
    sonar.ping(kT0 + model::kNsPerSecond, nav, ping);
    CHECK(ping.soundings[10].valid());
    CHECK(ping.soundings.back().invalid_reason == model::InvalidReason::refracted);
  }
  SECTION("beyond the range gate") {
    const Scene scene(100.0);
    auto preset = test::test_preset(21, 70.0, 1);
    preset.max_range_m = 200.0;  // 100 / cos(70) = 292 m at the edge
    sim::NavBuffer nav;
    test::fill_track(nav, *scene.terrain, kT0, 10.0, 0.0, [](double) { return 0.0; });
    sim::Sonar sonar(config_of(preset), scene.tracer, scene.terrain, core::SvpLayers::constant(1500.0));
    model::Ping ping;
    sonar.ping(kT0 + model::kNsPerSecond, nav, ping);
    CHECK(ping.soundings[10].valid());
    CHECK(ping.soundings.back().invalid_reason == model::InvalidReason::out_of_range);
  }
  SECTION("no navigation") {
    const Scene scene(100.0);
    sim::NavBuffer nav;
    sim::Sonar sonar(config_of(test::test_preset(21, 60.0, 1)), scene.tracer, scene.terrain,
                     core::SvpLayers::constant(1500.0));
    model::Ping ping;
    CHECK(sonar.ping(kT0, nav, ping) == sim::PingStatus::nav_invalid);
    REQUIRE(ping.soundings.size() == 21);
    CHECK(ping.valid_soundings() == 0);
    CHECK(ping.soundings[0].invalid_reason == model::InvalidReason::nav_invalid);
  }
}

TEST_CASE("The ping interval follows the longest beam's travel time", "[sim]") {
  const Scene scene(300.0);
  sim::NavBuffer nav;
  test::fill_track(nav, *scene.terrain, kT0, 10.0, 0.0, [](double) { return 0.0; });
  auto preset = test::test_preset(21, 60.0, 1);
  preset.ping_overhead_s = 0.01;
  preset.max_ping_rate_hz = 50.0;
  sim::Sonar sonar(config_of(preset), scene.tracer, scene.terrain, core::SvpLayers::constant(1500.0));
  model::Ping ping;
  sonar.ping(kT0 + model::kNsPerSecond, nav, ping);
  // Outer beam at 60 degrees: 2 * 300 / cos(60) / 1500 = 0.8 s.
  CHECK(sonar.next_ping_interval_s() == Approx(0.8 + 0.01).margin(1e-4));
  // Shallow water: capped by the maximum ping rate.
  const Scene shallow(2.0);
  sim::Sonar fast(config_of(preset), shallow.tracer, shallow.terrain, core::SvpLayers::constant(1500.0));
  fast.ping(kT0 + model::kNsPerSecond, nav, ping);
  CHECK(fast.next_ping_interval_s() == Approx(1.0 / 50.0));
}

TEST_CASE("Backscatter follows the Lambert-type angular response", "[sim]") {
  const Scene scene(100.0);
  sim::NavBuffer nav;
  test::fill_track(nav, *scene.terrain, kT0, 10.0, 0.0, [](double) { return 0.0; });
  auto preset = test::test_preset(21, 60.0, 1);
  sim::Sonar sonar(config_of(preset), scene.tracer, scene.terrain, core::SvpLayers::constant(1500.0));
  model::Ping ping;
  sonar.ping(kT0 + model::kNsPerSecond, nav, ping);
  // Flat seabed, straight rays: incidence equals the beam angle. Far from the specular lobe
  // the level is bs_oblique + 10 log10(cos^2).
  const model::Sounding& s = ping.soundings.back();
  CHECK(static_cast<double>(s.incidence_angle_deg) == Approx(60.0).margin(1e-3));
  CHECK(static_cast<double>(s.reflectivity_db) ==
        Approx(preset.bs_oblique_db + 20.0 * std::log10(0.5)).margin(0.01));
  // Near nadir the specular lobe dominates.
  CHECK(ping.soundings[10].reflectivity_db > s.reflectivity_db + 10.0F);
  // Seabed-image slices lie inside the sample array.
  for (const model::Sounding& x : ping.soundings) {
    CHECK(x.si_num_samples >= 1);
    CHECK(x.si_first_sample + x.si_num_samples <= ping.si_samples_cdb.size());
  }
}

TEST_CASE("A mounting roll error mis-points the beams the opposite way of a roll bias", "[sim]") {
  const Scene scene(100.0);
  sim::NavBuffer nav;
  test::fill_track(nav, *scene.terrain, kT0, 10.0, 0.0, [](double) { return 0.0; });
  auto cfg = config_of(test::test_preset(21, 60.0, 1));
  const double delta_deg = 0.3;
  cfg.errors.mount_roll_deg.bias = delta_deg;  // the array is truly rolled delta more than assumed
  sim::Sonar sonar(cfg, scene.tracer, scene.terrain, core::SvpLayers::constant(1500.0));
  model::Ping ping;
  REQUIRE(sonar.ping(kT0 + model::kNsPerSecond, nav, ping) == sim::PingStatus::ok);
  const double d = deg2rad(delta_deg);
  for (const model::Sounding& s : ping.soundings) {
    const double beta = deg2rad(dbl(s.beam_angle_re_vertical_deg));
    // The commanded cone angle is met by the truly rolled array at beta - delta.
    CHECK(dbl(s.z_m) == Approx(100.0 * std::cos(beta) / std::cos(beta - d)).margin(1e-4));
  }
}

TEST_CASE("A surface sound speed error mis-steers the beams by Snell's ratio", "[sim]") {
  const Scene scene(100.0);
  sim::NavBuffer nav;
  test::fill_track(nav, *scene.terrain, kT0, 10.0, 0.0, [](double) { return 0.0; });
  auto cfg = config_of(test::test_preset(21, 60.0, 1));
  cfg.errors.surface_sound_speed_m_s.bias = 10.0;  // the probe reads 1510 in 1500 m/s water
  sim::Sonar sonar(cfg, scene.tracer, scene.terrain, core::SvpLayers::constant(1500.0));
  model::Ping ping;
  REQUIRE(sonar.ping(kT0 + model::kNsPerSecond, nav, ping) == sim::PingStatus::ok);
  CHECK(ping.sound_speed_at_tx_m_s == Approx(1510.0));
  for (const model::Sounding& s : ping.soundings) {
    const double beta = deg2rad(dbl(s.beam_angle_re_vertical_deg));
    // Phase steering computed for 1510 m/s gives sin(true) = sin(beta) * 1500 / 1510.
    const double truly = std::asin(std::sin(beta) * 1500.0 / 1510.0);
    CHECK(dbl(s.z_m) == Approx(100.0 * std::cos(beta) / std::cos(truly)).margin(1e-4));
  }
}

TEST_CASE("A GNSS position error moves the soundings' positions, not their geometry", "[sim]") {
  const Scene scene(100.0);
  sim::NavBuffer nav;
  test::fill_track(nav, *scene.terrain, kT0, 10.0, 0.0, [](double) { return 0.0; });
  auto cfg = config_of(test::test_preset(21, 60.0, 1));
  cfg.errors.north_m.bias = 3.0;
  sim::Sonar sonar(cfg, scene.tracer, scene.terrain, core::SvpLayers::constant(1500.0));
  sim::Sonar exact(config_of(test::test_preset(21, 60.0, 1)), scene.tracer, scene.terrain,
                   core::SvpLayers::constant(1500.0));
  model::Ping ping, ref;
  sonar.ping(kT0 + model::kNsPerSecond, nav, ping);
  exact.ping(kT0 + model::kNsPerSecond, nav, ref);
  const double m_per_deg_lat = 111'132.954 - 559.822 * std::cos(2.0 * deg2rad(test::kLat0Deg));
  CHECK((ping.lat_deg - ref.lat_deg) * m_per_deg_lat == Approx(3.0).epsilon(0.01));
  for (std::size_t i = 0; i < ping.soundings.size(); ++i) {
    CHECK(ping.soundings[i].z_m == ref.soundings[i].z_m);
    CHECK(ping.soundings[i].y_m == ref.soundings[i].y_m);
  }
}

TEST_CASE("Antenna positions are reduced to the reference point with the rotated lever arm",
          "[sim]") {
  const Scene scene(100.0);
  const double roll_deg = 10.0;
  // The antenna 2 m to starboard and 5 m above the reference point; rolled starboard down by
  // 10 deg it sits 2 cos 10 + 5 sin 10 m east of the reference point (heading north).
  const double east_m = 2.0 * std::cos(deg2rad(roll_deg)) + 5.0 * std::sin(deg2rad(roll_deg));
  sim::NavBuffer at_ref, at_antenna;
  test::fill_track(at_ref, *scene.terrain, kT0, 10.0, 0.0, [&](double) { return roll_deg; });
  for (int k = 0; k <= 200; ++k) {
    const model::UtcNs t = kT0 + k * 50'000'000LL;
    const Eigen::Vector2d ll = scene.terrain->to_geo(0.0, east_m);
    model::PositionSample p;
    p.t_utc_ns = t;
    p.lat_deg = ll.x();
    p.lon_deg = ll.y();
    at_antenna.push(p);
    model::AttitudeSample a;
    a.t_utc_ns = t;
    a.roll_deg = roll_deg;
    at_antenna.push(a);
  }
  auto cfg = config_of(test::test_preset(21, 60.0, 1));
  cfg.installation.position_antenna.y_m = 2.0;
  cfg.installation.position_antenna.z_m = -5.0;
  sim::Sonar plain(cfg, scene.tracer, scene.terrain, core::SvpLayers::constant(1500.0));
  cfg.positions_at_antenna = true;
  sim::Sonar reduced(cfg, scene.tracer, scene.terrain, core::SvpLayers::constant(1500.0));
  model::Ping a, b;
  plain.ping(kT0 + model::kNsPerSecond, at_ref, a);
  reduced.ping(kT0 + model::kNsPerSecond, at_antenna, b);
  CHECK(b.lat_deg == Approx(a.lat_deg).margin(1e-9));
  CHECK(b.lon_deg == Approx(a.lon_deg).margin(1e-9));
  for (std::size_t i = 0; i < a.soundings.size(); ++i)
    CHECK(b.soundings[i].z_m == Approx(a.soundings[i].z_m).margin(1e-4));
}

TEST_CASE("A rolled, pitched, turned vessel with lever arms still measures the seabed exactly",
          "[sim]") {
  const Scene scene(100.0);
  sim::NavBuffer nav;
  // Roll 5 deg, pitch 3 deg, heading 30 deg, constant: the sonar's stabilisation must undo them.
  for (int k = 0; k <= 200; ++k) {
    const model::UtcNs t = kT0 + k * 50'000'000LL;
    const Eigen::Vector2d ll = scene.terrain->to_geo(0.0, 0.0);
    model::PositionSample p;
    p.t_utc_ns = t;
    p.lat_deg = ll.x();
    p.lon_deg = ll.y();
    nav.push(p);
    model::AttitudeSample a;
    a.t_utc_ns = t;
    a.roll_deg = 5.0;
    a.pitch_deg = 3.0;
    a.heading_deg = 30.0 + scene.terrain->convergence_deg(0.0, 0.0);
    nav.push(a);
  }
  auto cfg = config_of(test::test_preset(31, 60.0, 1));
  cfg.installation.rx = {2.0, -0.5, 3.0, 0.0, 0.0, 0.0, 0.0};  // 2 m forward, 0.5 m port, 3 m down
  cfg.installation.tx = cfg.installation.rx;
  sim::Sonar sonar(cfg, scene.tracer, scene.terrain, core::SvpLayers::constant(1500.0));
  model::Ping ping;
  REQUIRE(sonar.ping(kT0 + model::kNsPerSecond, nav, ping) == sim::PingStatus::ok);
  // Where the rotated lever arm puts the transducer, in the surface frame.
  const Eigen::Vector3d lever_n = sim::body_to_ned(deg2rad(5.0), deg2rad(3.0), 0.0) *
                                  Eigen::Vector3d(2.0, -0.5, 3.0);
  const double depth_below_tx = 100.0 - lever_n.z();
  for (const model::Sounding& s : ping.soundings) {
    REQUIRE(s.valid());
    const double beta = deg2rad(dbl(s.beam_angle_re_vertical_deg));
    CHECK(dbl(s.z_m) == Approx(100.0).margin(1e-4));
    CHECK(dbl(s.x_m) == Approx(lever_n.x()).margin(1e-4));
    CHECK(dbl(s.y_m) == Approx(lever_n.y() + depth_below_tx * std::tan(beta)).margin(1e-4));
  }

  SECTION("a roll scale error acts as a roll bias of scale times roll") {
    auto c2 = cfg;
    c2.errors.roll_scale_factor = 0.01;  // reads 5.05 deg
    sim::Sonar scaled(c2, scene.tracer, scene.terrain, core::SvpLayers::constant(1500.0));
    model::Ping p2;
    REQUIRE(scaled.ping(kT0 + model::kNsPerSecond, nav, p2) == sim::PingStatus::ok);
    auto c3 = cfg;
    c3.errors.roll_deg.bias = 0.05;
    sim::Sonar biased(c3, scene.tracer, scene.terrain, core::SvpLayers::constant(1500.0));
    model::Ping p3;
    REQUIRE(biased.ping(kT0 + model::kNsPerSecond, nav, p3) == sim::PingStatus::ok);
    for (std::size_t i = 0; i < p2.soundings.size(); ++i) {
      CHECK(p2.soundings[i].z_m == Approx(p3.soundings[i].z_m).margin(1e-4));
      // ... and is an error (y tan 0.05 deg exceeds 1 mm beyond 1.2 m across).
      if (std::fabs(dbl(ping.soundings[i].y_m)) > 30.0)
        CHECK(p2.soundings[i].z_m != Approx(ping.soundings[i].z_m).margin(1e-3));
    }
  }
}

TEST_CASE("A dual-swath ping is two receive fans under one ping counter", "[sim]") {
  const Scene scene(50.0);
  sim::NavBuffer nav;
  test::fill_track(nav, *scene.terrain, kT0, 10.0, 0.0, [](double) { return 0.0; });
  sim::Sonar sonar(config_of(test::test_preset(21, 60.0, 1)), scene.tracer, scene.terrain,
                   core::SvpLayers::constant(1500.0));
  auto preset = test::test_preset(21, 60.0, 1);
  preset.swaths_per_ping = 2;
  sim::Sonar dual(config_of(preset), scene.tracer, scene.terrain, core::SvpLayers::constant(1500.0));
  model::Ping a, b, c;
  const model::UtcNs t = kT0 + model::kNsPerSecond;
  dual.ping(t, nav, a);
  dual.ping(t + 50'000'000, nav, b);
  dual.ping(t + 100'000'000, nav, c);
  CHECK(a.ping_counter == 1);  // counters start at 1 (see Sonar::ping_counter_)
  CHECK(a.ping_counter == b.ping_counter);
  CHECK(c.ping_counter == a.ping_counter + 1);
  CHECK(a.rx_fans_per_ping == 2);
  CHECK(b.rx_fans_per_ping == 2);
  CHECK(a.rx_fan_index == 0);
  CHECK(b.rx_fan_index == 1);
  CHECK(c.rx_fan_index == 0);
  CHECK(b.swath_along_position == 1);
  sonar.ping(t, nav, a);
  CHECK(a.rx_fans_per_ping == 1);
  CHECK(a.rx_fan_index == 0);
}

TEST_CASE("A ping a few ms past the newest sample is valid; one past stale_after_s is flagged",
          "[sim]") {
  const Scene scene(50.0);
  sim::NavBuffer nav(4096, 0.5);  // prediction horizon 0.5 s, extrapolation to 1 s
  test::fill_track(nav, *scene.terrain, kT0, 1.0, 2.0, [](double) { return 0.0; });
  sim::Sonar sonar(config_of(test::test_preset(21, 60.0, 1)), scene.tracer, scene.terrain,
                   core::SvpLayers::constant(1500.0));
  const model::UtcNs newest = nav.position_newest_utc_ns();
  model::Ping ping;
  sonar.ping(newest + 4'000'000, nav, ping);  // 4 ms of prediction
  CHECK(ping.position_status == 0);
  CHECK(ping.attitude_status == 0);
  CHECK(ping.valid_soundings() == ping.soundings.size());
  sonar.ping(newest + 800'000'000, nav, ping);  // 0.8 s: beyond the horizon, still extrapolable
  CHECK(ping.position_status == 1);
  CHECK(ping.attitude_status == 1);
  CHECK(ping.valid_soundings() == ping.soundings.size());
}

TEST_CASE("The second swath of a ping predicted past the newest sample is re-referred to the first",
          "[sim]") {
  const Scene scene(50.0);
  sim::NavBuffer nav(4096, 0.5);
  test::fill_track(nav, *scene.terrain, kT0, 1.0, 2.0, [](double) { return 0.0; });
  auto preset = test::test_preset(21, 60.0, 1);
  preset.swaths_per_ping = 2;
  sim::Sonar dual(config_of(preset), scene.tracer, scene.terrain, core::SvpLayers::constant(1500.0));
  const model::UtcNs newest = nav.position_newest_utc_ns();
  model::Ping first, second;
  dual.ping(newest + 3'000'000, nav, first);    // live: a few ms past the newest sample
  dual.ping(newest + 53'000'000, nav, second);  // the second swath 50 ms later
  REQUIRE(second.rx_fan_index == 1);
  REQUIRE(second.ping_counter == first.ping_counter);
  protocols::SwathReferencer referencer;
  (void)referencer.refer(first);
  const model::Ping& referred = referencer.refer(second);
  // Re-referred: the first swath's time and position, its sectors delayed by the 50 ms.
  CHECK(referred.t_utc_ns == first.t_utc_ns);
  CHECK(referred.lat_deg == first.lat_deg);
  CHECK(referred.lon_deg == first.lon_deg);
  REQUIRE(!referred.tx_sectors.empty());
  CHECK(dbl(referred.tx_sectors.front().transmit_delay_s) ==
        Approx(dbl(second.tx_sectors.front().transmit_delay_s) + 0.05).margin(1e-6));
}

TEST_CASE("Each transmit sector fires at its delay, steered by its tilt, on a flat seabed",
          "[sim]") {
  // Three sectors, the outer ones 40 and 80 ms after the centre's, tilted fore and aft; the
  // vessel runs north at 5 m/s, so a delayed sector transmits 0.2 or 0.4 m further on.
  const Scene scene(200.0);
  sim::NavBuffer nav;
  const double speed_m_s = 5.0;
  test::fill_track(nav, *scene.terrain, kT0, 10.0, speed_m_s, [](double) { return 0.0; });
  auto preset = test::test_preset(61, 60.0, 1);
  // Edges at +-21 deg: between beams (2 deg apart, on even degrees).
  preset.tx_sectors = {
      {.across_from_deg = -60.0, .across_to_deg = -21.0, .tilt_deg = -3.0, .transmit_delay_s = 0.08},
      {.across_from_deg = -21.0, .across_to_deg = 21.0},
      {.across_from_deg = 21.0, .across_to_deg = 60.0, .centre_frequency_hz = 320'000.0,
       .tilt_deg = 2.0, .transmit_delay_s = 0.04}};
  preset.min_frequency_hz = 200'000.0;
  preset.max_frequency_hz = 400'000.0;
  sim::Sonar sonar(config_of(preset), scene.tracer, scene.terrain, core::SvpLayers::constant(1500.0));
  model::Ping ping;
  REQUIRE(sonar.ping(kT0 + model::kNsPerSecond, nav, ping) == sim::PingStatus::ok);
  REQUIRE(ping.tx_sectors.size() == 3);
  CHECK(ping.tx_sectors[0].transmit_delay_s == Approx(0.08F));
  CHECK(ping.tx_sectors[1].transmit_delay_s == 0.0F);
  CHECK(ping.tx_sectors[2].transmit_delay_s == Approx(0.04F));
  CHECK(ping.tx_sectors[2].centre_frequency_hz == 320'000.0F);
  CHECK(ping.tx_sectors[1].centre_frequency_hz == static_cast<float>(preset.frequency_hz));
  const double delay_s[] = {0.08, 0.0, 0.04};
  const double tilt_deg[] = {-3.0, 0.0, 2.0};
  REQUIRE(ping.valid_soundings() == 61);
  std::size_t seen[3] = {0, 0, 0};
  for (const model::Sounding& s : ping.soundings) {
    const double beta_deg = static_cast<double>(s.beam_angle_re_vertical_deg);
    const std::size_t k = beta_deg < -21.0 ? 0 : beta_deg < 21.0 ? 1 : 2;
    INFO("beam " << s.beam_index << " at " << beta_deg << " deg");
    REQUIRE(s.tx_sector == k);
    ++seen[k];
    // Straight rays steered by the tilt along and beta across (Mills cross array angles): the
    // direction (sin t, sin b, sqrt(1 - sin^2 t - sin^2 b)) reaches the seabed after depth / z.
    const double b = deg2rad(beta_deg), t = deg2rad(tilt_deg[k]);
    const double cos_z = std::sqrt(1.0 - std::sin(t) * std::sin(t) - std::sin(b) * std::sin(b));
    const double slant_m = scene.depth_m / cos_z;
    CHECK(dbl(s.twtt_s) == Approx(2.0 * slant_m / 1500.0).margin(1e-6));  // re its own transmit
    CHECK(dbl(s.along_angle_deg) == Approx(tilt_deg[k]).margin(1e-4));
    // Along track re the ping's reference point: the vessel's run to the sector's transmit plus
    // the tilt's offset on the seabed.
    const double x_m = speed_m_s * delay_s[k] + slant_m * std::sin(t);
    CHECK(dbl(s.x_m) == Approx(x_m).margin(2e-3));
    CHECK(dbl(s.z_m) == Approx(scene.depth_m).margin(2e-3));
  }
  CHECK(seen[0] > 0);
  CHECK(seen[1] > 0);
  CHECK(seen[2] > 0);
}
