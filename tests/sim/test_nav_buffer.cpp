#include <catch2/catch.hpp>

#include "src/sim/nav_buffer.hpp"

using namespace mbemu;

namespace {
constexpr model::UtcNs kS = model::kNsPerSecond;
model::AttitudeSample att(model::UtcNs t, double roll, double heading) {
  model::AttitudeSample a;
  a.t_utc_ns = t;
  a.roll_deg = roll;
  a.heading_deg = heading;
  a.heave_up_m = roll * 0.1;
  return a;
}
model::PositionSample pos(model::UtcNs t, double lat, double lon) {
  model::PositionSample p;
  p.t_utc_ns = t;
  p.lat_deg = lat;
  p.lon_deg = lon;
  return p;
}
}  // namespace

TEST_CASE("Attitude interpolates linearly and heading wraps through north", "[sim]") {
  sim::NavBuffer nav(16, 0.25);
  REQUIRE(nav.push(att(10 * kS, 1.0, 358.0)));
  REQUIRE(nav.push(att(11 * kS, 3.0, 2.0)));
  const sim::NavAttitude a = nav.attitude_at(10 * kS + kS / 4);
  CHECK(a.status == sim::NavStatus::ok);
  CHECK(a.roll_deg == Approx(1.5));
  CHECK(a.heave_up_m == Approx(0.15));
  CHECK(a.heading_deg == Approx(359.0));
  CHECK(nav.attitude_at(10 * kS + 3 * kS / 4).heading_deg == Approx(1.0));
  CHECK(a.age_s == Approx(-0.75));
}

TEST_CASE("Queries past the newest sample extrapolate for a bounded time only", "[sim]") {
  sim::NavBuffer nav(16, 0.25);  // stale after 0.25 s: extrapolation to 0.5 s
  nav.push(att(10 * kS, 1.0, 10.0));
  nav.push(att(11 * kS, 2.0, 20.0));
  const sim::NavAttitude e = nav.attitude_at(11 * kS + kS / 2);
  CHECK(e.status == sim::NavStatus::extrapolated);
  CHECK(e.roll_deg == Approx(2.5));
  CHECK(e.heading_deg == Approx(25.0));
  CHECK(e.age_s == Approx(0.5));
  CHECK(nav.attitude_at(11 * kS + kS / 2 + 1).status == sim::NavStatus::too_new);
  CHECK_FALSE(nav.attitude_at(11 * kS + kS).usable());
  CHECK(nav.attitude_at(9 * kS).status == sim::NavStatus::too_old);
  CHECK(sim::NavBuffer().attitude_at(0).status == sim::NavStatus::empty);
}

TEST_CASE("Positions interpolate across the antimeridian and give speed and course", "[sim]") {
  sim::NavBuffer nav(16, 1.0);
  nav.push(pos(0, 10.0, 179.9999));
  nav.push(pos(10 * kS, 10.0, -179.9999));
  const sim::NavPosition p = nav.position_at(5 * kS);
  CHECK(p.usable());
  CHECK(std::fabs(p.lon_deg) == Approx(180.0));
  CHECK(p.cog_deg == Approx(90.0).margin(1e-6));
  // 0.0002 deg of longitude at 10 N in 10 s.
  CHECK(p.sog_m_s == Approx(0.0002 * 111'320.0 * std::cos(10.0 * 3.14159265358979 / 180) / 10.0));
}

TEST_CASE("Out-of-order samples are dropped and a full ring keeps the newest", "[sim]") {
  sim::NavBuffer nav(4, sim::NavLimits{1.0, 2.0});  // samples older than 2 s may go
  for (int k = 0; k < 10; ++k) REQUIRE(nav.push(att(k * kS, k, 0.0)));
  CHECK_FALSE(nav.push(att(5 * kS, 0.0, 0.0)));
  CHECK(nav.attitude_count() == 4);
  CHECK(nav.attitude_at(5 * kS).status == sim::NavStatus::too_old);
  CHECK(nav.attitude_at(7 * kS + kS / 2).roll_deg == Approx(7.5));
  CHECK(nav.attitude_newest_utc_ns() == 9 * kS);
}

TEST_CASE("One sample gives no navigation", "[sim]") {
  sim::NavBuffer nav(16, 0.5);
  REQUIRE(nav.push(att(10 * kS, 1.0, 0.0)));
  CHECK(nav.attitude_at(10 * kS).status == sim::NavStatus::empty);
  REQUIRE(nav.push(att(11 * kS, 1.0, 0.0)));
  CHECK(nav.attitude_at(10 * kS).status == sim::NavStatus::ok);
}

TEST_CASE("Usable navigation is one rule: fresh, stale but extrapolable, or none", "[sim]") {
  // stale_after_s 1.2 (a 1 Hz GNSS): extrapolation to 2.4 s, so every ping the scheduler finds
  // fresh is computable by the sonar.
  sim::NavBuffer nav(16, 1.2);
  CHECK(nav.max_extrapolation_s() == Approx(2.4));
  CHECK(nav.check(10 * kS).usability == sim::NavUsability::none);
  CHECK(nav.check(10 * kS).age_s == -1.0);
  for (int k = 0; k < 3; ++k) {
    REQUIRE(nav.push(pos(k * kS, 60.0 + k * 1e-5, 5.0)));
    REQUIRE(nav.push(att(k * kS, 1.0, 10.0)));
  }
  const double age_s = GENERATE(0.5, 1.1, 1.19, 1.21, 2.39, 2.41);
  const model::UtcNs t = 2 * kS + model::seconds_to_ns(age_s);
  const sim::NavCheck c = nav.check(t);
  const sim::NavUsability expected = age_s <= 1.2   ? sim::NavUsability::usable
                                     : age_s <= 2.4 ? sim::NavUsability::stale
                                                    : sim::NavUsability::none;
  CHECK(c.usability == expected);
  CHECK(c.age_s == Approx(age_s));
  // The same rule on the samples themselves (what the sonar asks).
  CHECK(sim::nav_usability(nav.position_at(t), nav.attitude_at(t), nav.limits()).usability ==
        expected);
  // A sample stated after the ping (the input's clock slightly ahead) is fresh.
  CHECK(nav.check(kS).usability == sim::NavUsability::usable);
  CHECK(nav.check(kS).age_s == 0.0);
}

TEST_CASE("A new stale_after_s moves the extrapolation limit", "[sim]") {
  sim::NavBuffer nav(16, 0.5);
  REQUIRE(nav.push(att(0, 1.0, 10.0)));
  REQUIRE(nav.push(att(kS, 1.0, 10.0)));
  CHECK(nav.attitude_at(kS + 1500 * kS / 1000).status == sim::NavStatus::too_new);
  nav.set_limits(sim::NavLimits{1.0});
  CHECK(nav.attitude_at(kS + 1500 * kS / 1000).status == sim::NavStatus::extrapolated);
}

TEST_CASE("A flood does not push out the samples pings in flight still need", "[sim]") {
  // A ring of 8 keeping 10 s: 1 Hz samples at 0..3 s, then a flood of 100 samples 1 ms apart.
  sim::NavBuffer nav(8, sim::NavLimits{1.0, 10.0});
  for (int k = 0; k < 4; ++k) REQUIRE(nav.push(att(k * kS, k, 0.0)));
  const model::UtcNs flood0 = 3 * kS;
  for (int k = 1; k <= 100; ++k) REQUIRE(nav.push(att(flood0 + k * kS / 1000, 3.0, 0.0)));
  // A ping at 0.5 s still interpolates between the samples at 0 and 1 s.
  const sim::NavAttitude a = nav.attitude_at(kS / 2);
  CHECK(a.status == sim::NavStatus::ok);
  CHECK(a.roll_deg == Approx(0.5));
  // The newest is the flood's last; the ones between were replaced (counted).
  CHECK(nav.attitude_newest_utc_ns() == flood0 + 100 * kS / 1000);
  CHECK(nav.attitude_count() == 8);
  CHECK(nav.replaced_newest() == 96);
  // Once the oldest is more than retain_s old, the ring moves on as before.
  REQUIRE(nav.push(att(11 * kS, 11.0, 0.0)));
  CHECK(nav.attitude_at(kS / 2).status == sim::NavStatus::too_old);
}

namespace {
model::AttitudeSample att_pitch(model::UtcNs t, double pitch_deg) {
  model::AttitudeSample a = att(t, 0.0, 218.0);
  a.pitch_deg = pitch_deg;
  return a;
}
}  // namespace

TEST_CASE("Two attitude samples 6 ms apart give no rate: pitch stays sane 0.2 s later", "[sim]") {
  // The Seapath burst of 00:00:58.5: a full sample a second earlier, a heading stand-in with
  // that pitch, then $PSXN,23 6 ms later with the new pitch.
  sim::NavBuffer nav(16, 1.5);
  const model::UtcNs t_psxn = 58 * kS + 525'000'000;
  REQUIRE(nav.push(att_pitch(57 * kS + 523'000'000, -3.88)));
  REQUIRE(nav.push(att_pitch(t_psxn - 6'000'000, -3.88)));
  REQUIRE(nav.push(att_pitch(t_psxn, -2.11)));
  const sim::NavAttitude a = nav.attitude_at(t_psxn + kS / 5);
  REQUIRE(a.usable());
  // The rate over the baseline of >= 50 ms (the sample a second older): +1.77 deg/s, 0.2 s.
  CHECK(a.pitch_deg == Approx(-2.11 + 1.77 / 1.002 * 0.2).margin(1e-6));

  // Only samples 6 ms apart: nothing to measure a rate over, the newest values hold.
  sim::NavBuffer close(16, 1.5);
  REQUIRE(close.push(att_pitch(t_psxn - 6'000'000, -3.88)));
  REQUIRE(close.push(att_pitch(t_psxn, -2.11)));
  CHECK(close.attitude_at(t_psxn + kS / 5).pitch_deg == Approx(-2.11));
}

TEST_CASE("Attitude is extrapolated one baseline past the newest sample at most, then held",
          "[sim]") {
  sim::NavBuffer nav(16, 0.5);
  REQUIRE(nav.push(att(10 * kS, 1.0, 10.0)));
  REQUIRE(nav.push(att(10 * kS + 50'000'000, 2.0, 11.0)));
  const sim::NavAttitude a = nav.attitude_at(10 * kS + 450'000'000);
  CHECK(a.status == sim::NavStatus::predicted);
  CHECK(a.roll_deg == Approx(3.0));  // not 10: the rate of 50 ms carried for 50 ms only
  CHECK(a.heading_deg == Approx(12.0));
}

TEST_CASE("Navigation a few ms past the newest sample is predicted; past stale_after_s it is "
          "extrapolated",
          "[sim]") {
  sim::NavBuffer nav(16, 0.5);
  REQUIRE(nav.push(pos(10 * kS, 60.0, 5.0)));
  REQUIRE(nav.push(pos(11 * kS, 60.001, 5.0)));
  REQUIRE(nav.push(att(10 * kS, 1.0, 10.0)));
  REQUIRE(nav.push(att(11 * kS, 2.0, 20.0)));
  const sim::NavPosition p = nav.position_at(11 * kS + 5'000'000);
  CHECK(p.status == sim::NavStatus::predicted);
  CHECK(p.within_horizon());
  CHECK(nav.attitude_at(11 * kS + 5'000'000).within_horizon());
  CHECK(nav.attitude_at(11 * kS + kS / 2).status == sim::NavStatus::predicted);
  const sim::NavAttitude far = nav.attitude_at(11 * kS + 600'000'000);
  CHECK(far.status == sim::NavStatus::extrapolated);
  CHECK(far.usable());
  CHECK_FALSE(far.within_horizon());
}
