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
  sim::NavBuffer nav(16, 0.5);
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
  sim::NavBuffer nav(16, 0.5);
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
  sim::NavBuffer nav(4, 1.0);
  for (int k = 0; k < 10; ++k) REQUIRE(nav.push(att(k * kS, k, 0.0)));
  CHECK_FALSE(nav.push(att(5 * kS, 0.0, 0.0)));
  CHECK(nav.attitude_count() == 4);
  CHECK(nav.attitude_at(5 * kS).status == sim::NavStatus::too_old);
  CHECK(nav.attitude_at(7 * kS + kS / 2).roll_deg == Approx(7.5));
  CHECK(nav.attitude_newest_utc_ns() == 9 * kS);
}
